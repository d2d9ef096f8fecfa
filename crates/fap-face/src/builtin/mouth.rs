//! The inside of the mouth: the dark cavity behind the lips, the teeth ([`super::teeth`])
//! and the tongue.

use fap_format::FapId;
use fap_format::fdp::InfluenceType;

use super::MOUTH_Y;
use super::part::{Part, Piece};
use super::points::{Influence, Point};
use super::teeth::teeth;

/// The upper half of an ellipsoid centred at `centre` with half axes `radii`, closed by a
/// flat floor, faces outward: the tongue, rounded at its tip and sides.
fn dome(part: &mut Part, centre: [f32; 3], radii: [f32; 3]) {
    const STACKS: usize = 6;
    const SLICES: usize = 16;
    let at = |i: usize, j: usize| -> [f32; 3] {
        let theta = std::f32::consts::FRAC_PI_2 * i as f32 / STACKS as f32;
        let phi = std::f32::consts::TAU * j as f32 / SLICES as f32;
        [
            centre[0] + radii[0] * theta.sin() * phi.cos(),
            centre[1] + radii[1] * theta.cos(),
            centre[2] + radii[2] * theta.sin() * phi.sin(),
        ]
    };
    let top = part.vertex(at(0, 0), [0.0, 0.0]);
    let rings: Vec<Vec<u32>> = (1..=STACKS)
        .map(|i| {
            (0..SLICES)
                .map(|j| part.vertex(at(i, j), [0.0, 0.0]))
                .collect()
        })
        .collect();
    // Seen from above, phi turns from +x toward +z: clockwise, so the fan and the quads
    // go the other way round to face out.
    for j in 0..SLICES {
        let k = (j + 1) % SLICES;
        part.triangle(top, rings[0][k], rings[0][j]);
        for r in 0..STACKS - 1 {
            part.quad(rings[r][j], rings[r][k], rings[r + 1][k], rings[r + 1][j]);
        }
    }
    let floor = part.vertex([centre[0], centre[1], centre[2]], [0.0, 0.0]);
    for j in 0..SLICES {
        let k = (j + 1) % SLICES;
        part.triangle(floor, rings[STACKS - 1][j], rings[STACKS - 1][k]);
    }
}

/// The mouth's inside behind lips whose front is at depth `lip_front`: the cavity, the
/// teeth and the tongue (pieces in that order), with feature points 9.10 and 9.11 (teeth),
/// 9.11 again on the cavity's floor (which goes down with the jaw, as the lower teeth
/// do, so that a wide-open mouth still shows the cavity, never the background), and 6.1
/// and 6.2 (the tongue's tip and body).
pub(super) fn mouth(lip_front: f32) -> (Vec<Piece>, Vec<Point>) {
    let ym = MOUTH_Y;
    let z0 = lip_front - 5.0;
    let mut cavity = Part::default();
    let cavity_floor = {
        // A bowl: wide at the top, narrower below, as the open mouth is, so that the
        // lowered corners stay behind the chin; deepest in its middle, so that it shades
        // from its rim inward instead of showing one flat dark face. At the mouth's line
        // it is 31 units wide on each side (the mouth 22), and its sides curve back behind
        // the cheeks: lip corners stretched outward (fear) still have it behind them
        // (at 22 the background showed through them). Its bottom row (with a far anchor)
        // goes down with the jaw.
        const N: usize = 6;
        let (top, bottom) = (ym + 9.0, ym - 22.0);
        let mut grid = Vec::with_capacity((N + 1) * (N + 1));
        for r in 0..=N {
            let t = r as f32 / N as f32;
            let half = 36.0 + (20.0 - 36.0) * t;
            for c in 0..=N {
                let xn = 2.0 * c as f32 / N as f32 - 1.0;
                let depth = 7.0 * (1.0 - xn * xn) * (std::f32::consts::PI * t).sin();
                let p = [
                    half * xn,
                    top + (bottom - top) * t,
                    z0 - 14.0 - depth - 6.0 * xn * xn,
                ];
                grid.push(cavity.vertex(p, [0.0, 0.0]));
            }
        }
        let at = |r: usize, c: usize| grid[r * (N + 1) + c];
        for r in 0..N {
            for c in 0..N {
                cavity.quad(at(r + 1, c), at(r + 1, c + 1), at(r, c + 1), at(r, c));
            }
        }
        let anchor = cavity.anchor([0.0, bottom - 4000.0, z0 - 14.0]);
        let mut floor: Vec<u32> = (0..=N).map(|c| at(N, c)).collect();
        floor.push(anchor);
        floor
    };
    let (teeth_pieces, mut points) = teeth(ym, z0);
    let mut tongue = Part::default();
    dome(&mut tongue, [0.0, ym - 10.0, z0 - 12.0], [11.0, 5.0, 7.0]);
    let tip = tongue.nearest([0.0, ym - 7.0, z0 - 5.0]);
    let body = tongue.nearest([0.0, ym - 5.0, z0 - 18.0]);
    tongue.anchor([0.0, ym - 4000.0, z0]);
    let sph = |fap| Influence::new(fap, InfluenceType::Sph, 0.5);
    points.extend([
        Point {
            name: "9.11",
            mesh: "mouth",
            vertex: cavity_floor[0],
            zone: cavity_floor,
            influences: vec![sph(FapId::OPEN_JAW)],
        },
        Point {
            name: "6.1",
            mesh: "tongue",
            vertex: tip,
            zone: tongue.all(),
            influences: vec![
                sph(FapId::SHIFT_TONGUE_TIP),
                sph(FapId::RAISE_TONGUE_TIP),
                sph(FapId::THRUST_TONGUE_TIP),
            ],
        },
        Point {
            name: "6.2",
            mesh: "tongue",
            vertex: body,
            zone: tongue.all(),
            influences: vec![sph(FapId::RAISE_TONGUE), sph(FapId::OPEN_JAW)],
        },
    ]);
    let mut pieces = vec![Piece {
        name: "mouth",
        part: cavity,
        texture: None,
        diffuse: [0.22, 0.07, 0.08],
    }];
    pieces.extend(teeth_pieces);
    pieces.push(Piece {
        name: "tongue",
        part: tongue,
        texture: None,
        diffuse: [0.78, 0.36, 0.38],
    });
    (pieces, points)
}
