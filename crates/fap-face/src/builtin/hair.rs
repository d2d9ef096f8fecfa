//! The hair: where it starts on the head (the hairline, high on the forehead, down in
//! front of the ears, over them and down to the nape), how thick it stands over the skull,
//! and its colour, streaked along the strands.

use super::head::gauss;
use crate::smoothstep::smoothstep;

/// How thick the hair stands on the crown.
const CROWN_DEPTH: f32 = 9.0;
/// How thick it stands on the sides and the back.
const SIDE_DEPTH: f32 = 6.5;
/// Over how much height above the hairline it grows to its full thickness.
const RISE: f32 = 14.0;
/// Over how much height the hairline's colour fades from skin to hair.
const EDGE: f32 = 1.6;

/// The hairline's height at a point of the head whose direction from the axis has cosine
/// `front` with the gaze (1 the face's middle, 0 the sides, -1 the back) and whose
/// distance from the face's middle plane is `ax`: a high forehead with the temples a
/// little higher, sideburns in front of the ears, above the ears, and the nape at the back.
pub(super) fn hairline(front: f32, ax: f32) -> f32 {
    let forehead = 90.0 + 4.0 * gauss(ax - 40.0, 8.0);
    let above_ears = 40.0;
    let sideburn = -10.0 * gauss(front - 0.38, 0.07);
    let nape = -50.0;
    forehead
        + (above_ears - forehead) * smoothstep(0.75, 0.3, front)
        + sideburn
        + (nape - above_ears) * smoothstep(-0.3, -0.95, front)
}

/// How far the hair stands out of the skull at height `y` there (0 below the hairline).
pub(super) fn depth(front: f32, ax: f32, y: f32) -> f32 {
    let line = hairline(front, ax);
    let full = SIDE_DEPTH + (CROWN_DEPTH - SIDE_DEPTH) * smoothstep(60.0, 120.0, y);
    full * smoothstep(line, line + RISE, y)
}

/// How much thicker (or thinner, below 0) the hair stands at angle `a` around the head
/// (0 the front) and height `y`: clumps along the strands, which run down from the crown,
/// so that the hair's outline and shading are not one smooth shell. Within ±0.22.
pub(super) fn clumps(a: f32, y: f32) -> f32 {
    0.13 * (14.0 * a + 0.045 * y).sin() + 0.09 * (23.0 * a - 0.03 * y + 1.0).sin()
}

/// How much of the colour at height `y` there is hair: 0 below the hairline, 1 above it,
/// with a soft edge (no stairs where the texture's rows cross the line).
///
/// `step` is how much `front` changes from one texel to the next around the head: where
/// the line runs steeply (the temples, behind the ears), the edge widens by the height the
/// line climbs over two texels, so that it is as soft across the line as along it.
pub(super) fn cover(front: f32, ax: f32, y: f32, step: f32) -> f32 {
    let line = hairline(front, ax);
    let climb = (hairline(front + step, ax) - hairline(front - step, ax)).abs();
    let edge = EDGE.max(climb);
    smoothstep(line - 0.5 * edge, line + 0.5 * edge, y)
}

/// The hair's colour at column parameter `u` (around the head) and height `y`: dark
/// brown, streaked irregularly along the strands (which run down from the crown), with a
/// sheen where the light catches the top.
pub(super) fn colour(u: f32, y: f32) -> [f32; 3] {
    // Strands: noise stretched along them (down from the crown), at two scales.
    let strands = 0.65 * noise(u * 260.0, y * 0.09) + 0.35 * noise(u * 610.0 + 17.0, y * 0.21);
    // A sheen where the light catches the top of the head.
    let sheen = 0.16 * gauss(y - 108.0, 9.0) * (u * std::f32::consts::TAU).cos().max(0.0);
    let k = 0.8 + 0.4 * strands + sheen;
    [58.0 * k, 40.0 * k, 30.0 * k]
}

/// Value noise in 0..1 at (x, y): smooth between hashed values on the integer lattice.
fn noise(x: f32, y: f32) -> f32 {
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let h = |i: f32, j: f32| lattice(x0 as i32 + i as i32, y0 as i32 + j as i32);
    let top = h(0.0, 0.0) + (h(1.0, 0.0) - h(0.0, 0.0)) * sx;
    let bottom = h(0.0, 1.0) + (h(1.0, 1.0) - h(0.0, 1.0)) * sx;
    top + (bottom - top) * sy
}

/// A value in 0..1 hashed from a lattice point (the same on every run).
fn lattice(i: i32, j: i32) -> f32 {
    let mut h = (i as u32).wrapping_mul(0x9E37_79B1) ^ (j as u32).wrapping_mul(0x85EB_CA77);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^= h >> 12;
    (h & 0xFFFF) as f32 / 65535.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hairline_is_high_in_front_above_the_ears_and_low_at_the_nape() {
        let forehead = hairline(1.0, 0.0);
        assert!((80.0..95.0).contains(&forehead), "{forehead}");
        assert!((35.0..45.0).contains(&hairline(0.0, 70.0)));
        assert!(hairline(-1.0, 0.0) < -40.0);
    }

    #[test]
    fn the_noise_stays_in_range_and_is_smooth() {
        for i in 0..200 {
            let (x, y) = (i as f32 * 0.37, i as f32 * 0.11);
            let n = noise(x, y);
            assert!((0.0..=1.0).contains(&n), "{n}");
            assert!((noise(x + 1e-3, y) - n).abs() < 0.01);
        }
    }

    #[test]
    fn the_hair_grows_from_nothing_at_the_line_and_its_colour_edge_is_soft() {
        let line = hairline(1.0, 0.0);
        assert_eq!(depth(1.0, 0.0, line - 1.0), 0.0);
        assert!(depth(1.0, 0.0, line + RISE) > SIDE_DEPTH - 1e-3);
        let mid = cover(1.0, 0.0, line, 0.0);
        assert!((0.4..0.6).contains(&mid), "{mid}");
        assert_eq!(cover(1.0, 0.0, line - EDGE, 0.0), 0.0);
        assert_eq!(cover(1.0, 0.0, line + EDGE, 0.0), 1.0);
    }
}
