//! Zone edges that fade to nothing (the standard mode's answer to tearing).
//!
//! Xface's raised cosine is 0 only at the zone's farthest vertex: where a zone's edge is
//! nearer than that (most zones are not round), the edge vertices still carry a large
//! weight while their neighbours outside the zone carry none, and a large FAP tears the
//! surface there. [`taper`] multiplies each field by `smoothstep(0, R, d(v))`, d(v) the
//! distance from vertex v to the nearest vertex just outside the zone (a mesh neighbour
//! of the zone that is not in it) and R half that distance for the control vertex: the
//! control vertex and everything as deep in the zone keep their weight, and the edge goes
//! to 0 smoothly. A zone with nothing outside it (a whole mesh: the teeth) is left alone,
//! and so is one whose control vertex touches its outside (a duplicate vertex of a seam),
//! and one too large to measure (more than 4 million vertex pairs).

use super::adjacency::Adjacency;
use super::fields::Field;
use crate::face::Face;
use crate::smoothstep::smoothstep;
use glam::Vec3;

/// The most (zone vertex, outside vertex) distances measured for one zone.
const MAX_PAIRS: usize = 4_000_000;

/// The taper of every point's zone, by bound point: `(vertex, factor)` sorted by vertex,
/// or `None` where the zone is left alone.
fn point_tapers(face: &Face, adjacency: &[Option<Adjacency>]) -> Vec<Option<Vec<(u32, f32)>>> {
    face.points
        .iter()
        .map(|p| {
            let adjacency = adjacency.get(p.mesh)?.as_ref()?;
            let positions = face.meshes[p.mesh].positions();
            let mut zone = p.zone.clone();
            if let Err(i) = zone.binary_search(&p.vertex) {
                zone.insert(i, p.vertex);
            }
            let mut outside: Vec<u32> = zone
                .iter()
                .flat_map(|&v| adjacency.of(v).iter().copied())
                .filter(|v| zone.binary_search(v).is_err())
                .collect();
            outside.sort_unstable();
            outside.dedup();
            // Nothing outside (a whole mesh), or too large to measure (a hostile or
            // machine-made zone): left alone.
            if outside.is_empty() || zone.len().saturating_mul(outside.len()) > MAX_PAIRS {
                return None;
            }
            let depth = |v: u32| -> f32 {
                let a = Vec3::from(positions[v as usize]);
                outside
                    .iter()
                    .map(|&o| a.distance_squared(Vec3::from(positions[o as usize])))
                    .fold(f32::INFINITY, f32::min)
                    .sqrt()
            };
            let reach = 0.5 * depth(p.vertex);
            if !(reach > 0.0 && reach.is_finite()) {
                return None;
            }
            Some(
                zone.iter()
                    .map(|&v| (v, smoothstep(0.0, reach, depth(v))))
                    .collect(),
            )
        })
        .collect()
}

/// Fades every field to 0 at its zone's edge (see the module docs).
/// `adjacency` is each mesh's ([`super::adjacency::of_meshes`]).
pub(super) fn taper(face: &Face, fields: &mut [Field], adjacency: &[Option<Adjacency>]) {
    let tapers = point_tapers(face, adjacency);
    for field in fields {
        let Some(Some(t)) = tapers.get(field.point) else {
            continue;
        };
        for w in &mut field.weights {
            if let Ok(i) = t.binary_search_by_key(&w.0, |x| x.0) {
                w.1 *= t[i].1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adjacency_lists_each_neighbour_once() {
        let a = Adjacency::new(4, &[[0, 1, 2], [0, 2, 3], [1, 1, 1]]);
        assert_eq!(a.of(0), &[1, 2, 3]);
        assert_eq!(a.of(1), &[0, 2]);
        assert_eq!(a.of(2), &[0, 1, 3]);
        assert_eq!(a.of(3), &[0, 2]);
    }
}
