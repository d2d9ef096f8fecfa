//! The head: a lathed profile (a skull and jaw of adult proportions, a neck widening into
//! the shoulders, the hair's volume over the skull) with nose, brows, eye sockets,
//! cheekbones, cheeks, lips and chin shaped on its front, and its skin mesh, slit at the
//! mouth and carved behind the eyes. Everything here is a function of the head's shape
//! alone, so another head can replace this module.

use super::hair;
use super::part::Part;
use super::{MOUTH_HALF_WIDTH, MOUTH_Y};
use crate::smoothstep::smoothstep;

/// The brows' middle line at their inner end, y.
pub(super) const BROW_Y: f32 = 42.0;
/// How much higher the brows' middle is than their ends.
pub(super) const BROW_ARCH: f32 = 2.5;

/// The top of the head (the crown, before the hair), y.
const Y_TOP: f32 = 130.0;
/// The bottom of the mesh (where the neck meets the shoulders and is cut), y.
const Y_BOTTOM: f32 = -190.0;
/// Quads around the head.
const COLUMNS: usize = 80;

/// The height from which the cranium closes over the top: a superellipse dome.
const CAP_FROM: f32 = 50.0;

/// The head's half width at each height (y, half width) below the dome, top to bottom:
/// the cranium widest above the ears, the temples, the cheekbones, the jaw narrowing from its angle
/// (below the mouth) to the chin. Adult proportions in millimetres.
const HALF_WIDTH: [(f32, f32); 10] = [
    (50.0, 76.0),
    (35.0, 74.5),
    (20.0, 71.0),
    (5.0, 71.5),
    (-15.0, 68.0),
    (-35.0, 63.0),
    (-55.0, 58.0),
    (-70.0, 52.0),
    (-84.0, 38.0),
    (-96.0, 22.0),
];
/// The depth of the face's middle in front of the head's axis at each height (before the
/// nose, brows, lips and chin are shaped on): the forehead leaning back, the face flat.
const FRONT_DEPTH: [(f32, f32); 8] = [
    (50.0, 89.0),
    (30.0, 90.0),
    (10.0, 90.0),
    (-30.0, 88.0),
    (-50.0, 86.0),
    (-70.0, 83.0),
    (-86.0, 78.0),
    (-96.0, 66.0),
];
/// The depth of the back of the head behind its axis at each height: the occiput, then
/// the skull's base curving in to the neck.
const BACK_DEPTH: [(f32, f32); 6] = [
    (50.0, 104.0),
    (30.0, 101.0),
    (0.0, 93.0),
    (-25.0, 80.0),
    (-45.0, 64.0),
    (-70.0, 50.0),
];

/// The value of a profile given as (y, value) keys from top to bottom at height `y`: a
/// Catmull-Rom spline through them, held at the end values beyond them.
fn profile(keys: &[(f32, f32)], y: f32) -> f32 {
    let n = keys.len();
    let Some(i) = (0..n.saturating_sub(1)).find(|&i| y >= keys[i + 1].0) else {
        return keys.last().map_or(0.0, |k| k.1);
    };
    if y >= keys[0].0 {
        return keys[0].1;
    }
    let at = |j: isize| keys[j.clamp(0, n as isize - 1) as usize].1;
    let i = i as isize;
    let (y0, y1) = (keys[i as usize].0, keys[i as usize + 1].0);
    let t = (y0 - y) / (y0 - y1);
    let (p0, p1, p2, p3) = (at(i - 1), at(i), at(i + 1), at(i + 2));
    let t2 = t * t;
    0.5 * (2.0 * p1
        + (p2 - p0) * t
        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
        + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t2 * t)
}

/// The distance from the axis, at the angle whose sine and cosine are `s` and `c`, to a
/// cross-section `half_width` wide on each side, `front` deep in front and `back` behind:
/// a superellipse of exponent `n` (2 an ellipse; more is squarer) in each half.
fn section(s: f32, c: f32, half_width: f32, front: f32, back: f32, n: f32) -> f32 {
    let depth = if c >= 0.0 { front } else { back };
    if half_width <= 0.0 || depth <= 0.0 {
        return 0.0;
    }
    let sum = (s.abs() / half_width).powf(n) + (c.abs() / depth).powf(n);
    if sum <= 0.0 { 0.0 } else { sum.powf(-1.0 / n) }
}

