//! Triangle meshes with validated indices.

use glam::Vec3;

/// A triangle mesh. Every index is checked at construction, so users never check again.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    name: String,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    texcoords: Vec<[f32; 2]>,
    tex_triangles: Vec<[u32; 3]>,
    /// The texture file named by the mesh (VRML `ImageTexture url`, OBJ `map_Kd`).
    pub texture: Option<String>,
    /// The diffuse colour (VRML `Material.diffuseColor`), linear RGB 0..1.
    pub diffuse: [f32; 3],
}

/// A mesh whose indices do not fit its vertex lists.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("triangle {triangle} uses {what} {index}, but there are only {count}")]
pub struct IndexError {
    /// The triangle.
    pub triangle: usize,
    /// "vertex" or "texture coordinate".
    pub what: &'static str,
    /// The bad index.
    pub index: u32,
    /// How many there are.
    pub count: usize,
}

impl Mesh {
    /// The same mesh with its vertices moved to `positions` (one per vertex; a deformed
    /// pose), normals recomputed. `None` when the count differs.
    pub fn with_positions(&self, positions: Vec<[f32; 3]>) -> Option<Mesh> {
        if positions.len() != self.positions.len() {
            return None;
        }
        let normals = vertex_normals(&positions, &self.triangles);
        Some(Mesh {
            positions,
            normals,
            ..self.clone()
        })
    }

    /// A mesh from its parts; normals are computed. `tex_triangles` is either empty or one
    /// per triangle, indexing `texcoords` (per-corner texture coordinates).
    ///
    /// # Errors
    /// An index outside its list, or `tex_triangles` of the wrong length.
    pub fn new(
        name: impl Into<String>,
        positions: Vec<[f32; 3]>,
        triangles: Vec<[u32; 3]>,
        texcoords: Vec<[f32; 2]>,
        tex_triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, IndexError> {
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(IndexError {
                    triangle: t,
                    what: "vertex",
                    index,
                    count: positions.len(),
                });
            }
        }
        if !tex_triangles.is_empty() && tex_triangles.len() != triangles.len() {
            return Err(IndexError {
                triangle: tex_triangles.len().min(triangles.len()),
                what: "texture triangle",
                index: tex_triangles.len() as u32,
                count: triangles.len(),
            });
        }
        for (t, tri) in tex_triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i as usize >= texcoords.len()) {
                return Err(IndexError {
                    triangle: t,
                    what: "texture coordinate",
                    index,
                    count: texcoords.len(),
                });
            }
        }
        let normals = vertex_normals(&positions, &triangles);
        Ok(Mesh {
            name: name.into(),
            positions,
            normals,
            triangles,
            texcoords,
            tex_triangles,
            texture: None,
            diffuse: [0.8, 0.8, 0.8],
        })
    }

    /// The mesh name (VRML DEF name, `file_N` for unnamed face sets, OBJ object name).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// Unit vertex normals: the normalised sum of the unit normals of the faces around
    /// each vertex (as Xface computes them; normals in the file are ignored).
    pub fn normals(&self) -> &[[f32; 3]] {
        &self.normals
    }

    /// Triangles (counter-clockwise seen from the front), indexing [`Mesh::positions`].
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Texture coordinates.
    pub fn texcoords(&self) -> &[[f32; 2]] {
        &self.texcoords
    }

    /// Per-corner texture-coordinate triangles (empty when untextured), one per triangle.
    pub fn tex_triangles(&self) -> &[[u32; 3]] {
        &self.tex_triangles
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The axis-aligned bounds `(min, max)` of the vertices that some triangle with three
    /// distinct corners uses (what can be drawn), or of all vertices when no triangle
    /// qualifies; `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let grow = |acc: Option<([f32; 3], [f32; 3])>, p: &[f32; 3]| {
            Some(match acc {
                None => (*p, *p),
                Some((lo, hi)) => (
                    [lo[0].min(p[0]), lo[1].min(p[1]), lo[2].min(p[2])],
                    [hi[0].max(p[0]), hi[1].max(p[1]), hi[2].max(p[2])],
                ),
            })
        };
        let drawn = self
            .triangles
            .iter()
            .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
            .flatten()
            .filter_map(|&v| self.positions.get(v as usize))
            .fold(None, grow);
        drawn.or_else(|| self.positions.iter().fold(None, grow))
    }
}

/// Vertex normals as Xface computes them. Degenerate faces contribute nothing; a vertex
/// with no proper face gets (0, 0, 1).
pub fn vertex_normals(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut out = Vec::new();
    vertex_normals_into(positions, triangles, &mut out);
    out
}

/// [`vertex_normals`] into `out` (cleared first), whose allocation is reused from call to
/// call.
///
/// # Panics
/// An index of `triangles` is out of range for `positions` (as [`vertex_normals`]).
pub fn vertex_normals_into(
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
    out: &mut Vec<[f32; 3]>,
) {
    out.clear();
    out.resize(positions.len(), [0.0; 3]);
    for t in triangles {
        let [a, b, c] = t.map(|i| Vec3::from(positions[i as usize]));
        if let Some(n) = (b - a).cross(c - a).try_normalize() {
            for &i in t {
                let s = &mut out[i as usize];
                *s = (Vec3::from(*s) + n).to_array();
            }
        }
    }
    for v in out.iter_mut() {
        *v = Vec3::from(*v).try_normalize().unwrap_or(Vec3::Z).to_array();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_are_checked_and_normals_computed() {
        let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let m = Mesh::new("t", p.clone(), vec![[0, 1, 2]], vec![], vec![]).expect("valid");
        assert_eq!(m.normals(), &[[0.0, 0.0, 1.0]; 3]);
        assert_eq!(m.bounds(), Some(([0.0, 0.0, 0.0], [1.0, 1.0, 0.0])));
        let e = Mesh::new("t", p.clone(), vec![[0, 1, 3]], vec![], vec![]).expect_err("index 3");
        assert_eq!((e.index, e.count), (3, 3));
        assert!(
            Mesh::new(
                "t",
                p.clone(),
                vec![[0, 1, 2]],
                vec![[0.0, 0.0]],
                vec![[0, 0, 1]]
            )
            .is_err()
        );
        assert!(Mesh::new("t", p, vec![[0, 1, 2]], vec![], vec![[0, 0, 0], [0, 0, 0]]).is_err());
    }
}
