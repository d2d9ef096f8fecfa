//! The built-in face, made by code at run time: a head (lathed profile with nose, brows,
//! eye sockets, cheeks, lips and chin shaped on), eyeballs with iris and pupil, four eyelid
//! sheets, upper and lower teeth, tongue and a dark mouth cavity; colours per region come
//! from textures painted by code. Every feature point a FAP moves (except the ears and the
//! pupils, which it does not have) is placed by construction, with its zone of influence,
//! and the FAPU are measured on it. See `docs/builtin-face.md`.
//!
//! Units are millimetre-like: the head is about 250 units tall, y up, the gaze along +z,
//! the face's left at +x.

use fap_format::FapId;
use fap_format::fdp::{Document, FdpBuilder, InfluenceType, PointSpec};
use glam::Vec3;

use crate::error::Error;
use crate::face::Face;
use crate::mesh::Mesh;
use crate::smoothstep::smoothstep;
use crate::texture::Texture;

/// Mouth line (the lips' contact), y.
pub const MOUTH_Y: f32 = -50.0;
/// Half the mouth width (inner corners), x.
pub const MOUTH_HALF_WIDTH: f32 = 22.0;
/// Eye centres (left, right).
pub const EYE_CENTRES: [[f32; 2]; 2] = [[30.0, 22.0], [-30.0, 22.0]];
/// Eyeball radius.
pub const EYE_RADIUS: f32 = 12.0;
/// The iris radius; the lower lid rests tangent to it.
pub const IRIS_RADIUS: f32 = 5.5;
/// How much of the iris the upper lid covers at rest (a relaxed eye; a lid at the top of
/// the iris, with white above it, is a stare).
pub const UPPER_LID_COVER: f32 = 1.2;
/// The brows' middle line at their inner end, y.
const BROW_Y: f32 = 32.0;
/// How much higher the brows' middle is than their ends.
const BROW_ARCH: f32 = 2.5;

const YC: f32 = 8.0;
const RX: f32 = 76.0;
const RY_UP: f32 = 120.0;
const RY_LOW: f32 = 138.0;
const RZ: f32 = 90.0;
const COLUMNS: usize = 80;

fn gauss(d: f32, sigma: f32) -> f32 {
    (-(d * d) / (2.0 * sigma * sigma)).exp()
}

/// Column parameter u in 0..1 to the angle about the vertical axis (0 = front), denser at
/// the front where the features are.
fn phi(u: f32) -> f32 {
    let s = 2.0 * u - 1.0;
    std::f32::consts::PI * (0.5 * s + 0.5 * s * s * s)
}

