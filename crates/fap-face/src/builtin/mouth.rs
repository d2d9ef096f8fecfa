//! The inside of the mouth: the dark cavity behind the lips, the teeth ([`super::teeth`])
//! and the tongue.

use fap_format::FapId;
use fap_format::fdp::InfluenceType;

use super::MOUTH_Y;
use super::part::{Part, Piece};
use super::points::{Influence, Point};
use super::teeth::teeth;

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
    let (teeth_pieces, mut points) = teeth(ym, z0);
    let mut tongue = Part::default();
    cuboid(
        &mut tongue,
        [-11.0, ym - 10.0, z0 - 18.0],
        [11.0, ym - 5.0, z0 - 6.0],
    );
    let tip = tongue.nearest([0.0, ym - 5.0, z0 - 6.0]);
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
