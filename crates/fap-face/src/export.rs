//! Writing meshes as OBJ (+ MTL) and textures as PNG, e.g. to export the built-in face.

use std::fmt::Write as _;

use crate::mesh::Mesh;

/// Where texture coordinate t = 0 is in the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UvOrigin {
    /// The top row, as Xface reads OBJ and VRML texture coordinates (and as this crate
    /// stores them): a face exported for Xface.
    Top,
    /// The bottom row, as the OBJ format means it (Blender, MeshLab): `vt` is written as
    /// `1 − t`.
    Bottom,
}

/// The meshes as one OBJ text, one `o` object per mesh, `vt` per vertex when textured, and
/// materials from `mtl_name`. Vertex order and indices are kept (an OBJ reader that numbers
/// vertices by first use reads them back unchanged when the triangles use them in order,
/// as the built-in face's do). Texture coordinates as Xface reads them ([`UvOrigin::Top`]).
pub fn obj(meshes: &[Mesh], mtl_name: &str) -> String {
    obj_with(meshes, mtl_name, UvOrigin::Top)
}

/// [`obj`] with the texture coordinates' origin chosen.
pub fn obj_with(meshes: &[Mesh], mtl_name: &str, origin: UvOrigin) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# written by fap-face");
    let _ = writeln!(out, "mtllib {mtl_name}");
    let (mut v0, mut t0) = (1usize, 1usize);
    for m in meshes {
        let _ = writeln!(out, "o {}", m.name());
        for p in m.positions() {
            let _ = writeln!(out, "v {} {} {}", p[0], p[1], p[2]);
        }
        let textured = m.texture.is_some() && m.texcoords().len() == m.vertex_count();
        if textured {
            for t in m.texcoords() {
                let v = match origin {
                    UvOrigin::Top => t[1],
                    UvOrigin::Bottom => 1.0 - t[1],
                };
                let _ = writeln!(out, "vt {} {}", t[0], v);
            }
        }
        let _ = writeln!(out, "usemtl mat_{}", m.name());
        for t in m.triangles() {
            let [a, b, c] = t.map(|i| i as usize);
            if textured {
                let _ = writeln!(
                    out,
                    "f {}/{} {}/{} {}/{}",
                    a + v0,
                    a + t0,
                    b + v0,
                    b + t0,
                    c + v0,
                    c + t0
                );
            } else {
                let _ = writeln!(out, "f {} {} {}", a + v0, b + v0, c + v0);
            }
        }
        v0 += m.vertex_count();
        if textured {
            t0 += m.vertex_count();
        }
    }
    out
}

/// The materials of [`obj`]: diffuse colour and `map_Kd` texture per mesh.
pub fn mtl(meshes: &[Mesh]) -> String {
    let mut out = String::new();
    for m in meshes {
        let d = m.diffuse;
        let _ = writeln!(
            out,
            "newmtl mat_{}\nKd {} {} {}",
            m.name(),
            d[0],
            d[1],
            d[2]
        );
        if let Some(t) = &m.texture {
            let _ = writeln!(out, "map_Kd {t}");
        }
    }
    out
}

/// A texture as PNG bytes.
///
/// # Errors
/// The encoder fails (size 0).
#[cfg(feature = "textures")]
pub fn png(t: &crate::texture::Texture) -> Result<Vec<u8>, image::ImageError> {
    let mut out = std::io::Cursor::new(Vec::new());
    image::write_buffer_with_format(
        &mut out,
        &t.rgba[..],
        t.width,
        t.height,
        image::ExtendedColorType::Rgba8,
        image::ImageFormat::Png,
    )?;
    Ok(out.into_inner())
}