/// The rows of the head grid, top to bottom: finer around the mouth.
fn rows() -> Vec<f32> {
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
fn head_point(u: f32, y: f32) -> [f32; 3] {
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
fn skin_y(v: f32, y_top: f32, y_bot: f32) -> f32 {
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

fn rgb(r: u8, g: u8, b: u8) -> [u8; 4] {
    [r, g, b, 255]
}

/// The colour of the skin at a surface point (u, y).
fn skin_colour(u: f32, y: f32) -> [u8; 4] {
    let p = head_point(u, y);
    let (x, z) = (p[0], p[2]);
    let ax = x.abs();
    let front = phi(u).cos();
    // Hair: above a hairline that is high on the forehead and drops toward the nape.
    let hairline = if front > 0.3 {
        66.0 - 26.0 * smoothstep(1.0, 0.3, front) - 10.0 * smoothstep(20.0, 50.0, ax)
    } else {
        30.0 - 75.0 * smoothstep(0.3, -1.0, front)
    };
    if y > hairline {
        return rgb(58, 40, 30);
    }
    // Brows.
    let brow_y =
        BROW_Y + BROW_ARCH * (std::f32::consts::PI * ((ax - 12.0) / 34.0).clamp(0.0, 1.0)).sin();
    if front > 0.5 && (12.0..=47.0).contains(&ax) && (y - brow_y).abs() < 2.4 - 0.035 * (ax - 12.0)
    {
        return rgb(62, 44, 36);
    }
    // Lips: upper 5 and lower 6 units thick in the middle, thinning to the corners, with a
    // dark line where they meet.
    let lw = MOUTH_HALF_WIDTH + 1.0;
    if front > 0.5 && ax < lw {
        let k = (1.0 - (ax / lw).powi(2)).max(0.0).sqrt();
        let dy = y - MOUTH_Y;
        if dy.abs() < 1.2 {
            return rgb(120, 62, 62);
        }
        if (dy >= 0.0 && dy < 1.0 + 4.0 * k) || (dy < 0.0 && -dy < 1.0 + 5.0 * k) {
            return rgb(214, 146, 138);
        }
    }
    // Nostrils: shadows that fade into the skin, darkest in the middle.
    let skin = bare_skin(x, y, z, front);
    let k = if front > 0.8 {
        smoothstep(0.2, 0.9, gauss(ax - 6.0, 2.4) * gauss(y + 26.0, 1.6))
    } else {
        0.0
    };
    let nostril = [110.0, 62.0, 56.0];
    let c = |i: usize| (f32::from(skin[i]) + (nostril[i] - f32::from(skin[i])) * k) as u8;
    rgb(c(0), c(1), c(2))
}

/// The skin's own colour (blush and shading, no hair, brows, lips or nostrils) at (x, y, z)
/// with `front` the cosine of the angle from the front.
fn bare_skin(x: f32, y: f32, z: f32, front: f32) -> [u8; 4] {
    let ax = x.abs();
    let base = [232.0, 188.0, 160.0];
    let blush = 0.35 * gauss(ax - 40.0, 12.0) * gauss(y + 10.0, 10.0) * front.max(0.0);
    let shade = 1.0 - 0.08 * smoothstep(0.0, -1.0, z / 90.0);
    let c = |i: usize, target: f32| {
        ((base[i] * (1.0 - blush) + target * blush) * shade).clamp(0.0, 255.0) as u8
    };
    rgb(c(0, 225.0), c(1, 120.0), c(2, 120.0))
}

fn paint(width: u32, height: u32, f: impl Fn(f32, f32) -> [u8; 4] + Sync) -> Texture {
    let (w, h) = (width as usize, height as usize);
    let mut rgba = vec![0u8; w * h * 4];
    let fill = |first_row: usize, band: &mut [u8]| {
        for (k, out) in band.chunks_exact_mut(4).enumerate() {
            let (px, py) = (k % w, first_row + k / w);
            let s = (px as f32 + 0.5) / width as f32;
            let t = (py as f32 + 0.5) / height as f32;
            out.copy_from_slice(&f(s, t));
        }
    };
    // The skin (512×256, a few exponentials a texel) is painted in bands on every core:
    // it is the largest serial step of starting on the built-in face. Each texel is a
    // pure function of its position, so the picture does not depend on the split.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    if w * h < 2_048 || threads < 2 || h < 2 {
        fill(0, &mut rgba);
    } else {
        let rows = h.div_ceil(threads.min(h));
        std::thread::scope(|scope| {
            for (b, band) in rgba.chunks_mut(rows * w * 4).enumerate() {
                let fill = &fill;
                scope.spawn(move || fill(b * rows, band));
            }
        });
    }
    Texture::new(width, height, rgba)
}

/// Builder of one mesh: positions with one texture coordinate each.
#[derive(Default)]
struct Part {
    positions: Vec<[f32; 3]>,
    uv: Vec<[f32; 2]>,
    triangles: Vec<[u32; 3]>,
}

impl Part {
    fn vertex(&mut self, p: [f32; 3], uv: [f32; 2]) -> u32 {
        self.positions.push(p);
        self.uv.push(uv);
        (self.positions.len() - 1) as u32
    }

    /// A quad a-b-c-d, counter-clockwise seen from outside.
    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.triangles.push([a, b, c]);
        self.triangles.push([a, c, d]);
    }

    /// An extra vertex far from the part, in a degenerate triangle (never drawn): in a
    /// zone it makes the raised-cosine falloff nearly flat, so the zone moves rigidly.
    fn anchor(&mut self, p: [f32; 3]) -> u32 {
        let a = self.vertex(p, [0.0, 0.0]);
        self.triangles.push([a, a, a]);
        a
    }

    /// Renumbers the vertices in the order the triangles first use them (what OBJ readers
    /// do), so that indices survive an export.
    fn into_mesh(
        self,
        name: &str,
        texture: Option<&str>,
        diffuse: [f32; 3],
    ) -> Result<(Mesh, Vec<u32>), crate::mesh::IndexError> {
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

/// One `<fdp>` item being built.
struct Item {
    name: &'static str,
    mesh: &'static str,
    vertex: u32,
    zone: Vec<u32>,
    influences: Vec<(u8, &'static str, f32)>,
}

/// The parts of the built-in face, before they become a [`Face`].
pub struct BuiltinParts {
    /// The `.fdp` text (Xface's format, naming `builtin.obj`).
    pub fdp: String,
    /// The meshes, in the order of the `.fdp`'s Rest entity.
    pub meshes: Vec<Mesh>,
    /// Their textures (`skin.png`, `eye.png`, `lid_upper.png`, `lid_lower.png`), by mesh.
    pub textures: Vec<Option<Texture>>,
}

/// Nearest vertex of `part` to `p`.
fn nearest(part: &Part, p: [f32; 3]) -> u32 {
    let d = |q: [f32; 3]| Vec3::from(q).distance_squared(Vec3::from(p));
    (0..part.positions.len() as u32)
        .min_by(|&a, &b| d(part.positions[a as usize]).total_cmp(&d(part.positions[b as usize])))
        .unwrap_or(0)
}

fn select(part: &Part, f: impl Fn(u32, [f32; 3]) -> bool) -> Vec<u32> {
    (0..part.positions.len() as u32)
        .filter(|&v| f(v, part.positions[v as usize]))
        .collect()
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    Vec3::from(a).distance(Vec3::from(b))
}

struct Skin {
    part: Part,
    /// (column, upper vertex, lower-lip duplicate) along the slit.
    slit: Vec<(usize, u32, u32)>,
    pivot: u32,
}

/// The head's skin, carved behind the eyes centred at `eyes` (see [`socket_limit`]).
fn build_skin(eyes: &[[f32; 3]; 2]) -> Skin {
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
                && let Some(limit) = socket_limit(eyes, p[0], y)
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

fn sphere(part: &mut Part, centre: [f32; 3], radius: f32, stacks: usize, slices: usize) {
    let first = part.positions.len() as u32;
    for j in 0..=stacks {
        let theta = std::f32::consts::PI * j as f32 / stacks as f32;
        for i in 0..=slices {
            let psi = std::f32::consts::TAU * i as f32 / slices as f32;
            // Pole at +z (the gaze).
            let d = Vec3::new(
                theta.sin() * psi.cos(),
                theta.sin() * psi.sin(),
                theta.cos(),
            );
            part.vertex(
                (Vec3::from(centre) + radius * d).to_array(),
                [i as f32 / slices as f32, j as f32 / stacks as f32],
            );
        }
    }
    let at = |j: usize, i: usize| first + (j * (slices + 1) + i) as u32;
    for j in 0..stacks {
        for i in 0..slices {
            part.quad(at(j, i), at(j + 1, i), at(j + 1, i + 1), at(j, i + 1));
        }
    }
}

/// A box with corners `lo`..`hi`, faces outward.
fn cuboid(part: &mut Part, lo: [f32; 3], hi: [f32; 3]) {
    let c = |x: bool, y: bool, z: bool| {
        [
            if x { hi[0] } else { lo[0] },
            if y { hi[1] } else { lo[1] },
            if z { hi[2] } else { lo[2] },
        ]
    };
    // Each face has its own vertices (flat shading at the edges).
    let faces: [[(bool, bool, bool); 4]; 6] = [
        [
            (false, false, true),
            (true, false, true),
            (true, true, true),
            (false, true, true),
        ],
        [
            (true, false, false),
            (false, false, false),
            (false, true, false),
            (true, true, false),
        ],
        [
            (false, true, true),
            (true, true, true),
            (true, true, false),
            (false, true, false),
        ],
        [
            (false, false, false),
            (true, false, false),
            (true, false, true),
            (false, false, true),
        ],
        [
            (true, false, true),
            (true, false, false),
            (true, true, false),
            (true, true, true),
        ],
        [
            (false, false, false),
            (false, false, true),
            (false, true, true),
            (false, true, false),
        ],
    ];
    for f in faces {
        let v: Vec<u32> = f
            .iter()
            .map(|&(x, y, z)| part.vertex(c(x, y, z), [0.0, 0.0]))
            .collect();
        part.quad(v[0], v[1], v[2], v[3]);
    }
}

/// How far the teeth's ends lie behind their middle.
const TEETH_BEND: f32 = 6.0;
/// Half the width of the eye opening (the lid sheets' corners), about the eye centre.
const LID_HALF_WIDTH: f32 = 13.0;
/// Radius of the cylinder (about the eye's vertical axis) the lids' free edges lie on.
const LID_RADIUS: f32 = 13.2;
/// How far the upper lid sheet reaches above its free edge (it stays below the brow).
const UPPER_LID_HEIGHT: f32 = 3.2;
/// How far the lower lid sheet reaches below its free edge.
const LOWER_LID_HEIGHT: f32 = 7.0;
/// How far the lids' outer rows stand in front of the skin they blend into.
const LID_LIFT: f32 = 0.3;
/// How far the skin under the lids and behind the opening lies behind them.
const SOCKET_CLEARANCE: f32 = 2.0;
/// The row (0 the free edge, 1 the far row) from which a lid lies on the skin, `LID_LIFT`
/// in front of it: from there out the skin under it needs no carving, so the skin the
/// viewer sees around the lids keeps its shape and its shading.
const LID_MEETS_SKIN: f32 = 0.6;
/// The row up to which the skin under a lid stays behind the eyeball as well (what shows
/// between the free edge and the eyeball, from the side).
const SOCKET_EDGE: f32 = 0.3;

/// The front of the head (before the eye sockets are carved) at (x, y): the z of the
/// head surface there, found on the lathed profile.
fn surface_z(x: f32, y: f32) -> f32 {
    front_at(x, y).1[2]
}

/// The column parameter u of the front of the head at (x, y), and the head's point there.
fn front_at(x: f32, y: f32) -> (f32, [f32; 3]) {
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

/// The centre of eyeball `k` (0 left, 1 right): its front 4 units in front of the skin.
fn eye_centre(k: usize) -> [f32; 3] {
    let [x, y] = EYE_CENTRES[k];
    [x, y, surface_z(x, y) + 4.0 - EYE_RADIUS]
}

/// A lid's free edge and how its rows spread: at `dx` from the eye centre, row `flat`
/// (0 the free edge, 1 the far row) lies `edge + span * flat` above (below, for the lower
/// lid) the eye centre. The free edges are arcs that meet at the eye's corners (an almond
/// opening, not a slot); the rows above (below) follow them, flattening away from the edge.
fn lid_rows(dx: f32, up: bool) -> (f32, f32) {
    let arc = (1.0 - (dx / LID_HALF_WIDTH).powi(2)).max(0.0).sqrt();
    let (edge, height) = if up {
        (IRIS_RADIUS - UPPER_LID_COVER, UPPER_LID_HEIGHT)
    } else {
        (IRIS_RADIUS, LOWER_LID_HEIGHT)
    };
    (edge * arc, edge * (1.0 - arc) + height)
}

/// The lid's depth at `dx` from the centre of the eye at `eye`, on row `flat`, height `y`:
/// the free edge hugs the eyeball (on a cylinder about it), and the rows blend into the
/// skin, so that the lids read as folds of it, never behind it from row
/// [`LID_MEETS_SKIN`] out. (Toward the nose the head stands in front of the eyeball, so
/// there the lid rises to the skin in a crease.)
fn lid_z(eye: [f32; 3], dx: f32, flat: f32, y: f32) -> f32 {
    let hug = eye[2] + (LID_RADIUS * LID_RADIUS - dx * dx).max(0.0).sqrt();
    let skin = surface_z(eye[0] + dx, y) + LID_LIFT;
    // Toward the far row and toward the corners, the lid meets the skin it lies on.
    let k = smoothstep(0.0, 1.0, flat).max(lid_side(dx));
    let fold = hug + (skin - hug) * k;
    // Where the fold would pass behind the skin, it comes up to it by row
    // `LID_MEETS_SKIN` (it never moves back, toward the eyeball).
    let floor = skin - 20.0 * (1.0 - smoothstep(SOCKET_EDGE, LID_MEETS_SKIN, flat));
    fold.max(floor)
}

/// How far toward an eye's corner `dx` is, 0 in the middle part of the opening, 1 at the
/// corner: there the lids lie on the skin too.
fn lid_side(dx: f32) -> f32 {
    smoothstep(0.55, 1.0, dx.abs() / LID_HALF_WIDTH)
}

/// The depth the skin at (x, y) must stay behind, if (x, y) is inside the lid sheets'
/// outline of either eye: [`SOCKET_CLEARANCE`] behind the eyeball in the opening, behind
/// the lids and the eyeball near the free edges, and behind the lids alone farther out,
/// with a clearance that goes to 0 where the lids lie on the skin.
fn socket_limit(eyes: &[[f32; 3]; 2], x: f32, y: f32) -> Option<f32> {
    eyes.iter().find_map(|&eye| {
        let (dx, dy) = (x - eye[0], y - eye[1]);
        if dx.abs() > LID_HALF_WIDTH {
            return None;
        }
        // The eyeball's front is a dome (behind its middle past its outline), so skin
        // triangles between points behind it stay behind it.
        let r2 = EYE_RADIUS * EYE_RADIUS - dx * dx - dy * dy;
        let dome = eye[2] + r2.max(0.0).sqrt();
        let (up_edge, up_span) = lid_rows(dx, true);
        let (low_edge, low_span) = lid_rows(dx, false);
        let flat = if dy >= up_edge {
            (dy - up_edge) / up_span
        } else if dy <= -low_edge {
            (-dy - low_edge) / low_span
        } else {
            return Some(dome - SOCKET_CLEARANCE);
        };
        if flat > 1.0 {
            return None;
        }
        let lid = lid_z(eye, dx, flat, y);
        let front = if flat < SOCKET_EDGE {
            lid.min(dome)
        } else {
            lid
        };
        let on_skin = smoothstep(SOCKET_EDGE, LID_MEETS_SKIN, flat.max(lid_side(dx)));
        Some(front - SOCKET_CLEARANCE * (1.0 - on_skin))
    })
}

/// How far each lid sheet reaches past the eye's corners, lying on the skin.
const LID_SIDE_BAND: f32 = 3.5;
/// How far each lid sheet reaches past its far row, lying on the skin (upper, lower lid):
/// the lower band covers skin rows next to the carved socket; the upper one is short, so
/// that the sheet ends below the brows (which move).
const LID_FAR_BAND: [f32; 2] = [0.3, 2.5];

/// The lid sheets' texture coordinates: `s` across (0 at the left eye's inner side), `t`
/// from the free edge (0) to the end of the far band (1); returns (dx, distance from the
/// free edge).
fn lid_texel_place(s: f32, t: f32, up: bool) -> (f32, f32) {
    let dx = (LID_HALF_WIDTH + LID_SIDE_BAND) * (2.0 * s - 1.0);
    let (_, span) = lid_rows(dx, up);
    (dx, t * (span + LID_FAR_BAND[usize::from(!up)]))
}

/// A row of teeth: a box `lo`..`hi` bent back into an arch (its ends `bend` units behind
/// its middle, on a parabola), so that toward the mouth's corners the teeth recede into the
/// dark of the mouth instead of ending in a flat white face. Faces outward.
fn teeth_arch(part: &mut Part, lo: [f32; 3], hi: [f32; 3], bend: f32) {
    const COLUMNS: usize = 8;
    let half = 0.5 * (hi[0] - lo[0]);
    let mid = 0.5 * (hi[0] + lo[0]);
    let back = |x: f32| bend * ((x - mid) / half).powi(2);
    let xs: Vec<f32> = (0..=COLUMNS)
        .map(|i| lo[0] + (hi[0] - lo[0]) * i as f32 / COLUMNS as f32)
        .collect();
    // Each side has its own vertices (flat shading at the edges), as in `cuboid`.
    let point = |x: f32, y: f32, z: f32| [x, y, z - back(x)];
    for w in xs.windows(2) {
        let (x0, x1) = (w[0], w[1]);
        // Front (+z), back (−z), top (+y), bottom (−y): counter-clockwise from outside.
        let sides = [
            [
                (x0, lo[1], hi[2]),
                (x1, lo[1], hi[2]),
                (x1, hi[1], hi[2]),
                (x0, hi[1], hi[2]),
            ],
            [
                (x1, lo[1], lo[2]),
                (x0, lo[1], lo[2]),
                (x0, hi[1], lo[2]),
                (x1, hi[1], lo[2]),
            ],
            [
                (x0, hi[1], hi[2]),
                (x1, hi[1], hi[2]),
                (x1, hi[1], lo[2]),
                (x0, hi[1], lo[2]),
            ],
            [
                (x0, lo[1], lo[2]),
                (x1, lo[1], lo[2]),
                (x1, lo[1], hi[2]),
                (x0, lo[1], hi[2]),
            ],
        ];
        for side in sides {
            let v = side.map(|(x, y, z)| part.vertex(point(x, y, z), [0.0, 0.0]));
            part.quad(v[0], v[1], v[2], v[3]);
        }
    }
    // The two ends (−x, +x).
    for (x, sign) in [(lo[0], -1.0f32), (hi[0], 1.0)] {
        let corners = [
            (lo[1], lo[2]),
            (lo[1], hi[2]),
            (hi[1], hi[2]),
            (hi[1], lo[2]),
        ];
        let v = corners.map(|(y, z)| part.vertex(point(x, y, z), [0.0, 0.0]));
        if sign > 0.0 {
            part.quad(v[1], v[0], v[3], v[2]);
        } else {
            part.quad(v[0], v[1], v[2], v[3]);
        }
    }
}

/// A lid sheet in front of an eyeball: `up` for the upper lid. Row 0 is the free edge.
/// The texture is the left eye's; `mirror` flips it for the right eye. Returns the lid's
/// zone of influence (the sheet without its bands).
fn lid(part: &mut Part, eye: [f32; 3], up: bool, mirror: bool) -> Vec<u32> {
    let half = LID_HALF_WIDTH + LID_SIDE_BAND;
    // Columns: 11 across the opening, two more on each side over the side band.
    let mut columns: Vec<f32> = (0..11)
        .map(|i| LID_HALF_WIDTH * (i as f32 / 5.0 - 1.0))
        .collect();
    for side in [-1.0f32, 1.0] {
        columns.extend([side * (LID_HALF_WIDTH + 0.5 * LID_SIDE_BAND), side * half]);
    }
    columns.sort_by(f32::total_cmp);
    let band = LID_FAR_BAND[usize::from(!up)];
    let first = part.positions.len() as u32;
    let (nx, ny) = (columns.len(), 9);
    for j in 0..ny {
        for &dx in &columns {
            let (edge, span) = lid_rows(dx, up);
            // Rows 0..=6 spread over the lid, 7 and 8 over the far band.
            let (flat, from_edge) = if j <= 6 {
                let f = j as f32 / 6.0;
                (f, span * f)
            } else {
                (1.0, span + band * (j - 6) as f32 / 2.0)
            };
            let dy = edge + from_edge;
            let y = eye[1] + if up { dy } else { -dy };
            let s = (dx + half) / (2.0 * half);
            let t = from_edge / (span + band);
            let uv = [if mirror { 1.0 - s } else { s }, t];
            part.vertex([eye[0] + dx, y, lid_z(eye, dx, flat, y)], uv);
        }
    }
    let at = |j: usize, i: usize| first + (j * nx + i) as u32;
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            if up {
                part.quad(at(j, i), at(j, i + 1), at(j + 1, i + 1), at(j + 1, i));
            } else {
                part.quad(at(j, i), at(j + 1, i), at(j + 1, i + 1), at(j, i + 1));
            }
        }
    }
    // The zone: the lid itself; the bands stay on the skin while the lid moves.
    (0..=6)
        .flat_map(|j| {
            columns
                .iter()
                .enumerate()
                .filter(|(_, dx)| dx.abs() <= LID_HALF_WIDTH)
                .map(move |(i, _)| at(j, i))
        })
        .collect()
}

/// The parts of the built-in face.
///
/// # Errors
/// None in practice (the construction is tested); a defect in it would show as an index
/// error here rather than a panic.
pub fn parts() -> Result<BuiltinParts, Error> {
    let eyes = [eye_centre(0), eye_centre(1)];
    let Skin {
        part: skin,
        slit,
        pivot,
    } = build_skin(&eyes);
    let mut items: Vec<Item> = Vec::new();
    let sp = |v: u32| skin.positions[v as usize];
    let lip_front = slit
        .iter()
        .map(|&(_, v, _)| sp(v)[2])
        .fold(f32::MIN, f32::max);
    let slit_at = |x: f32| -> (u32, u32) {
        slit.iter()
            .min_by(|a, b| (sp(a.1)[0] - x).abs().total_cmp(&(sp(b.1)[0] - x).abs()))
            .map_or((0, 0), |&(_, u, l)| (u, l))
    };
    let mut lower_lip = vec![false; skin.positions.len()];
    for &(_, _, l) in &slit {
        lower_lip[l as usize] = true;
    }
    let is_lower = |v: u32| lower_lip[v as usize];
    let front = |p: [f32; 3]| p[2] > 20.0;
    let ym = MOUTH_Y;
    let w = MOUTH_HALF_WIDTH;
    // Inner lip points on the slit: upper (2.2, 2.6, 2.7) on its upper vertices, lower
    // (2.3, 2.8, 2.9) on the lower-lip duplicates. Each zone is the part of its own lip
    // within reach of the point (Sph, so the motion fades in every direction and the zone
    // edge never shears); the middle points also push the lip forward (FAP 17 upper, 16
    // lower).
    for (name, x0, fap, upper, push) in [
        ("2.2", 0.0, 4u8, true, Some(17u8)),
        ("2.6", w / 2.0, 8, true, None),
        ("2.7", -w / 2.0, 9, true, None),
        ("2.3", 0.0, 5, false, Some(16)),
        ("2.8", w / 2.0, 10, false, None),
        ("2.9", -w / 2.0, 11, false, None),
    ] {
        let (u, l) = slit_at(x0);
        let centre = sp(if upper { u } else { l });
        let reach = if x0 == 0.0 { w * 0.75 } else { w * 0.6 };
        let zone = select(&skin, |v, p| {
            let side = if upper {
                !is_lower(v) && p[1] >= ym - 0.1
            } else {
                is_lower(v) || p[1] < ym - 0.1
            };
            front(p) && side && dist(p, centre) <= reach
        });
        let mut influences = vec![(fap, "RaisedCosInfluenceSph", 0.5)];
        influences.extend(push.map(|f| (f, "RaisedCosInfluenceSph", 0.5)));
        items.push(Item {
            name,
            mesh: "skin",
            vertex: if upper { u } else { l },
            zone,
            influences,
        });
    }
    // Corners: stretch (6/7) and raise (12/13).
    for (name, sx, fx, fy) in [("2.4", 1.0f32, 6u8, 12u8), ("2.5", -1.0, 7, 13)] {
        let c = nearest(&skin, [sx * w, ym, lip_front - 6.0]);
        let cp = sp(c);
        let zone = select(&skin, |_, p| front(p) && dist(p, cp) <= 14.0);
        items.push(Item {
            name,
            mesh: "skin",
            vertex: c,
            zone,
            influences: vec![
                (fx, "RaisedCosInfluenceSph", 0.5),
                (fy, "RaisedCosInfluenceSph", 0.5),
            ],
        });
    }
    // The jaw: everything below the mouth line on the front, tapering sideways (WaveX).
    let chin = nearest(&skin, [0.0, -100.0, 80.0]);
    let zone = select(&skin, |v, p| {
        (is_lower(v) || p[1] < ym - 0.1 || (p[1] <= ym + 0.1 && p[0].abs() >= w - 0.5))
            && p[1] >= -125.0
            && p[0].abs() <= 60.0
            && p[2] > 0.0
    });
    items.push(Item {
        name: "2.1",
        mesh: "skin",
        vertex: chin,
        zone: zone.clone(),
        influences: vec![
            (3, "RaisedCosInfluenceWaveX", 0.5),
            (14, "RaisedCosInfluenceWaveX", 0.5),
            (15, "RaisedCosInfluenceWaveX", 0.5),
        ],
    });
    let boss = nearest(&skin, [0.0, -88.0, 90.0]);
    let bp = sp(boss);
    items.push(Item {
        name: "2.10",
        mesh: "skin",
        vertex: boss,
        zone: select(&skin, |_, p| dist(p, bp) <= 12.0),
        influences: vec![(18, "RaisedCosInfluenceSph", 0.5)],
    });
    // Outer lip points: placed (they give the mouth width), moved through the inner ones.
    for (name, x, dy) in [
        ("8.1", 0.0, 7.0),
        ("8.2", 0.0, -8.0),
        ("8.3", w + 2.0, 0.0),
        ("8.4", -(w + 2.0), 0.0),
        ("8.5", w / 2.0, 6.0),
        ("8.6", -w / 2.0, 6.0),
        ("8.7", w / 2.0, -7.0),
        ("8.8", -w / 2.0, -7.0),
    ] {
        let v = nearest(&skin, [x, ym + dy, lip_front]);
        items.push(Item {
            name,
            mesh: "skin",
            vertex: v,
            zone: vec![v],
            influences: Vec::new(),
        });
    }
    // Brows.
    for (k, sx) in [(0usize, 1.0f32), (1, -1.0)] {
        for (j, bx) in [14.0f32, 29.0, 44.0].iter().enumerate() {
            let names = [["4.1", "4.3", "4.5"], ["4.2", "4.4", "4.6"]];
            let y = BROW_Y
                + BROW_ARCH * (std::f32::consts::PI * ((bx - 12.0) / 34.0).clamp(0.0, 1.0)).sin();
            let v = nearest(&skin, [sx * bx, y, 90.0]);
            let vp = sp(v);
            let zone = select(&skin, |_, p| front(p) && dist(p, vp) <= 22.0);
            let fap = 31 + 2 * j as u8 + k as u8;
            let mut infl = vec![(fap, "RaisedCosInfluenceSph", 0.5)];
            if j == 0 {
                infl.push((37 + k as u8, "RaisedCosInfluenceSph", 0.5));
            }
            items.push(Item {
                name: names[k][j],
                mesh: "skin",
                vertex: v,
                zone,
                influences: infl,
            });
        }
    }
    // Cheeks, nose.
    for (name, x, y, r, fap, kind) in [
        (
            "5.1",
            52.0f32,
            -30.0f32,
            16.0f32,
            39u8,
            "RaisedCosInfluenceSph",
        ),
        ("5.2", -52.0, -30.0, 16.0, 40, "RaisedCosInfluenceSph"),
        ("5.3", 38.0, -8.0, 18.0, 41, "RaisedCosInfluenceSph"),
        ("5.4", -38.0, -8.0, 18.0, 42, "RaisedCosInfluenceSph"),
        ("9.1", 10.0, -22.0, 7.0, 61, "RaisedCosInfluenceSph"),
        ("9.2", -10.0, -22.0, 7.0, 62, "RaisedCosInfluenceSph"),
    ] {
        let v = nearest(&skin, [x, y, 100.0]);
        let vp = sp(v);
        let zone = select(&skin, |_, p| front(p) && dist(p, vp) <= r);
        items.push(Item {
            name,
            mesh: "skin",
            vertex: v,
            zone,
            influences: vec![(fap, kind, 0.5)],
        });
    }
    let tip = nearest(&skin, [0.0, -16.0, 120.0]);
    let tp = sp(tip);
    items.push(Item {
        name: "9.3",
        mesh: "skin",
        vertex: tip,
        zone: select(&skin, |_, p| front(p) && dist(p, tp) <= 10.0),
        influences: vec![
            (63, "RaisedCosInfluenceSph", 0.5),
            (64, "RaisedCosInfluenceSph", 0.5),
        ],
    });
    let base = nearest(&skin, [0.0, -28.0, 110.0]);
    items.push(Item {
        name: "9.15",
        mesh: "skin",
        vertex: base,
        zone: vec![base],
        influences: Vec::new(),
    });
    items.push(Item {
        name: "7.1",
        mesh: "skin",
        vertex: pivot,
        zone: vec![pivot],
        influences: Vec::new(),
    });

    // Eyes and lids.
    let mut meshes = Vec::new();
    let mut textures = Vec::new();
    let mut eye_items = Vec::new();
    let mut eye_meshes = Vec::new();
    for (k, &centre) in eyes.iter().enumerate() {
        let mut ball = Part::default();
        sphere(&mut ball, centre, EYE_RADIUS, 16, 24);
        let pupil = nearest(&ball, [centre[0], centre[1], centre[2] + EYE_RADIUS]);
        let ball_name: &'static str = if k == 0 {
            "eyeball_left"
        } else {
            "eyeball_right"
        };
        eye_items.push(Item {
            name: if k == 0 { "3.5" } else { "3.6" },
            mesh: ball_name,
            vertex: pupil,
            zone: vec![pupil],
            influences: Vec::new(),
        });
        eye_meshes.push((ball_name, ball, Some("eye.png"), [1.0, 1.0, 1.0]));
        for up in [true, false] {
            let mut sheet = Part::default();
            let zone = lid(&mut sheet, centre, up, k == 1);
            let edge = nearest(
                &sheet,
                [
                    centre[0],
                    centre[1]
                        + if up {
                            IRIS_RADIUS - UPPER_LID_COVER
                        } else {
                            -IRIS_RADIUS
                        },
                    centre[2] + LID_RADIUS,
                ],
            );
            let (name, fap): (&'static str, u8) = match (up, k) {
                (true, 0) => ("3.1", 19),
                (true, _) => ("3.2", 20),
                (false, 0) => ("3.3", 21),
                (false, _) => ("3.4", 22),
            };
            let mesh_name: &'static str = match (up, k) {
                (true, 0) => "lid_upper_left",
                (true, _) => "lid_upper_right",
                (false, 0) => "lid_lower_left",
                (false, _) => "lid_lower_right",
            };
            eye_items.push(Item {
                name,
                mesh: mesh_name,
                vertex: edge,
                zone,
                // Mostly flat across (WaveY), with a fifth that falls off toward the
                // corners (Sph): a blink then brings each column of the free edge down
                // about as far as the opening there asks, instead of the middle's amount
                // everywhere, which slid the lid 2 units past the lower one toward the
                // corners and sheared it against the fixed side bands (a rectangle around
                // each closed eye). More of the falloff leaves the corners open.
                influences: vec![
                    (fap, "RaisedCosInfluenceWaveY", 0.4),
                    (fap, "RaisedCosInfluenceSph", 0.1),
                ],
            });
            let tex = if up { "lid_upper.png" } else { "lid_lower.png" };
            eye_meshes.push((mesh_name, sheet, Some(tex), [1.0, 1.0, 1.0]));
        }
    }

    // Mouth: cavity, teeth, tongue.
    let z0 = lip_front - 5.0;
    // The cavity's lower edge goes down with the jaw (as the lower teeth do, through a far
    // anchor), so that a wide-open mouth still shows the cavity, never the background.
    let mut cavity = Part::default();
    let cavity_floor = {
        let z = z0 - 16.0;
        // Narrower below, as the open mouth is, so that the lowered corners stay behind
        // the chin.
        let a = cavity.vertex([-16.0, ym - 22.0, z], [0.0, 0.0]);
        let b = cavity.vertex([16.0, ym - 22.0, z], [0.0, 0.0]);
        let c = cavity.vertex([24.0, ym + 9.0, z], [0.0, 0.0]);
        let d = cavity.vertex([-24.0, ym + 9.0, z], [0.0, 0.0]);
        cavity.quad(a, b, c, d);
        let anchor = cavity.anchor([0.0, ym - 22.0 - 4000.0, z]);
        vec![a, b, anchor]
    };
    let mut upper_teeth = Part::default();
    teeth_arch(
        &mut upper_teeth,
        [-15.0, ym - 1.5, z0 - 8.0],
        [15.0, ym + 6.0, z0 - 2.0],
        TEETH_BEND,
    );
    let ut = nearest(&upper_teeth, [0.0, ym - 1.5, z0 - 2.0]);
    let mut lower_teeth = Part::default();
    teeth_arch(
        &mut lower_teeth,
        [-14.0, ym - 8.0, z0 - 9.0],
        [14.0, ym - 1.5, z0 - 3.0],
        TEETH_BEND,
    );
    let lt = nearest(&lower_teeth, [0.0, ym - 1.5, z0 - 3.0]);
    lower_teeth.anchor([0.0, ym - 1.5 - 4000.0, z0]);
    let lt_zone: Vec<u32> = (0..lower_teeth.positions.len() as u32).collect();
    let mut tongue = Part::default();
    cuboid(
        &mut tongue,
        [-11.0, ym - 10.0, z0 - 18.0],
        [11.0, ym - 5.0, z0 - 6.0],
    );
    let tip_v = nearest(&tongue, [0.0, ym - 5.0, z0 - 6.0]);
    let body_v = nearest(&tongue, [0.0, ym - 5.0, z0 - 18.0]);
    tongue.anchor([0.0, ym - 4000.0, z0]);
    let tongue_all: Vec<u32> = (0..tongue.positions.len() as u32).collect();
    let mouth_items = vec![
        Item {
            name: "9.10",
            mesh: "teeth_upper",
            vertex: ut,
            zone: vec![ut],
            influences: Vec::new(),
        },
        Item {
            name: "9.11",
            mesh: "teeth_lower",
            vertex: lt,
            zone: lt_zone,
            influences: vec![(3, "RaisedCosInfluenceSph", 0.5)],
        },
        Item {
            name: "9.11",
            mesh: "mouth",
            vertex: cavity_floor[0],
            zone: cavity_floor,
            influences: vec![(3, "RaisedCosInfluenceSph", 0.5)],
        },
        Item {
            name: "6.1",
            mesh: "tongue",
            vertex: tip_v,
            zone: tongue_all.clone(),
            influences: vec![
                (43, "RaisedCosInfluenceSph", 0.5),
                (44, "RaisedCosInfluenceSph", 0.5),
                (45, "RaisedCosInfluenceSph", 0.5),
            ],
        },
        Item {
            name: "6.2",
            mesh: "tongue",
            vertex: body_v,
            zone: tongue_all,
            influences: vec![
                (46, "RaisedCosInfluenceSph", 0.5),
                (3, "RaisedCosInfluenceSph", 0.5),
            ],
        },
    ];

    // Assemble meshes (renumbered as an OBJ reader would) and remap the items.
    let mut all: Vec<(&'static str, Part, Option<&'static str>, [f32; 3])> =
        vec![("skin", skin, Some("skin.png"), [1.0, 1.0, 1.0])];
    all.extend(eye_meshes);
    all.push(("mouth", cavity, None, [0.22, 0.07, 0.08]));
    all.push(("teeth_upper", upper_teeth, None, [0.96, 0.95, 0.90]));
    all.push(("teeth_lower", lower_teeth, None, [0.96, 0.95, 0.90]));
    all.push(("tongue", tongue, None, [0.78, 0.36, 0.38]));
    items.extend(eye_items);
    items.extend(mouth_items);
    let (y_top, y_bot) = {
        let ys = rows();
        (ys[0], ys[ys.len() - 1])
    };
    let skin_tex = paint(512, 384, |s, t| skin_colour(s, skin_y(t, y_top, y_bot)));
    let eye_tex = paint(96, 64, |_, t| {
        let theta = t * std::f32::consts::PI;
        let iris = (IRIS_RADIUS / EYE_RADIUS).asin();
        if theta < iris * 0.42 {
            rgb(15, 12, 12)
        } else if theta < iris {
            let k = theta / iris;
            rgb(
                (55.0 + 35.0 * k) as u8,
                (38.0 + 24.0 * k) as u8,
                (28.0 + 12.0 * k) as u8,
            )
        } else {
            rgb(232, 228, 222)
        }
    });
    // Lids: the skin they lie on (so that they blend into it), with the lash line along
    // the free edge (row 0, the top of the image): dark on the upper lid, a faint shadow on
    // the lower. Painted for the left eye; the right eye's lids take it mirrored.
    let lid_tex = |up: bool, edge: [u8; 3], core: f32, fade: f32| {
        paint(64, 48, move |s, t| {
            let (dx, from_edge) = lid_texel_place(s, t, up);
            let (free_edge, _) = lid_rows(dx, up);
            let [ex, ey] = EYE_CENTRES[0];
            let y = ey + if up { 1.0 } else { -1.0 } * (free_edge + from_edge);
            let (u, p) = front_at(ex + dx, y);
            let skin = bare_skin(p[0], y, p[2], phi(u).cos());
            let k = smoothstep(fade, core, from_edge)
                * smoothstep(LID_HALF_WIDTH + 0.5, LID_HALF_WIDTH - 1.0, dx.abs());
            let c = |i: usize| {
                let (a, b) = (f32::from(skin[i]), f32::from(edge[i]));
                (a + (b - a) * k) as u8
            };
            rgb(c(0), c(1), c(2))
        })
    };
    let lid_upper_tex = lid_tex(true, [45, 30, 28], 0.6, 1.6);
    let lid_lower_tex = lid_tex(false, [170, 120, 105], 0.3, 0.9);
    let mut maps = Vec::new();
    for (name, part, tex, diffuse) in all {
        let (mesh, map) = part
            .into_mesh(name, tex, diffuse)
            .map_err(|e| Error::Invalid {
                pos: fap_format::Pos::default(),
                message: format!("built-in face, mesh {name}: {e}"),
            })?;
        textures.push(match tex {
            Some("skin.png") => Some(skin_tex.clone()),
            Some("lid_upper.png") => Some(lid_upper_tex.clone()),
            Some("lid_lower.png") => Some(lid_lower_tex.clone()),
            Some(_) => Some(eye_tex.clone()),
            None => None,
        });
        meshes.push(mesh);
        maps.push((name, map));
    }
    let remap = |mesh: &str, v: u32| -> u32 {
        maps.iter()
            .find(|(n, _)| *n == mesh)
            .and_then(|(_, m)| m.get(v as usize).copied())
            .unwrap_or(u32::MAX)
    };

    // FAPU measured on the face.
    let pos = |name: &str| -> [f32; 3] {
        items
            .iter()
            .find(|i| i.name == name)
            .and_then(|i| {
                let m = meshes.iter().find(|m| m.name() == i.mesh)?;
                m.positions().get(remap(i.mesh, i.vertex) as usize).copied()
            })
            .unwrap_or([0.0; 3])
    };
    let es0 = pos("3.5")[0] - pos("3.6")[0];
    let irisd0 = pos("3.1")[1] - pos("3.3")[1];
    let ens0 = pos("3.5")[1] - pos("9.15")[1];
    let mns0 = pos("9.15")[1] - pos("2.2")[1];
    let mw0 = pos("8.3")[0] - pos("8.4")[0];

    let mut builder = FdpBuilder::new()
        .fapu(&fap_format::Fapu {
            irisd0,
            es0,
            ens0,
            mns0,
            mw0,
        })
        .translation([0.0, 0.0, -600.0])
        .rest_mesh("builtin.obj", "obj");
    for (k, item) in [(0, "LeftEye"), (1, "RightEye")] {
        let c = pos(if k == 0 { "3.5" } else { "3.6" });
        let submesh = if k == 0 {
            "eyeball_left"
        } else {
            "eyeball_right"
        };
        builder = builder.bind(item, submesh, Some([c[0], c[1], c[2] - EYE_RADIUS]));
    }
    for item in &items {
        let mut zone: Vec<u32> = item.zone.iter().map(|&v| remap(item.mesh, v)).collect();
        zone.sort_unstable();
        zone.dedup();
        let influences: Vec<(FapId, InfluenceType, f32)> = item
            .influences
            .iter()
            .filter_map(|&(fap, kind, weight)| {
                Some((
                    FapId::new(fap)?,
                    InfluenceType::from_xml_name(kind)?,
                    weight,
                ))
            })
            .collect();
        debug_assert_eq!(
            influences.len(),
            item.influences.len(),
            "known FAPs and kinds"
        );
        builder = builder.point(&PointSpec {
            name: item.name,
            mesh: item.mesh,
            vertex: remap(item.mesh, item.vertex),
            zone: &zone,
            influences: &influences,
        });
    }
    // The canonical writer lays the file out as XFaceEd does, saying so in its first
    // comment; this one was not made by XFaceEd.
    let fdp = fap_format::fdp::write_canonical(&builder.build()).replacen(
        "XFaceEd generated MPEG-4 FDP specification file",
        "The fap-face built-in face, made by code (docs/builtin-face.md), in XFaceEd's layout",
        1,
    );
    Ok(BuiltinParts {
        fdp,
        meshes,
        textures,
    })
}

/// The built-in face, ready to deform and render.
///
/// # Errors
/// As [`parts`]; and the generated `.fdp` failing to parse (tested never to happen).
pub fn face() -> Result<Face, Error> {
    let parts = parts()?;
    let document = Document::parse(&parts.fdp)?;
    Face::from_parts(document, parts.meshes, parts.textures, Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// From row `LID_MEETS_SKIN` out, and past the sheets, the lids lie on the skin and the
    /// skin is not carved: the skin around the sheets keeps its shape and its shading.
    #[test]
    fn the_lids_lie_on_uncarved_skin_toward_their_outline() {
        let eyes = [eye_centre(0), eye_centre(1)];
        for (k, eye) in eyes.iter().enumerate() {
            for up in [true, false] {
                for i in -26..=26 {
                    let dx = LID_HALF_WIDTH * i as f32 / 26.0;
                    let (edge, span) = lid_rows(dx, up);
                    for j in 0..=20 {
                        let flat = LID_MEETS_SKIN + (1.0 - LID_MEETS_SKIN) * j as f32 / 20.0;
                        let dy = edge + span * flat;
                        let y = eye[1] + if up { dy } else { -dy };
                        let x = eye[0] + dx;
                        let head = surface_z(x, y);
                        let lid = lid_z(*eye, dx, flat, y);
                        assert!(
                            lid >= head + LID_LIFT - 1e-3,
                            "eye {k}, up {up}, dx {dx}, row {flat}: lid {lid}, skin {head}"
                        );
                        if let Some(limit) = socket_limit(&eyes, x, y) {
                            assert!(limit >= head, "carved at dx {dx}, row {flat}");
                        }
                    }
                }
            }
        }
    }

    /// The upper lid sheets, bands included, end below the brows.
    #[test]
    fn the_upper_lids_end_below_the_brows() {
        for [ex, ey] in EYE_CENTRES {
            for i in -20..=20 {
                let dx = (LID_HALF_WIDTH + LID_SIDE_BAND) * i as f32 / 20.0;
                let (edge, span) = lid_rows(dx, true);
                let top = ey + edge + span + LID_FAR_BAND[0];
                let ax = (ex + dx).abs();
                let brow_y = BROW_Y
                    + BROW_ARCH
                        * (std::f32::consts::PI * ((ax - 12.0) / 34.0).clamp(0.0, 1.0)).sin();
                let brow_bottom = brow_y - (2.4 - 0.035 * (ax - 12.0));
                assert!(
                    top < brow_bottom,
                    "at x {}: sheet top {top}, brow {brow_bottom}",
                    ex + dx
                );
            }
        }
    }
}
