//! Which vertices of a mesh share an edge.

use super::fields::Field;
use crate::Face;

/// The neighbours of every vertex of a mesh (from its triangles), compressed: the
/// neighbours of `v` are `list[start[v]..start[v + 1]]`.
pub(super) struct Adjacency {
    start: Vec<usize>,
    list: Vec<u32>,
}

/// The adjacency of every mesh of `face` that one of `fields` lies on (None for the
/// others), built once for every step of the deformer that walks the meshes' edges.
pub(super) fn of_meshes(face: &Face, fields: &[Field]) -> Vec<Option<Adjacency>> {
    face.meshes
        .iter()
        .enumerate()
        .map(|(m, mesh)| {
            fields
                .iter()
                .any(|f| f.mesh == m)
                .then(|| Adjacency::new(mesh.vertex_count(), mesh.triangles()))
        })
        .collect()
}

impl Adjacency {
    pub(super) fn new(vertices: usize, triangles: &[[u32; 3]]) -> Adjacency {
        let mut pairs: Vec<(u32, u32)> = triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .filter(|(a, b)| a != b)
            .flat_map(|(a, b)| [(a, b), (b, a)])
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let mut start = vec![0usize; vertices + 1];
        for &(a, _) in &pairs {
            start[a as usize + 1] += 1;
        }
        for v in 0..vertices {
            start[v + 1] += start[v];
        }
        Adjacency {
            start,
            list: pairs.into_iter().map(|p| p.1).collect(),
        }
    }

    /// The neighbours of vertex `v`.
    pub(super) fn of(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.list[self.start[v]..self.start[v + 1]]
    }
}
