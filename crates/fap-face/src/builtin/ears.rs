//! The ears: a shell on each side of the head, from the brows' height to the nose's base,
//! its front edge set into the skin in front of the skull's middle and its back standing
//! out from the head, with the rim (helix) rolled, the ridge inside it (antihelix) and the
//! bowl (concha) sunk; painted with the skin beside it. Feature points 10.1-10.6 (top,
//! back and lobe of each ear) move them: FAP 65-66 raise the ears, 67-68 pull them back.

use fap_format::FapId;
use fap_format::fdp::InfluenceType;
use glam::Vec3;

use super::head::{Angle, Level, gauss, head_point, phi, skin_heights, skin_v};
use super::paint::TextureId;
use super::part::{Part, Piece};
use super::points::{Influence, Point};

/// The ear's middle height.
const CENTRE_Y: f32 = 2.0;
/// The depth of its front edge (where it meets the face's side).
const FRONT_Z: f32 = 8.0;
/// Its half height and half width (front to back).
const HALF_HEIGHT: f32 = 31.0;
const HALF_WIDTH: f32 = 15.5;
/// How far out of the head its back stands, per unit behind its front edge.
const FLARE: f32 = 0.42;
/// How far its front edge is set into the skin.
const SET_IN: f32 = 3.0;
/// Rings from the middle to the rim, and steps around.
const RINGS: usize = 8;
const STEPS: usize = 28;

