//! The head: a lathed profile (an ellipsoid with a neck) with nose, brows, eye sockets,
//! cheeks, lips and chin shaped on its front, and its skin mesh, slit at the mouth and
//! carved behind the eyes. Everything here is a function of the head's shape alone, so
//! another head can replace this module.

use super::part::Part;
use super::{MOUTH_HALF_WIDTH, MOUTH_Y};
use crate::smoothstep::smoothstep;

/// The brows' middle line at their inner end, y.
pub(super) const BROW_Y: f32 = 32.0;
/// How much higher the brows' middle is than their ends.
pub(super) const BROW_ARCH: f32 = 2.5;

/// The centre height of the head's ellipsoid.
const YC: f32 = 8.0;
/// Its half width (x).
const RX: f32 = 76.0;
/// Its half height above `YC`.
const RY_UP: f32 = 120.0;
/// Its half height below `YC`.
const RY_LOW: f32 = 138.0;
/// Its half depth (z).
const RZ: f32 = 90.0;
/// Quads around the head.
const COLUMNS: usize = 80;

/// A Gaussian bump of width `sigma` at distance `d`.
pub(super) fn gauss(d: f32, sigma: f32) -> f32 {
    (-(d * d) / (2.0 * sigma * sigma)).exp()
}

/// The brows' middle line at `ax` from the face's middle: arched between their ends.
pub(super) fn brow_line_y(ax: f32) -> f32 {
    BROW_Y + BROW_ARCH * (std::f32::consts::PI * ((ax - 12.0) / 34.0).clamp(0.0, 1.0)).sin()
}

/// Column parameter u in 0..1 to the angle about the vertical axis (0 = front), denser at
/// the front where the features are.
pub(super) fn phi(u: f32) -> f32 {
    let s = 2.0 * u - 1.0;
    std::f32::consts::PI * (0.5 * s + 0.5 * s * s * s)
}

/// The rows of the head grid, top to bottom: finer around the mouth.
pub(super) fn rows() -> Vec<f32> {
    let mut out = vec![YC + RY_UP];
    let mut y = 125.0;
    while y > -29.0 {
        out.push(y);
        // Twice as fine around the eyes, where the skin is carved behind the lids.
        y -= if (2.0..=42.0).contains(&y) { 2.5 } else { 5.0 };
    }
    let mut y = -30.0;
    while y > -71.0 {
        out.push(y);
        y -= 2.0;
    }
    let mut y = -75.0;
    while y > -171.0 {
        out.push(y);
        y -= 5.0;
    }
    out
}

/// The shape on the front of the face: a depth offset at (x, y).
fn relief(x: f32, y: f32) -> f32 {
    let ax = x.abs();
    // Nose: a ridge growing toward the tip, wings beside it, ending at the base (y = -28).
    let along = if y > -16.0 {
        smoothstep(32.0, -16.0, y)
    } else {
        gauss(y + 16.0, 5.0)
    };
    let width = 4.0 + 6.0 * smoothstep(30.0, -18.0, y);
    let nose = 22.0 * along * gauss(x, width);
    let wings = 6.0 * gauss(ax - 9.0, 3.5) * gauss(y + 21.0, 4.0);
    // Eye sockets and the brow ridge above them.
    let sockets = -9.0 * gauss(ax - 30.0, 11.0) * gauss(y - 22.0, 8.0);
    let brow = 4.0 * gauss(y - BROW_Y, 5.0) * smoothstep(55.0, 40.0, ax);
    let cheeks = 5.0 * gauss(ax - 38.0, 12.0) * gauss(y + 12.0, 12.0);
    // Lips: upper and lower bulges meeting on the mouth line; the philtrum above.
    let upper = 4.0 * gauss(y - (MOUTH_Y + 3.0), 3.0) * (-(x / 24.0).powi(4)).exp();
    let lower = 3.5 * gauss(y - (MOUTH_Y - 3.5), 3.5) * (-(x / 22.0).powi(4)).exp();
    let chin = 8.0 * gauss(x, 16.0) * gauss(y + 92.0, 9.0);
    nose + wings + sockets + brow + cheeks + upper + lower + chin
}

/// The head surface at column parameter u and height y.
pub(super) fn head_point(u: f32, y: f32) -> [f32; 3] {
    let a = phi(u);
    let (s, c) = a.sin_cos();
    let ry = if y >= YC { RY_UP } else { RY_LOW };
    let k = (1.0 - ((y - YC) / ry).powi(2)).max(0.0).sqrt();
    let rh = k / ((s / RX).powi(2) + (c / RZ).powi(2)).sqrt();
    // The neck: a column, narrower at the front.
    let rn = 44.0 - 6.0 * c;
    let neck = smoothstep(-60.0, -120.0, y);
    let r = if rh > 0.0 {
        (rh.powi(6) + (rn * neck).powi(6)).powf(1.0 / 6.0)
    } else {
        rn * neck
    };
    let mut p = [r * s, y, r * c];
    let front = c.max(0.0).powi(2);
    p[2] += relief(p[0], y) * front;
    p
}

/// The front of the head (before the eye sockets are carved) at (x, y): the z of the
/// head surface there, found on the lathed profile.
pub(super) fn surface_z(x: f32, y: f32) -> f32 {
    front_at(x, y).1[2]
}

