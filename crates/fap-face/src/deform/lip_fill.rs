//! The lower lip between its feature points, as the jaw carries it.
//!
//! The jaw's riders (see `fields::ride`) move each lower-lip feature point by exactly the
//! jaw's motion, through that point's own vertical field. Between the points those fields
//! fade toward each other, so their sum falls short there: on Song the middle of the lower
//! lip, between the inner (2.3) and outer (8.2) points, went down by 70-90 % of the jaw
//! and stood up as a notch in every open vowel. [`fill`] tops the riders up where they
//! fall short, to a share of the jaw that is interpolated over the mesh between the
//! lower-lip points (all of the jaw) and the corners and upper-lip points (none of it):
//! inverse-square weights of the distances along the mesh's edges, so that the upper lip,
//! across the mouth's opening, stays out of it. The share fades out between half a lip's
//! thickness and one thickness from the nearest lower-lip point. It only adds, and never
//! carries a vertex further than the jaw itself.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::adjacency::Adjacency;
use super::total::Total;
use crate::smoothstep::smoothstep;

/// The most vertices a fill is computed over; a larger lip (a hostile face) is left as the
/// riders make it.
const MAX_VERTICES: usize = 200_000;

/// Where the interpolation is anchored: control vertices that take all of the jaw (the
/// lower-lip points) and those that take none of it (corners, upper-lip points).
pub(super) struct Anchors {
    /// Control vertices of the lower-lip points.
    pub lower: Vec<u32>,
    /// Control vertices of the corners and of the upper-lip points.
    pub still: Vec<u32>,
}

/// The share of the jaw each vertex of `zone` (sorted) should take, where it is not 0:
/// `(vertex, share)`, sorted by vertex. It depends on the mesh and the anchors only, so one
/// computation serves every jaw FAP.
pub(super) fn shares(
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
    zone: &[u32],
    anchors: &Anchors,
) -> Vec<(u32, f32)> {
    if anchors.lower.len() < 2 || zone.len() > MAX_VERTICES {
        return Vec::new();
    }
    let mut region: Vec<u32> = zone
        .iter()
        .chain(&anchors.lower)
        .chain(&anchors.still)
        .copied()
        .filter(|&v| (v as usize) < positions.len())
        .collect();
    region.sort_unstable();
    region.dedup();
    // Each region vertex's place in `region` (a map as long as the mesh, as the taper's
    // adjacency is), and the region's own edges: the triangles with two or three vertices
    // in it, so that the walks below never leave it.
    let mut place = vec![u32::MAX; positions.len()];
    for (i, &v) in region.iter().enumerate() {
        place[v as usize] = i as u32;
    }
    let local = |v: u32| {
        place
            .get(v as usize)
            .copied()
            .filter(|&i| i != u32::MAX)
            .map(|i| i as usize)
    };
    // Vertices outside the region all become one vertex past its end, never walked.
    let outside = region.len() as u32;
    let local_triangles: Vec<[u32; 3]> = triangles
        .iter()
        .filter_map(|t| {
            let l = t.map(|v| local(v).map_or(outside, |i| i as u32));
            (l.iter().filter(|&&i| i != outside).count() >= 2).then_some(l)
        })
        .collect();
    let adjacency = Adjacency::new(region.len() + 1, &local_triangles);
    // Distances along the edges inside the region, from every anchor.
    let from = |source: u32| -> Vec<f32> {
        let mut dist = vec![f32::INFINITY; region.len()];
        let Some(s) = local(source) else {
            return dist;
        };
        dist[s] = 0.0;
        // The nearest first; among equal distances the lowest region.
        let mut heap = BinaryHeap::from([Reverse((Total(0.0), s))]);
        while let Some(Reverse((Total(d), i))) = heap.pop() {
            if d > dist[i] {
                continue;
            }
            let p = glam::Vec3::from(positions[region[i] as usize]);
            for &j in adjacency.of(i as u32) {
                if j >= outside {
                    continue;
                }
                let j = j as usize;
                let nd = d + p.distance(glam::Vec3::from(positions[region[j] as usize]));
                if nd < dist[j] {
                    dist[j] = nd;
                    heap.push(Reverse((Total(nd), j)));
                }
            }
        }
        dist
    };
    let lower: Vec<Vec<f32>> = anchors.lower.iter().map(|&a| from(a)).collect();
    let still: Vec<Vec<f32>> = anchors.still.iter().map(|&a| from(a)).collect();
    // The lip's thickness: the largest distance from a lower-lip point to its nearest
    // lower-lip neighbour.
    let thickness = anchors
        .lower
        .iter()
        .enumerate()
        .filter_map(|(i, &a)| {
            let at = local(a)?;
            lower
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != i)
                .map(|(_, d)| d[at])
                .filter(|d| *d > 0.0)
                .min_by(f32::total_cmp)
        })
        .filter(|d| d.is_finite())
        .max_by(f32::total_cmp);
    let Some(thickness) = thickness else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for &v in zone {
        let Some(i) = local(v) else { continue };
        let nearest = lower.iter().map(|d| d[i]).fold(f32::INFINITY, f32::min);
        if !nearest.is_finite() {
            continue;
        }
        let reach = 1.0 - smoothstep(0.5 * thickness, thickness, nearest);
        if reach <= 0.0 {
            continue;
        }
        // Inverse-square weights; an anchor itself keeps its own share.
        let (mut num, mut den) = (0.0f64, 0.0f64);
        let mut exact = None;
        for (d, share) in lower
            .iter()
            .map(|d| (d[i], 1.0))
            .chain(still.iter().map(|d| (d[i], 0.0)))
        {
            if d == 0.0 {
                exact = Some(share);
                break;
            }
            if d.is_finite() {
                let w = 1.0 / f64::from(d * d);
                num += w * share;
                den += w;
            }
        }
        let share = exact.unwrap_or(if den > 0.0 { num / den } else { 0.0 }) * f64::from(reach);
        if share > 0.0 {
            out.push((v, share as f32));
        }
    }
    out
}