/// A Gaussian bump of width `sigma` at distance `d`.
pub(super) fn gauss(d: f32, sigma: f32) -> f32 {
    (-(d * d) / (2.0 * sigma * sigma)).exp()
}

/// The brows' middle line at `ax` from the face's middle: arched between their ends.
pub(super) fn brow_line_y(ax: f32) -> f32 {
    BROW_Y + BROW_ARCH * (std::f32::consts::PI * ((ax - 12.0) / 34.0).clamp(0.0, 1.0)).sin()
}

/// Half the brows' thickness at `ax` from the face's middle: 2.6 at their inner end,
/// tapering to 1.2 at their outer end.
pub(super) fn brow_half_width(ax: f32) -> f32 {
    2.6 - 1.4 * ((ax - 12.0) / 34.0).clamp(0.0, 1.0)
}

/// Column parameter u in 0..1 to the angle about the vertical axis (0 = front), denser at
/// the front where the features are.
pub(super) fn phi(u: f32) -> f32 {
    let s = 2.0 * u - 1.0;
    std::f32::consts::PI * (0.5 * s + 0.5 * s * s * s)
}

/// The rows of the head grid, top to bottom: finer around the eyes and the mouth, and
/// under the jaw, where the surface turns.
pub(super) fn rows() -> Vec<f32> {
    let mut out = vec![Y_TOP];
    let mut y = 125.0;
    while y > -29.0 {
        out.push(y);
        // Twice as fine around the eyes, where the skin is carved behind the lids.
        y -= if (2.0..=52.0).contains(&y) { 2.5 } else { 5.0 };
    }
    let mut y = -30.0;
    while y > -71.0 {
        out.push(y);
        y -= 2.0;
    }
    // Under the jaw the surface turns from the chin's front to its underside, nearly
    // flat: rows 1.5 apart there, so that the underside is more than a few long quads
    // (its outline and its edge at the neck stay smooth as the jaw drops).
    let mut y = -74.0;
    while y > -151.0 {
        out.push(y);
        y -= if (-92.0..=-78.0).contains(&y) {
            1.5
        } else {
            4.0
        };
    }
    let mut y = -155.0;
    while y >= Y_BOTTOM - 0.1 {
        out.push(y);
        y -= 5.0;
    }
    out
}

/// The parts of the face's relief ([`relief`]) that depend on the height alone: each
/// term's factor along y, computed once a row.
#[derive(Clone, Copy, Debug)]
struct ReliefRow {
    y: f32,
    nose_along: f32,
    nose_width: f32,
    wings: f32,
    sockets: f32,
    brow: f32,
    cheeks: f32,
    cheekbones: f32,
    hollows: f32,
    philtrum: f32,
    upper_lip: f32,
    lower_lip: f32,
    fold: f32,
    chin: f32,
}

impl ReliefRow {
    fn at(y: f32) -> ReliefRow {
        // Nose: a ridge growing toward the tip, wings beside it, ending at the base
        // (y = -28).
        let nose_along = if y > -16.0 {
            smoothstep(32.0, -16.0, y)
        } else {
            gauss(y + 16.0, 5.0)
        };
        ReliefRow {
            y,
            nose_along,
            nose_width: 4.0 + 6.0 * smoothstep(30.0, -18.0, y),
            wings: gauss(y + 21.0, 4.0),
            // Eye sockets and the brow ridge above them.
            sockets: gauss(y - 22.0, 8.0),
            brow: gauss(y - BROW_Y, 5.0),
            cheeks: gauss(y + 12.0, 12.0),
            // The cheekbones, below and outside the eyes, and the hollow under them.
            cheekbones: gauss(y - 4.0, 7.0),
            hollows: gauss(y + 38.0, 10.0),
            philtrum: smoothstep(-30.0, -34.0, y) * smoothstep(-47.0, -43.0, y),
            // Lips: upper and lower bulges meeting on the mouth line.
            upper_lip: gauss(y - (MOUTH_Y + 3.0), 3.0),
            lower_lip: gauss(y - (MOUTH_Y - 3.5), 3.5),
            // The fold under the lower lip, and the chin's pad.
            fold: gauss(y - (MOUTH_Y - 12.0), 3.5),
            chin: gauss(y + 86.0, 7.0),
        }
    }
}