/// The column parameter u (0.5 the front, 1 the back, on the face's left) of the head's
/// side at depth `z` and height `y`: bisection, the side's depth falling as u grows.
fn side_u(y: f32, z: f32) -> f32 {
    let level = Level::at(y);
    let (mut lo, mut hi) = (0.5f32, 1.0f32);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if level.point(&Angle::at(mid))[2] > z {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The ear's outline at `angle` (0 toward the back, a quarter turn up): an egg, wider at
/// the top than at the lobe.
fn outline(angle: f32) -> (f32, f32) {
    let (s, c) = angle.sin_cos();
    let width = HALF_WIDTH * (1.0 + 0.12 * s);
    (width * c, HALF_HEIGHT * s)
}

/// How far the ear's front surface stands out of the plane it flares from, at ring
/// `rho` (0 the middle, 1 the rim) and `angle`: the rolled rim, the ridge inside it and
/// the bowl in front of the ridge.
fn relief(rho: f32, angle: f32) -> f32 {
    let front_half = (-angle.cos()).max(0.0);
    let rim = 2.6 * gauss(rho - 0.9, 0.08);
    let ridge = 1.4 * gauss(rho - 0.6, 0.09) * (1.0 - 0.6 * front_half);
    let bowl = -3.5 * gauss(rho, 0.42) * (0.6 + 0.4 * front_half);
    rim + ridge + bowl
}

/// The thickness of the ear at ring `rho`: a shell thick at the root, thin at the rim.
fn thickness(rho: f32) -> f32 {
    1.2 + 4.5 * (1.0 - rho * rho)
}

/// One ear on side `sign` (1 the face's left, −1 its right), painted with the skin at the
/// head's side.
fn ear(sign: f32) -> Part {
    let (y_top, y_bot) = skin_heights();
    let mut part = Part::default();
    // Each vertex lies off the head's side beside it (found once per place), along the
    // side's outward direction.
    let mut place = |rho: f32, angle: f32, out: f32| -> u32 {
        let (da, db) = outline(angle);
        let (back, up) = (HALF_WIDTH + rho * da, rho * db);
        let (y, z) = (CENTRE_Y + up, FRONT_Z - back);
        let u = side_u(y, z);
        let p = head_point(u, y);
        let a = phi(u);
        let normal = Vec3::new(a.sin(), 0.0, a.cos());
        let lift = -SET_IN + FLARE * back + out;
        let q = Vec3::new(p[0], y, p[2]) + lift * normal;
        let uv = [
            if sign > 0.0 { u } else { 1.0 - u },
            skin_v(y, y_top, y_bot),
        ];
        part.vertex([sign * q.x, q.y, q.z], uv)
    };
    let angle = |j: usize| std::f32::consts::TAU * j as f32 / STEPS as f32;
    // Front surface: a fan at the middle, then rings out to the rim; the back surface
    // from the rim in again, the rim's ring shared.
    let mut front = Vec::with_capacity(RINGS + 1);
    let mut back = Vec::with_capacity(RINGS + 1);
    for i in 0..=RINGS {
        let rho = i as f32 / RINGS as f32;
        let steps = if i == 0 { 1 } else { STEPS };
        let ring: Vec<u32> = (0..steps)
            .map(|j| place(rho, angle(j), relief(rho, angle(j))))
            .collect();
        front.push(ring);
    }
    for i in 0..=RINGS {
        let rho = i as f32 / RINGS as f32;
        if i == RINGS {
            back.push(front[RINGS].clone());
            break;
        }
        let steps = if i == 0 { 1 } else { STEPS };
        let ring: Vec<u32> = (0..steps)
            .map(|j| {
                let out = relief(rho, angle(j)) - thickness(rho);
                place(rho, angle(j), out)
            })
            .collect();
        back.push(ring);
    }
    let outward = Vec3::new(sign, 0.0, 0.0);
    for (rings, facing) in [(&front, outward), (&back, -outward)] {
        for i in 0..RINGS {
            for j in 0..STEPS {
                let k = (j + 1) % STEPS;
                let (a, b) = (rings[i + 1][j], rings[i + 1][k]);
                if i == 0 {
                    facing_triangle(&mut part, [rings[0][0], a, b], facing);
                } else {
                    let (c, d) = (rings[i][j], rings[i][k]);
                    facing_triangle(&mut part, [c, a, b], facing);
                    facing_triangle(&mut part, [c, b, d], facing);
                }
            }
        }
    }
    part
}

/// Adds triangle `t`, wound so that its normal has a positive part along `facing`.
fn facing_triangle(part: &mut Part, t: [u32; 3], facing: Vec3) {
    let p = |v: u32| Vec3::from(part.positions[v as usize]);
    let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
    if n.dot(facing) >= 0.0 {
        part.triangle(t[0], t[1], t[2]);
    } else {
        part.triangle(t[0], t[2], t[1]);
    }
}

/// Both ears, with their feature points: 10.1/10.2 the tops (raised by FAP 65/66),
/// 10.3/10.4 the backs (pulled by FAP 67/68), 10.5/10.6 the lobes (placed).
pub(super) fn ears() -> (Vec<Piece>, Vec<Point>) {
    let mut pieces = Vec::new();
    let mut points = Vec::new();
    for (sign, mesh, [top, back, lobe], raise, pull) in [
        (
            1.0f32,
            "ear_left",
            ["10.1", "10.3", "10.5"],
            FapId::RAISE_L_EAR,
            FapId::PULL_L_EAR,
        ),
        (
            -1.0,
            "ear_right",
            ["10.2", "10.4", "10.6"],
            FapId::RAISE_R_EAR,
            FapId::PULL_R_EAR,
        ),
    ] {
        let part = ear(sign);
        let highest = part.extreme(|p| p[1]);
        let rearmost = part.extreme(|p| -p[2]);
        let lowest = part.extreme(|p| -p[1]);
        let sph = |fap| Influence::new(fap, InfluenceType::Sph, 0.5);
        points.push(Point {
            name: top,
            mesh,
            vertex: highest,
            zone: part.all(),
            influences: vec![sph(raise)],
        });
        points.push(Point {
            name: back,
            mesh,
            vertex: rearmost,
            zone: part.all(),
            influences: vec![sph(pull)],
        });
        points.push(Point::placed(lobe, mesh, lowest));
        pieces.push(Piece {
            name: mesh,
            part,
            texture: Some(TextureId::Skin),
            diffuse: [1.0, 1.0, 1.0],
        });
    }
    (pieces, points)
}