/// The weights to add to a jaw FAP's riders: for each vertex of `shares` where the riders'
/// sum `current(v)` falls short of `share · cap(v)`, the difference. `cap(v)` is what
/// would carry `v` exactly with the jaw (1 minus the jaw zone's own share).
pub(super) fn fill(
    shares: &[(u32, f32)],
    current: impl Fn(u32) -> f64,
    cap: impl Fn(u32) -> f64,
) -> Vec<(u32, f32)> {
    shares
        .iter()
        .filter_map(|&(v, share)| {
            let add = f64::from(share) * cap(v).max(0.0) - current(v);
            (add > 1e-6).then_some((v, add as f32))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deform::total::strip;

    #[test]
    fn the_fill_tops_up_between_the_points_and_stops_at_the_still_ones() {
        let (p, t) = strip(9);
        let zone: Vec<u32> = (0..18).collect();
        // Lower-lip points at columns 0 and 2 (row 0), a corner at column 8.
        let anchors = Anchors {
            lower: vec![0, 4],
            still: vec![16],
        };
        let add = fill(&shares(&p, &t, &zone, &anchors), |_| 0.0, |_| 1.0);
        let at = |v: u32| add.iter().find(|w| w.0 == v).map_or(0.0, |w| w.1);
        // The points themselves take all of the jaw, and the vertex between them nearly all
        // (the far corner keeps a weight of 1/49 against their 1 and 1).
        assert_eq!(at(0), 1.0);
        assert_eq!(at(4), 1.0);
        assert!(at(2) > 0.98, "{}", at(2));
        // Toward the corner the share falls, and the corner takes none.
        assert!(at(8) < at(6) && at(6) < 1.0);
        assert_eq!(at(16), 0.0);
    }

    #[test]
    fn the_fill_never_takes_away_or_goes_past_the_jaw() {
        let (p, t) = strip(5);
        let zone: Vec<u32> = (0..10).collect();
        let anchors = Anchors {
            lower: vec![0, 8],
            still: vec![],
        };
        // Riders already at the cap leave nothing to add; a cap of 0.5 is never passed.
        assert!(fill(&shares(&p, &t, &zone, &anchors), |_| 0.5, |_| 0.5).is_empty());
        let add = fill(&shares(&p, &t, &zone, &anchors), |_| 0.1, |_| 0.5);
        assert!(add.iter().all(|w| w.1 <= 0.4 + 1e-6), "{add:?}");
    }

    #[test]
    fn one_point_or_a_disconnected_zone_adds_nothing() {
        let (p, t) = strip(4);
        let zone: Vec<u32> = (0..8).collect();
        let one = Anchors {
            lower: vec![0],
            still: vec![],
        };
        assert!(fill(&shares(&p, &t, &zone, &one), |_| 0.0, |_| 1.0).is_empty());
        let apart = Anchors {
            lower: vec![0, 6],
            still: vec![],
        };
        assert!(fill(&shares(&p, &[], &zone, &apart), |_| 0.0, |_| 1.0).is_empty());
    }
}