/// The shape on the front of the face: a depth offset at x on the row `row`.
fn relief(x: f32, row: &ReliefRow) -> f32 {
    let y = row.y;
    let ax = x.abs();
    let nose = 22.0 * row.nose_along * gauss(x, row.nose_width);
    let wings = 6.0 * gauss(ax - 9.0, 3.5) * row.wings;
    let sockets = -9.0 * gauss(ax - 30.0, 11.0) * row.sockets;
    let brow = 4.0 * row.brow * smoothstep(55.0, 40.0, ax);
    let cheeks = 5.0 * gauss(ax - 38.0, 12.0) * row.cheeks;
    let cheekbones =
        4.0 * gauss(ax - 50.0, 9.0) * row.cheekbones - 2.5 * gauss(ax - 48.0, 9.0) * row.hollows;
    // The fold from each nose wing to beside the mouth's corner (a groove with the cheek
    // rounding above it) and the philtrum's two ridges.
    let (a, b) = ([13.0, -20.0], [29.0, -58.0]);
    let (fold_d, fold_along) = segment_distance([ax, y], a, b);
    let cheek_side = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (ax - a[0]) > 0.0;
    let along_fade = (std::f32::consts::PI * fold_along).sin().max(0.0);
    let rounding = if cheek_side {
        0.9 * gauss(fold_d - 4.5, 3.0)
    } else {
        0.0
    };
    let nasolabial = (-1.4 * gauss(fold_d, 2.2) + rounding) * along_fade;
    let philtrum = 0.7 * gauss(ax - 4.0, 1.4) * row.philtrum;
    let upper = 4.0 * row.upper_lip * (-(x / 24.0).powi(4)).exp();
    let lower = 3.5 * row.lower_lip * (-(x / 22.0).powi(4)).exp();
    let fold = -2.0 * row.fold * gauss(x, 14.0);
    let chin = 4.5 * gauss(x, 14.0) * row.chin;
    nose + wings
        + neck_relief(ax, y)
        + sockets
        + brow
        + cheeks
        + cheekbones
        + nasolabial
        + philtrum
        + upper
        + lower
        + fold
        + chin
}

/// The shape on the front of the neck at (|x|, y): the two muscles running from behind the
/// ears down to the breastbone (a V), the larynx between them, the notch above the
/// breastbone and the collarbones out to the shoulders.
fn neck_relief(ax: f32, y: f32) -> f32 {
    if y > -95.0 {
        return 0.0;
    }
    let t = ((-100.0 - y) / 85.0).clamp(0.0, 1.0);
    let muscle_x = 42.0 + (11.0 - 42.0) * t;
    let muscles = 3.0 * gauss(ax - muscle_x, 5.5) * smoothstep(-98.0, -115.0, y);
    let larynx = 2.2 * gauss(ax, 5.0) * gauss(y + 122.0, 6.0);
    let notch = -3.0 * gauss(ax, 7.0) * gauss(y + 178.0, 6.0);
    let collarbones = 2.5 * gauss(y - (-181.0 + 0.08 * ax), 3.0) * smoothstep(8.0, 16.0, ax);
    muscles + larynx + notch + collarbones
}

/// The distance from `p` to the segment `a`-`b`, and how far along it (0 at `a`, 1 at
/// `b`) the nearest point lies.
fn segment_distance(p: [f32; 2], a: [f32; 2], b: [f32; 2]) -> (f32, f32) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    let (ex, ey) = (p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
    ((ex * ex + ey * ey).sqrt(), t)
}

/// An angle about the head's vertical axis (0 = front), with its sine and cosine: what
/// every point of one column of the head shares.
#[derive(Clone, Copy, Debug)]
pub(super) struct Angle {
    /// The angle, radians.
    pub(super) a: f32,
    /// Its sine (toward +x).
    pub(super) s: f32,
    /// Its cosine (toward +z, the front).
    pub(super) c: f32,
}

impl Angle {
    /// The angle of column parameter u (see [`phi`]).
    pub(super) fn at(u: f32) -> Angle {
        let a = phi(u);
        let (s, c) = a.sin_cos();
        Angle { a, s, c }
    }
}