/// The column parameter u of the front of the head at (x, y), and the head's point there.
pub(super) fn front_at(x: f32, y: f32) -> (f32, [f32; 3]) {
    // x grows with u on the front half, from the middle (u = 0.5) toward the side: the
    // Illinois variant of regula falsi on that bracket, to within 0.001 units.
    let (mut lo, mut hi) = if x >= 0.0 {
        (0.5f32, 0.75f32)
    } else {
        (0.25, 0.5)
    };
    let (p_lo, p_hi) = (head_point(lo, y), head_point(hi, y));
    let (mut f_lo, mut f_hi) = (p_lo[0] - x, p_hi[0] - x);
    if f_lo >= 0.0 {
        return (lo, p_lo);
    }
    if f_hi <= 0.0 {
        return (hi, p_hi);
    }
    let mut side = 0i8;
    for _ in 0..24 {
        let u = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        let p = head_point(u, y);
        let fu = p[0] - x;
        if fu.abs() < 1e-3 {
            return (u, p);
        }
        if fu < 0.0 {
            (lo, f_lo) = (u, fu);
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            (hi, f_hi) = (u, fu);
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    let u = 0.5 * (lo + hi);
    (u, head_point(u, y))
}

/// The face's band of heights (from above the brows to below the chin), which gets most
/// of the skin texture's rows: `FACE_BAND_V` of them.
const FACE_BAND: (f32, f32) = (50.0, -110.0);
const FACE_BAND_V: (f32, f32) = (0.12, 0.88);

/// The skin texture's v at height y (0 at the top of the head `y_top`, 1 at the bottom of
/// the neck `y_bot`): piecewise linear, with the face's band three times as dense as the
/// hair and neck, so that brows, lashes and lips stay sharp.
fn skin_v(y: f32, y_top: f32, y_bot: f32) -> f32 {
    let (hi, lo) = FACE_BAND;
    let (v_hi, v_lo) = FACE_BAND_V;
    if y >= hi {
        v_hi * (y_top - y) / (y_top - hi)
    } else if y >= lo {
        v_hi + (v_lo - v_hi) * (hi - y) / (hi - lo)
    } else {
        v_lo + (1.0 - v_lo) * (lo - y) / (lo - y_bot)
    }
}

/// The height at skin texture coordinate v: the inverse of [`skin_v`].
pub(super) fn skin_y(v: f32, y_top: f32, y_bot: f32) -> f32 {
    let (hi, lo) = FACE_BAND;
    let (v_hi, v_lo) = FACE_BAND_V;
    if v <= v_hi {
        y_top - (y_top - hi) * v / v_hi
    } else if v <= v_lo {
        hi - (hi - lo) * (v - v_hi) / (v_lo - v_hi)
    } else {
        lo - (lo - y_bot) * (v - v_lo) / (1.0 - v_lo)
    }
}

/// The head's skin mesh, with what the feature points need of it.
pub(super) struct Skin {
    pub(super) part: Part,
    /// (column, upper vertex, lower-lip duplicate) along the slit.
    pub(super) slit: Vec<(usize, u32, u32)>,
    /// The head's pivot (feature point 7.1): an anchor vertex in the neck.
    pub(super) pivot: u32,
}

/// The head's skin, with the mouth slit open and, where `socket(x, y)` gives a depth, the
/// skin kept behind it (the eye sockets, behind the eyeballs and lids).
pub(super) fn skin(socket: impl Fn(f32, f32) -> Option<f32>) -> Skin {
    let ys = rows();
    let (y_top, y_bot) = (ys[0], ys[ys.len() - 1]);
    let mut part = Part::default();
    let cols = COLUMNS + 1;
    // The eye sockets: under the lids and behind the opening, the skin lies behind the
    // eye, so that no skin shows in front of the eyeball (the head's curve would otherwise
    // hide its inner side, and the iris would look crossed).
    for &y in &ys {
        for i in 0..cols {
            let u = i as f32 / COLUMNS as f32;
            let mut p = head_point(u, y);
            if p[2] > 0.0
                && let Some(limit) = socket(p[0], y)
            {
                p[2] = p[2].min(limit);
            }
            part.vertex(p, [u, skin_v(y, y_top, y_bot)]);
        }
    }
    let at = |r: usize, i: usize| (r * cols + i) as u32;
    let mouth_row = ys
        .iter()
        .position(|&y| (y - MOUTH_Y).abs() < 1e-3)
        .unwrap_or(0);
    let mut slit = Vec::new();
    for i in 0..cols {
        let v = at(mouth_row, i);
        let p = part.positions[v as usize];
        if p[2] > 0.0 && p[0].abs() < MOUTH_HALF_WIDTH - 0.5 {
            let uv = part.uv[v as usize];
            let d = part.vertex(p, uv);
            slit.push((i, v, d));
        }
    }
    let below = |r: usize, i: usize| -> u32 {
        if r == mouth_row
            && let Some(&(_, _, d)) = slit.iter().find(|(c, _, _)| *c == i)
        {
            return d;
        }
        at(r, i)
    };
    for r in 0..ys.len() - 1 {
        for i in 0..COLUMNS {
            // Rows go down, columns go from the back through the left... to the back:
            // (r, i) -> (r+1, i) -> (r+1, i+1) -> (r, i+1) is counter-clockwise outside.
            let (a, b) = (below(r, i), below(r, i + 1));
            part.quad(a, at(r + 1, i), at(r + 1, i + 1), b);
        }
    }
    let pivot = part.anchor([0.0, -125.0, -12.0]);
    Skin { part, slit, pivot }
}

/// The heights of the skin texture's top (v = 0) and bottom (v = 1) rows.
pub(super) fn skin_heights() -> (f32, f32) {
    let ys = rows();
    (ys[0], ys[ys.len() - 1])
}
