//! Measures of what a pose does to a mesh's surface, for tests and reports: triangles that
//! fold over (the surface passed through itself) and how far the texture is stretched.
//!
//! Both compare each triangle of a posed mesh with the same triangle at rest. A triangle is
//! **folded** when its normal has turned by more than 90 degrees. Its **stretch** is the
//! largest factor by which the pose lengthens one of its edges: a texture painted on the rest
//! mesh is drawn that much longer there, and a smear is a stretch of several times. (Edges,
//! not the map's singular values: a sliver triangle's thin direction would make those huge
//! for motions no one sees.)
//!
//! [`contacts`] measures how a pose brings the face's parts into each other: lids into the
//! eyeballs, brows down to the lids, lips behind the teeth. [`pose`] takes both on a face
//! deformed pose by pose, on its skin, lids and lips apart, and keeps each check's worst
//! pose.

use glam::Vec3;

pub mod contacts;
pub mod pose;

/// Rest triangles smaller than this (in the mesh's squared units) have no direction to
/// compare and are left out.
const DEGENERATE: f32 = 1e-12;

/// What a pose does to one mesh's triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceReport {
    /// Triangles compared (the rest triangles that are not degenerate).
    pub triangles: usize,
    /// Triangles whose normal turned by more than 90 degrees.
    pub folded: usize,
    /// The largest stretch of any triangle (1 = unchanged, 0 when none was compared).
    pub max_stretch: f32,
    /// Triangles stretched more than [`SurfaceReport::STRETCH_LIMIT`].
    pub stretched: usize,
}

impl SurfaceReport {
    /// The stretch past which a triangle counts as smeared.
    pub const STRETCH_LIMIT: f32 = 3.0;

    /// Adds `other`'s counts to these (the maximum of the stretches).
    pub fn add(&mut self, other: &SurfaceReport) {
        self.triangles += other.triangles;
        self.folded += other.folded;
        self.stretched += other.stretched;
        self.max_stretch = self.max_stretch.max(other.max_stretch);
    }
}

/// Compares every triangle of `posed` with the same triangle of `rest` (the same mesh's
/// vertices at rest and posed, indexed by `triangles`). Triangles with an index past either
/// list are left out.
pub fn surface(rest: &[[f32; 3]], posed: &[[f32; 3]], triangles: &[[u32; 3]]) -> SurfaceReport {
    let mut report = SurfaceReport::default();
    for t in triangles {
        let [Some(a), Some(b), Some(c)] = t.map(|i| rest.get(i as usize).copied().map(Vec3::from))
        else {
            continue;
        };
        let [Some(p), Some(q), Some(r)] = t.map(|i| posed.get(i as usize).copied().map(Vec3::from))
        else {
            continue;
        };
        let (e1, e2) = (b - a, c - a);
        let n_rest = e1.cross(e2);
        if n_rest.length_squared() < DEGENERATE {
            continue;
        }
        let (f1, f2) = (q - p, r - p);
        let n_posed = f1.cross(f2);
        report.triangles += 1;
        if n_rest.dot(n_posed) < 0.0 {
            report.folded += 1;
        }
        let s = stretch([a, b, c], [p, q, r]);
        report.max_stretch = report.max_stretch.max(s);
        if s > SurfaceReport::STRETCH_LIMIT {
            report.stretched += 1;
        }
    }
    report
}

/// The largest ratio of a posed edge's length to its rest length (edges that have no length
/// at rest are left out).
fn stretch(rest: [Vec3; 3], posed: [Vec3; 3]) -> f32 {
    let mut most = 0.0_f32;
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        let at_rest = rest[i].distance(rest[j]);
        if at_rest > 1e-6 {
            most = most.max(posed[i].distance(posed[j]) / at_rest);
        }
    }
    most
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn an_unmoved_or_moved_rigidly_triangle_is_neither_folded_nor_stretched() {
        let r = surface(&TRIANGLE, &TRIANGLE, &[[0, 1, 2]]);
        assert_eq!((r.triangles, r.folded, r.stretched), (1, 0, 0));
        assert!((r.max_stretch - 1.0).abs() < 1e-6);
        // Turned 60 degrees about z and moved: still 1.
        let (s, c) = (60f32.to_radians().sin(), 60f32.to_radians().cos());
        let turned: Vec<[f32; 3]> = TRIANGLE
            .iter()
            .map(|p| [c * p[0] - s * p[1] + 5.0, s * p[0] + c * p[1], p[2] - 2.0])
            .collect();
        let r = surface(&TRIANGLE, &turned, &[[0, 1, 2]]);
        assert_eq!(r.folded, 0);
        assert!((r.max_stretch - 1.0).abs() < 1e-5, "{r:?}");
    }

    #[test]
    fn a_flipped_triangle_is_folded() {
        let flipped = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
        let r = surface(&TRIANGLE, &flipped, &[[0, 1, 2]]);
        assert_eq!(r.folded, 1);
        // Tilted by 80 degrees about x: not folded.
        let (s, c) = (80f32.to_radians().sin(), 80f32.to_radians().cos());
        let tilted = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, c, s]];
        assert_eq!(surface(&TRIANGLE, &tilted, &[[0, 1, 2]]).folded, 0);
    }

    #[test]
    fn stretch_is_the_largest_lengthening_of_an_edge() {
        // x doubled, y kept: 2; y quadrupled: 4 and counted as smeared.
        let wide = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!((surface(&TRIANGLE, &wide, &[[0, 1, 2]]).max_stretch - 2.0).abs() < 1e-5);
        let tall = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 4.0, 0.0]];
        let r = surface(&TRIANGLE, &tall, &[[0, 1, 2]]);
        assert!((r.max_stretch - 4.0).abs() < 1e-5);
        assert_eq!(r.stretched, 1);
        // A shear of 1: the edge from the origin to (0, 1) now ends at (1, 1), and grows
        // from 1 to the square root of 2.
        let sheared = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
        let s = surface(&TRIANGLE, &sheared, &[[0, 1, 2]]).max_stretch;
        assert!((s - std::f32::consts::SQRT_2).abs() < 1e-5, "{s}");
    }

    #[test]
    fn degenerate_and_out_of_range_triangles_are_left_out() {
        let line = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert_eq!(surface(&line, &TRIANGLE, &[[0, 1, 2]]).triangles, 0);
        assert_eq!(surface(&TRIANGLE, &TRIANGLE, &[[0, 1, 9]]).triangles, 0);
    }
}
