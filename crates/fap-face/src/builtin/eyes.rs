//! The eyeballs (spheres with the iris and pupil painted on, looking along +z) and their
//! lids: the pieces and feature points of both eyes.

use super::head::surface_z;
use super::lids::lids;
use super::paint::TextureId;
use super::part::{Part, Piece};
use super::points::Point;
use super::{EYE_CENTRES, EYE_RADIUS};
use glam::Vec3;

/// The centre of eyeball `k` (0 left, 1 right): its front 4 units in front of the skin.
pub(super) fn eye_centre(k: usize) -> [f32; 3] {
    let [x, y] = EYE_CENTRES[k];
    [x, y, surface_z(x, y) + 4.0 - EYE_RADIUS]
}

/// A UV sphere with its pole at +z (the gaze): u around, v from the front pole.
fn sphere(part: &mut Part, centre: [f32; 3], radius: f32, stacks: usize, slices: usize) {
    let first = part.len();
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

/// Both eyes centred at `centres`, each an eyeball with its pupil (feature points 3.5,
/// 3.6) then its upper and lower lid: the pieces and the points, in that order.
pub(super) fn eyes(centres: &[[f32; 3]; 2]) -> (Vec<Piece>, Vec<Point>) {
    let mut pieces = Vec::new();
    let mut points = Vec::new();
    for (k, &centre) in centres.iter().enumerate() {
        let mut ball = Part::default();
        sphere(&mut ball, centre, EYE_RADIUS, 16, 24);
        let pupil = ball.nearest([centre[0], centre[1], centre[2] + EYE_RADIUS]);
        let (name, mesh) = if k == 0 {
            ("3.5", "eyeball_left")
        } else {
            ("3.6", "eyeball_right")
        };
        points.push(Point::placed(name, mesh, pupil));
        pieces.push(Piece {
            name: mesh,
            part: ball,
            texture: Some(TextureId::Eye),
            diffuse: [1.0, 1.0, 1.0],
        });
        let (lid_pieces, lid_points) = lids(centre, k);
        pieces.extend(lid_pieces);
        points.extend(lid_points);
    }
    (pieces, points)
}
