//! Fields no steeper than their motion allows (the standard mode's answer to zones too small
//! for their motion).
//!
//! A field moves its vertices by `A · w`, A the motion of its feature point. Where w falls by
//! more than `1 / A` per unit of distance along the motion, the skin ahead of the point moves
//! less than the distance to it shrinks, and the surface folds over; where it rises that
//! steeply behind the point, the texture stretches. A zone narrower than the motion it
//! carries cannot avoid either: Song's cheek zones (5.3, 5.4) end 9 units above the feature
//! point, which joy's cheek lift (400 ENS) moves 10 units up, and the skin under the lower
//! lids folded into grey crescents. [`limit`] lowers each field's steepest slope to
//! [`MAX_STRAIN`] of the distance at the motion of [`DESIGN_VALUE`] units of its FAP: the
//! field becomes the smallest one above it whose fall over any path along the mesh's edges
//! is at most `k · length`, with `k = MAX_STRAIN · w(c) / A` (w(c) its weight at the control
//! vertex). That only adds weight, and only around the zone (a skirt that reaches as far as
//! the zone's own weights need; beyond the zone along the mesh's edges, so never across the
//! mouth's or the eyes' openings), never changes the control vertex's weight, and keeps the
//! field a constant of the face (the motion stays linear in the value). A zone wide enough
//! for the motion is left as it was.
//!
//! Only the FAPs measured in ENS get skirts ([`spreads`]), and of those not a point whose
//! zone reaches a neighbour moved along the same axis by another FAP (the brow points, which
//! rule 3 of `docs/deformation.md` shapes together): skirts on the lip corners reached the
//! middle of both lips, and skirts on Song's brows crowded the skin above the lids. Where a
//! skirt reaches the skin over an eyeball, it slides over it as the lids do ([`super::lids`]).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use fap_format::FapuKind;
use fap_format::tables::faps::MotionKind;
use glam::Vec3;

use super::adjacency::Adjacency;
use super::fields::{Field, main_axis};
use super::total::Total;
use crate::face::Face;
use crate::mesh::Mesh;

/// The FAP value, in its FAPU, that every field should carry without folding: half the
/// unit's reference length (a FAPU is a 1024th of it), about what the generator's strongest
/// expressions ask of the cheeks (joy: 400 ENS) and the brows.
pub(super) const DESIGN_VALUE: f32 = 512.0;

/// The largest strain (shortening or lengthening, a fraction of the rest length) that a
/// field may give the surface at [`DESIGN_VALUE`]: 1, the fold's threshold (an edge along the
/// motion shortened to nothing), so that any smaller value shortens every edge by less.
pub(super) const MAX_STRAIN: f32 = 1.0;

/// The most vertices a skirt may be computed over (a larger mesh keeps its zones).
const MAX_VERTICES: usize = 1_000_000;

/// Whether the fields of `fap` get skirts: the translations measured in ENS (brows,
/// cheeks, nose, ears), whose zones are sheets of skin with nothing across them. The lips'
/// zones (MNS, MW) border the mouth's opening and each other, and a corner's skirt
/// reached the middle of both lips; the lids (IRISD) slide over the eyeballs instead.
pub(super) fn spreads(fap: fap_format::FapId) -> bool {
    let info = fap.info();
    info.motion == MotionKind::Translation && info.unit == Some(FapuKind::Ens)
}

/// Limits the slope of the fields that [`spreads`] names (see the module's docs).
/// `factor(fap)` is the model units of one unit of the FAP's value; `adjacency` is each
/// mesh's ([`super::adjacency::of_meshes`]).
pub(super) fn limit(
    face: &Face,
    fields: &mut [Field],
    adjacency: &[Option<Adjacency>],
    factor: impl Fn(fap_format::FapId) -> f32,
) {
    // The skirts may add at most as many weights as the zones and meshes hold, however
    // many fields a face declares: a skirt is not in the file, so it must not let a small
    // file make the deformer's memory grow with its count of fields times its meshes.
    let mut budget: usize = fields.iter().map(|f| f.weights.len()).sum::<usize>()
        + face.meshes.iter().map(Mesh::vertex_count).sum::<usize>();
    // The points by (mesh, control vertex), so that each field looks up only the points
    // its own weights reach.
    let mut by_vertex: std::collections::HashMap<(usize, u32), Vec<usize>> =
        std::collections::HashMap::new();
    for (k, p) in face.points.iter().enumerate() {
        by_vertex.entry((p.mesh, p.vertex)).or_default().push(k);
    }
    for field in fields.iter_mut() {
        if !spreads(field.fap) {
            continue;
        }
        let Some(Some(adjacency)) = adjacency.get(field.mesh) else {
            continue;
        };
        if face.meshes[field.mesh].vertex_count() > MAX_VERTICES {
            continue;
        }
        let control = face.points[field.point].vertex;
        if shares_its_skin(face, field, &by_vertex) {
            continue;
        }
        let top = field.at(control);
        let motion = DESIGN_VALUE * factor(field.fap);
        if !(top > 0.0 && motion > 0.0 && motion.is_finite())
            || field.weights.iter().any(|w| w.1 < 0.0)
        {
            continue;
        }
        let k = MAX_STRAIN * top / motion;
        let positions = face.meshes[field.mesh].positions();
        let before = field.weights.len();
        field.weights = envelope(&field.weights, positions, adjacency, k, budget);
        budget = budget.saturating_sub(field.weights.len().saturating_sub(before));
    }
}