/// The head's profiles at one height: what every point of one row of the head shares, so
/// that a row of points (or of skin texels) computes them once.
#[derive(Clone, Copy, Debug)]
pub(super) struct Level {
    y: f32,
    /// How much of the skull's section is left by the dome over the top (1 below it).
    dome: f32,
    half_width: f32,
    front_depth: f32,
    back_depth: f32,
    /// How much the neck's column is there (0 above the jaw).
    neck: f32,
    /// How far the neck has widened into the shoulders (0 to 1).
    shoulders: f32,
    relief: ReliefRow,
}

impl Level {
    /// The profiles at height `y`.
    pub(super) fn at(y: f32) -> Level {
        let dome = if y > CAP_FROM {
            let t = ((y - CAP_FROM) / (Y_TOP - CAP_FROM)).min(1.0);
            (1.0 - t.powf(2.4)).max(0.0).powf(1.0 / 2.4)
        } else {
            1.0
        };
        let neck = smoothstep(-50.0, -100.0, y);
        Level {
            y,
            dome,
            half_width: profile(&HALF_WIDTH, y),
            front_depth: profile(&FRONT_DEPTH, y),
            back_depth: profile(&BACK_DEPTH, y),
            neck,
            shoulders: if neck > 0.0 {
                smoothstep(-128.0, -190.0, y).powf(1.3)
            } else {
                0.0
            },
            relief: ReliefRow::at(y),
        }
    }

    /// The skull's distance from the axis at angle `a`: the dome above [`CAP_FROM`], the
    /// profiles below it, closing under the jaw (at the chin lowest, highest at the back,
    /// where the skull's base meets the neck).
    fn skull_radius(&self, a: &Angle) -> f32 {
        let (s, c, y) = (a.s, a.c, self.y);
        let jaw_end = -80.0 - 20.0 * c.max(0.0).powi(2) + 30.0 * (-c).max(0.0);
        let close = 24.0;
        let under = if y < jaw_end + close {
            let t = ((jaw_end + close - y) / close).min(1.0);
            (1.0 - t * t).max(0.0).sqrt()
        } else {
            1.0
        };
        let n = if c >= 0.0 { 2.5 } else { 2.1 };
        self.dome * under * section(s, c, self.half_width, self.front_depth, self.back_depth, n)
    }

    /// The neck's distance from the axis at angle `a`, widening at the bottom into the
    /// slope of the shoulders; 0 above the jaw, where the skull alone is the surface.
    fn neck_radius(&self, a: &Angle) -> f32 {
        if self.neck <= 0.0 {
            return 0.0;
        }
        let k = self.shoulders;
        self.neck
            * section(
                a.s,
                a.c,
                47.0 + 73.0 * k,
                40.0 + 20.0 * k,
                66.0 + 10.0 * k,
                2.3,
            )
    }

    /// The head surface at angle `a` on this level: the skull and the neck, the face's
    /// relief on the front, the hair's volume over them.
    pub(super) fn point(&self, a: &Angle) -> [f32; 3] {
        self.surface(a).0
    }

    /// [`Level::point`], and whether the surface there is the neck's (its column stands out
    /// of the skull there).
    fn surface(&self, a: &Angle) -> ([f32; 3], bool) {
        let (s, c, y) = (a.s, a.c, self.y);
        let (rh, rn) = (self.skull_radius(a), self.neck_radius(a));
        let r = if rn > 0.0 {
            (rh.powi(4) + rn.powi(4)).powf(0.25)
        } else {
            rh
        };
        let mut p = [r * s, y, r * c];
        let front = c.max(0.0).powi(2);
        if front > 0.0 {
            p[2] += relief(p[0], &self.relief) * front;
        }
        let depth = hair::depth(c, p[0].abs(), y);
        if depth > 0.0 {
            let t = depth * (1.0 + hair::clumps(a.a, y));
            let up = smoothstep(CAP_FROM, Y_TOP, y);
            p[0] += s * t * (1.0 - up);
            p[2] += c * t * (1.0 - up);
            p[1] += t * up;
        }
        (p, rn > rh)
    }
}

/// The head surface at column parameter u and height y (see [`Level::point`]).
pub(super) fn head_point(u: f32, y: f32) -> [f32; 3] {
    Level::at(y).point(&Angle::at(u))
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
    let level = Level::at(y);
    let at = |u: f32| level.point(&Angle::at(u));
    let (p_lo, p_hi) = (at(lo), at(hi));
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
        let p = at(u);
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
    (u, at(u))
}

