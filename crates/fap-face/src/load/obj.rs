//! OBJ meshes, read with tobj: one [`Mesh`] per object or group, triangulated, with
//! per-corner texture coordinates and the `map_Kd` texture of its material.

use std::path::Path;

use crate::error::Error;
use crate::limits::MeshLimits;
use crate::mesh::Mesh;

/// Reads the meshes of an OBJ file (and its MTL materials, when present).
///
/// # Errors
/// I/O errors, a file over the size limit, text that is not valid OBJ (with its line and
/// column: binary data, numbers out of range, faces of fewer than 3 corners, indices that
/// point nowhere), and tobj's own errors.
pub fn load(path: &Path, limits: MeshLimits) -> Result<Vec<Mesh>, Error> {
    let bytes = super::read_bounded(path, limits)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    from_bytes(&bytes, limits, |mtl| {
        // Bounded as the mesh is: tobj would read a line of any length.
        let text = super::read_bounded(&dir.join(mtl), limits)
            .map_err(|_| tobj::LoadError::OpenFileFailed)?;
        tobj::load_mtl_buf(&mut text.as_slice())
    })
}

/// Reads the meshes of OBJ text held in memory; `mtllib` files are read with `materials`
/// (given the name the OBJ uses).
///
/// # Errors
/// As [`load`], without the I/O.
pub fn from_bytes(
    bytes: &[u8],
    limits: MeshLimits,
    materials: impl Fn(&Path) -> tobj::MTLLoadResult,
) -> Result<Vec<Mesh>, Error> {
    // tobj reports no positions and accepts some broken files: check the text first.
    super::obj_check::check(bytes)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) =
        tobj::load_obj_buf(&mut std::io::BufReader::new(bytes), &options, materials)
            .map_err(|e| Error::obj_caused("cannot read OBJ: ", e))?;
    // A missing or broken MTL file only loses textures and colours.
    let materials = materials.unwrap_or_default();
    let mut out = Vec::new();
    for model in models {
        let m = &model.mesh;
        let positions: Vec<[f32; 3]> = m
            .positions
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        if positions.len() > limits.max_vertices {
            return Err(Error::Limit {
                pos: fap_format::Pos::new(1, 1, 0),
                message: format!(
                    "more than {} vertices in `{}` (limit max_vertices)",
                    limits.max_vertices, model.name
                ),
            });
        }
        let triangles: Vec<[u32; 3]> = m
            .indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let texcoords: Vec<[f32; 2]> = m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
        let tex_triangles: Vec<[u32; 3]> = if m.texcoord_indices.len() == m.indices.len() {
            m.texcoord_indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        } else {
            Vec::new()
        };
        let name = if model.name.is_empty() {
            "base_mesh".to_owned()
        } else {
            model.name.clone()
        };
        let mut mesh = Mesh::new(name, positions, triangles, texcoords, tex_triangles)
            .map_err(|e| Error::obj_caused(&format!("`{}`: ", model.name), e))?;
        if let Some(mat) = m.material_id.and_then(|i| materials.get(i)) {
            mesh.texture = mat.diffuse_texture.clone();
            if let Some(d) = mat.diffuse {
                mesh.diffuse = d;
            }
        }
        out.push(mesh);
    }
    Ok(out)
}
