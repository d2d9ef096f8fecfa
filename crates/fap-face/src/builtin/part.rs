//! A mesh under construction ([`Part`]: positions with one texture coordinate each, and
//! triangles), the vertex queries that place feature points on it, and a built piece of
//! the face ([`Piece`]: a part with its name, texture and colour).

use glam::Vec3;

use super::paint::TextureId;
use crate::mesh::{IndexError, Mesh};

/// Builder of one mesh: positions with one texture coordinate each.
#[derive(Default)]
pub(super) struct Part {
    pub(super) positions: Vec<[f32; 3]>,
    pub(super) uv: Vec<[f32; 2]>,
    triangles: Vec<[u32; 3]>,
}

impl Part {
    /// Adds a vertex; returns its index.
    pub(super) fn vertex(&mut self, p: [f32; 3], uv: [f32; 2]) -> u32 {
        self.positions.push(p);
        self.uv.push(uv);
        (self.positions.len() - 1) as u32
    }

    /// The number of vertices so far (the index of the next one).
    pub(super) fn len(&self) -> u32 {
        self.positions.len() as u32
    }

    /// A quad a-b-c-d, counter-clockwise seen from outside.
    pub(super) fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangles.push([a, b, c]);
        self.triangles.push([a, c, d]);
    }

    /// A triangle a-b-c, counter-clockwise seen from outside.
    pub(super) fn triangle(&mut self, a: u32, b: u32, c: u32) {
        self.triangles.push([a, b, c]);
    }

    /// The vertex with the largest `key` of its position.
    pub(super) fn extreme(&self, key: impl Fn([f32; 3]) -> f32) -> u32 {
        (0..self.len())
            .max_by(|&a, &b| {
                key(self.positions[a as usize]).total_cmp(&key(self.positions[b as usize]))
            })
            .unwrap_or(0)
    }

    /// An extra vertex far from the part, in a degenerate triangle (never drawn): in a
    /// zone it makes the raised-cosine falloff nearly flat, so the zone moves rigidly.
    pub(super) fn anchor(&mut self, p: [f32; 3]) -> u32 {
        let a = self.vertex(p, [0.0, 0.0]);
        self.triangles.push([a, a, a]);
        a
    }

    /// Every vertex so far.
    pub(super) fn all(&self) -> Vec<u32> {
        (0..self.len()).collect()
    }

    /// Nearest vertex to `p`.
    pub(super) fn nearest(&self, p: [f32; 3]) -> u32 {
        let d = |q: [f32; 3]| Vec3::from(q).distance_squared(Vec3::from(p));
        (0..self.len())
            .min_by(|&a, &b| {
                d(self.positions[a as usize]).total_cmp(&d(self.positions[b as usize]))
            })
            .unwrap_or(0)
    }

    /// The vertices (index, position) that `f` accepts.
    pub(super) fn select(&self, f: impl Fn(u32, [f32; 3]) -> bool) -> Vec<u32> {
        (0..self.len())
            .filter(|&v| f(v, self.positions[v as usize]))
            .collect()
    }

    /// Renumbers the vertices in the order the triangles first use them (what OBJ readers
    /// do), so that indices survive an export. Returns the mesh and the map from this
    /// part's indices to the mesh's.
    fn into_mesh(
        self,
        name: &str,
        texture: Option<&str>,
        diffuse: [f32; 3],
    ) -> Result<(Mesh, Vec<u32>), IndexError> {
        let mut map = vec![u32::MAX; self.positions.len()];
        let mut order = Vec::new();
        for t in &self.triangles {
            for &v in t {
                if map[v as usize] == u32::MAX {
                    map[v as usize] = order.len() as u32;
                    order.push(v);
                }
            }
        }
        let positions = order.iter().map(|&v| self.positions[v as usize]).collect();
        let uv = order.iter().map(|&v| self.uv[v as usize]).collect();
        let triangles: Vec<[u32; 3]> = self
            .triangles
            .iter()
            .map(|t| t.map(|v| map[v as usize]))
            .collect();
        let tex = if texture.is_some() {
            triangles.clone()
        } else {
            Vec::new()
        };
        let uv = if texture.is_some() { uv } else { Vec::new() };
        let mut mesh = Mesh::new(name, positions, triangles, uv, tex)?;
        mesh.texture = texture.map(str::to_owned);
        mesh.diffuse = diffuse;
        Ok((mesh, map))
    }
}

/// The distance between two points.
pub(super) fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    Vec3::from(a).distance(Vec3::from(b))
}

/// One mesh of the face, built: its name (the `.fdp`'s `affects`), geometry, texture and
/// diffuse colour.
pub(super) struct Piece {
    pub(super) name: &'static str,
    pub(super) part: Part,
    pub(super) texture: Option<TextureId>,
    pub(super) diffuse: [f32; 3],
}

impl Piece {
    /// The mesh, renumbered as an OBJ reader would, and the map from the part's vertex
    /// indices to the mesh's.
    pub(super) fn into_mesh(self) -> Result<(Mesh, Vec<u32>), IndexError> {
        self.part.into_mesh(
            self.name,
            self.texture.map(TextureId::file_name),
            self.diffuse,
        )
    }
}