/// Whether `field`'s zone reaches the control vertex of another point that another FAP moves
/// along the same axis (the brow points 4.1, 4.3, 4.5): such neighbours share their skin,
/// their fields are shaped together (each fades out at the other's control vertex), and a
/// skirt would only add to their overlap.
fn shares_its_skin(
    face: &Face,
    field: &Field,
    by_vertex: &std::collections::HashMap<(usize, u32), Vec<usize>>,
) -> bool {
    let Some(own) = main_axis(field.fap) else {
        return false;
    };
    let name = &face.points[field.point].name;
    field
        .weights
        .iter()
        .filter(|w| w.1 != 0.0)
        .filter_map(|w| by_vertex.get(&(field.mesh, w.0)))
        .flatten()
        .any(|&k| {
            let p = &face.points[k];
            k != field.point
                && p.name != *name
                && p.influences
                    .iter()
                    .any(|i| i.fap != field.fap && main_axis(i.fap) == Some(own))
        })
}

/// The smallest field above `weights` (sorted by vertex) whose fall along any edge path is at
/// most `k` per unit of length: each vertex's weight is the largest of `w(u) − k · d(u, v)`
/// over the field's vertices u, d the shortest path along the edges (a Dijkstra from the
/// highest weights down). Sorted by vertex. At most `allowance` vertices are added; past
/// that, only the field's own vertices are raised.
fn envelope(
    weights: &[(u32, f32)],
    positions: &[[f32; 3]],
    adjacency: &Adjacency,
    k: f32,
    allowance: usize,
) -> Vec<(u32, f32)> {
    let limit = weights.len().saturating_add(allowance);
    let mut height: std::collections::HashMap<u32, f32> = weights.iter().copied().collect();
    // The highest first; among equal heights the lowest vertex.
    let mut heap: BinaryHeap<(Total, Reverse<u32>)> = weights
        .iter()
        .map(|&(v, w)| (Total(w), Reverse(v)))
        .collect();
    while let Some((Total(h), Reverse(v))) = heap.pop() {
        if height.get(&v).is_some_and(|&held| held > h) {
            continue;
        }
        let Some(p) = positions.get(v as usize).map(|p| Vec3::from(*p)) else {
            continue;
        };
        for &n in adjacency.of(v) {
            let Some(q) = positions.get(n as usize) else {
                continue;
            };
            let nh = h - k * p.distance(Vec3::from(*q));
            let held = height.get(&n).copied();
            if held.is_none() && height.len() >= limit {
                continue;
            }
            if nh > 1e-6 * h.max(0.0) && nh > held.unwrap_or(0.0) {
                height.insert(n, nh);
                heap.push((Total(nh), Reverse(n)));
            }
        }
    }
    let mut out: Vec<(u32, f32)> = height.into_iter().collect();
    out.sort_by_key(|w| w.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deform::total::strip;

    #[test]
    fn a_steep_field_gets_a_skirt_and_keeps_its_peak() {
        let (p, t) = strip(10);
        let a = Adjacency::new(p.len(), &t);
        // Weight 1 on column 0, nothing beyond: a cliff. With k = 0.25 the envelope falls by
        // a quarter per unit and reaches to column 3.
        let field = [(0, 1.0), (1, 1.0)];
        let out = envelope(&field, &p, &a, 0.25, usize::MAX);
        let at = |v: u32| out.iter().find(|w| w.0 == v).map_or(0.0, |w| w.1);
        assert_eq!(at(0), 1.0);
        assert!((at(2) - 0.75).abs() < 1e-6, "{}", at(2));
        assert!((at(6) - 0.25).abs() < 1e-6, "{}", at(6));
        assert_eq!(at(8), 0.0);
        // Every edge falls by at most k per unit of its length.
        for tri in &t {
            for (i, j) in [(0, 1), (1, 2), (2, 0)] {
                let (u, v) = (tri[i], tri[j]);
                let d = Vec3::from(p[u as usize]).distance(Vec3::from(p[v as usize]));
                assert!((at(u) - at(v)).abs() <= 0.25 * d + 1e-6);
            }
        }
    }

    #[test]
    fn a_gentle_field_is_left_as_it_was() {
        let (p, t) = strip(6);
        let a = Adjacency::new(p.len(), &t);
        let field: Vec<(u32, f32)> = (0..12).map(|v| (v, 1.0 - 0.1 * (v / 2) as f32)).collect();
        assert_eq!(envelope(&field, &p, &a, 0.25, usize::MAX), field);
    }

    #[test]
    fn a_skirt_adds_no_more_vertices_than_its_allowance() {
        let (p, t) = strip(40);
        let a = Adjacency::new(p.len(), &t);
        let field = [(0, 1.0), (1, 1.0)];
        // A gentle fall would reach every column; an allowance of 3 adds 3 vertices.
        let out = envelope(&field, &p, &a, 0.01, 3);
        assert_eq!(out.len(), 5, "{out:?}");
        assert!(out.iter().any(|w| w == &(0, 1.0)));
        assert_eq!(envelope(&field, &p, &a, 0.01, 0), field);
    }
}