/// The face's band of heights (from above the brows to below the chin), which gets most
/// of the skin texture's rows: `FACE_BAND_V` of them.
const FACE_BAND: (f32, f32) = (96.0, -105.0);
const FACE_BAND_V: (f32, f32) = (0.14, 0.9);

/// The skin texture's v at height y (0 at the top of the head `y_top`, 1 at the bottom of
/// the neck `y_bot`): piecewise linear, with the face's band three times as dense as the
/// hair and neck, so that brows, lashes and lips stay sharp.
pub(super) fn skin_v(y: f32, y_top: f32, y_bot: f32) -> f32 {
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
    /// For each vertex, whether it lies on the neck (where the neck's column, not the
    /// skull, makes the surface): the jaw does not move the neck.
    pub(super) on_neck: Vec<bool>,
}

/// The head's skin, with the mouth slit open and, where `socket(x, y)` gives a depth, the
/// skin kept behind it (the eye sockets, behind the eyeballs and lids).
pub(super) fn skin(socket: impl Fn(f32, f32) -> Option<f32>) -> Skin {
    let ys = rows();
    let (y_top, y_bot) = (ys[0], ys[ys.len() - 1]);
    let mut part = Part::default();
    let mut on_neck = Vec::new();
    let cols = COLUMNS + 1;
    let angles: Vec<Angle> = (0..cols)
        .map(|i| Angle::at(i as f32 / COLUMNS as f32))
        .collect();
    let mut carved = Vec::new();
    for &y in &ys {
        let level = Level::at(y);
        for (i, angle) in angles.iter().enumerate() {
            let u = i as f32 / COLUMNS as f32;
            let (mut p, neck) = level.surface(angle);
            // The eye sockets: under the lids and behind the opening, the skin lies behind
            // the eye, so that no skin shows in front of the eyeball (the head's curve would
            // otherwise hide its inner side, and the iris would look crossed).
            let mut deep = false;
            if p[2] > 0.0
                && let Some(limit) = socket(p[0], y)
                && limit < p[2]
            {
                p[2] = limit;
                deep = true;
            }
            carved.push(deep);
            part.vertex(p, [u, skin_v(y, y_top, y_bot)]);
            on_neck.push(neck);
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
            on_neck.push(false);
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
    carved.resize(part.positions.len(), false);
    // Rows go down, columns go from the back through the left... to the back:
    // (r, i) -> (r+1, i) -> (r+1, i+1) -> (r, i+1) is counter-clockwise outside.
    let quads: Vec<[u32; 4]> = (0..ys.len() - 1)
        .flat_map(|r| (0..COLUMNS).map(move |i| (r, i)))
        .map(|(r, i)| [below(r, i), at(r + 1, i), at(r + 1, i + 1), below(r, i + 1)])
        .collect();
    let is_wall = |q: &[u32; 4]| q.iter().any(|&v| carved[v as usize]);
    // The vertices of the skin a viewer sees (corners of quads with no carved corner).
    let mut seen = vec![false; part.positions.len()];
    for q in quads.iter().filter(|q| !is_wall(q)) {
        for &v in q {
            seen[v as usize] = true;
        }
    }
    let mut wall_copy: std::collections::HashMap<u32, u32> = std::collections::HashMap::new();
    for q in &quads {
        let [a, b, c, d] = if is_wall(q) {
            // A quad of the socket's wall: its corners that visible skin shares are copies,
            // so that the wall's steep triangles do not bend the normals of the visible skin
            // around the lids (they showed as boxes around the eyes).
            q.map(|v| {
                if !seen[v as usize] {
                    return v;
                }
                *wall_copy.entry(v).or_insert_with(|| {
                    let (p, uv) = (part.positions[v as usize], part.uv[v as usize]);
                    part.vertex(p, uv)
                })
            })
        } else {
            *q
        };
        part.quad(a, b, c, d);
    }
    let pivot = part.anchor([0.0, -125.0, -12.0]);
    on_neck.resize(part.positions.len(), false);
    Skin {
        part,
        slit,
        pivot,
        on_neck,
    }
}

/// The heights of the skin texture's top (v = 0) and bottom (v = 1) rows.
pub(super) fn skin_heights() -> (f32, f32) {
    let ys = rows();
    (ys[0], ys[ys.len() - 1])
}
