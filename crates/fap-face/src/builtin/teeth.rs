//! The teeth: upper and lower rows of eight teeth, each row a box bent back into an arch,
//! shaped and painted tooth by tooth (`paint::teeth`), the lower row
//! moving with the jaw.

use fap_format::FapId;
use fap_format::fdp::InfluenceType;

use super::paint::TextureId;
use super::part::{Part, Piece};
use super::points::{Influence, Point};

/// How far the teeth's ends lie behind their middle.
const TEETH_BEND: f32 = 6.0;
/// How far each tooth's front bulges out of the row.
const TOOTH_BULGE: f32 = 0.6;
/// How far the biting edge draws back at the gaps between teeth.
const TOOTH_NOTCH: f32 = 0.35;
/// Teeth in each row, painted by `paint::teeth`.
pub(super) const TEETH_PER_ROW: usize = 8;

/// A row of teeth: a box `lo`..`hi` bent back into an arch (its ends `bend` units behind
/// its middle, on a parabola), so that toward the mouth's corners the teeth recede into the
/// dark of the mouth instead of ending in a flat white face. Faces outward.
fn teeth_arch(part: &mut Part, lo: [f32; 3], hi: [f32; 3], bend: f32, up: bool) {
    let teeth = TEETH_PER_ROW;
    // Six columns a tooth: each tooth's front bulges and its biting edge rounds off
    // toward its sides, so that the row shows separate teeth rather than one block.
    let columns = 6 * teeth;
    let half = 0.5 * (hi[0] - lo[0]);
    let mid = 0.5 * (hi[0] + lo[0]);
    let back = |x: f32| bend * ((x - mid) / half).powi(2);
    let xs: Vec<f32> = (0..=columns)
        .map(|i| lo[0] + (hi[0] - lo[0]) * i as f32 / columns as f32)
        .collect();
    let width = (hi[0] - lo[0]) / teeth as f32;
    // How far into its tooth x is: 0 at the gaps, 1 in the middle.
    let within = |x: f32| (std::f32::consts::PI * (x - lo[0]) / width).sin().abs();
    // Each side has its own vertices (flat shading at the edges); the
    // front bulges by tooth, and the biting edge (the bottom of the upper row, the top
    // of the lower) draws back at the gaps.
    let point = |x: f32, y: f32, z: f32| {
        let edge = if up { lo[1] } else { hi[1] };
        let bulge = if z == hi[2] {
            TOOTH_BULGE * within(x).sqrt()
        } else {
            0.0
        };
        let y = if (y - edge).abs() < 1e-6 {
            let notch = TOOTH_NOTCH * (1.0 - within(x));
            if up { y + notch } else { y - notch }
        } else {
            y
        };
        [x, y, z - back(x) + bulge]
    };
    // The texture across the row and from the biting edge (0) to the gums (1).
    let uv = |x: f32, y: f32| {
        let from_edge = if up { y - lo[1] } else { hi[1] - y } / (hi[1] - lo[1]);
        [(x - lo[0]) / (hi[0] - lo[0]), from_edge.clamp(0.0, 1.0)]
    };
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
            let v = side.map(|(x, y, z)| part.vertex(point(x, y, z), uv(x, y)));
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
        let v = corners.map(|(y, z)| part.vertex(point(x, y, z), uv(x, y)));
        if sign > 0.0 {
            part.quad(v[1], v[0], v[3], v[2]);
        } else {
            part.quad(v[0], v[1], v[2], v[3]);
        }
    }
}

/// The upper and lower teeth behind lips whose contact line is at `ym` and whose mouth
/// cavity's front is at `z0`, with feature points 9.10 (upper) and 9.11 (lower, moved
/// with the jaw by FAP 3 through a far anchor, so that the row moves rigidly).
pub(super) fn teeth(ym: f32, z0: f32) -> (Vec<Piece>, Vec<Point>) {
    let mut upper = Part::default();
    teeth_arch(
        &mut upper,
        [-15.0, ym - 1.5, z0 - 8.0],
        [15.0, ym + 6.0, z0 - 2.0],
        TEETH_BEND,
        true,
    );
    let ut = upper.nearest([0.0, ym - 1.5, z0 - 2.0]);
    let mut lower = Part::default();
    teeth_arch(
        &mut lower,
        [-14.0, ym - 8.0, z0 - 9.0],
        [14.0, ym - 1.5, z0 - 3.0],
        TEETH_BEND,
        false,
    );
    let lt = lower.nearest([0.0, ym - 1.5, z0 - 3.0]);
    lower.anchor([0.0, ym - 1.5 - 4000.0, z0]);
    let points = vec![
        Point::placed("9.10", "teeth_upper", ut),
        Point {
            name: "9.11",
            mesh: "teeth_lower",
            vertex: lt,
            zone: lower.all(),
            influences: vec![Influence::new(FapId::OPEN_JAW, InfluenceType::Sph, 0.5)],
        },
    ];
    let pieces = vec![
        Piece {
            name: "teeth_upper",
            part: upper,
            texture: Some(TextureId::Teeth),
            diffuse: [1.0, 1.0, 1.0],
        },
        Piece {
            name: "teeth_lower",
            part: lower,
            texture: Some(TextureId::Teeth),
            diffuse: [1.0, 1.0, 1.0],
        },
    ];
    (pieces, points)
}
