//! Feature points as data ([`Point`]: the vertex, the zone it moves and its typed
//! [`Influence`]s), and the points on the head's skin: lips, jaw and chin, brows, cheeks,
//! nose and the head's pivot. The eyes', lids' and mouth's points are made with their
//! pieces.

use fap_format::FapId;
use fap_format::fdp::InfluenceType;

use super::head::{Skin, brow_line_y};
use super::part::dist;
use super::{MOUTH_HALF_WIDTH, MOUTH_Y};

/// One FAP moving a feature point's zone: which, by which function, how much.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Influence {
    pub(super) fap: FapId,
    pub(super) kind: InfluenceType,
    pub(super) weight: f32,
}

impl Influence {
    /// FAP `fap` through `kind` with `weight`.
    pub(super) const fn new(fap: FapId, kind: InfluenceType, weight: f32) -> Influence {
        Influence { fap, kind, weight }
    }
}

/// One feature point (an `<fdp>` item) with vertex indices of its piece as built (before
/// the renumbering of [`super::part::Piece::into_mesh`]).
pub(super) struct Point {
    /// The MPEG-4 name (`2.1`).
    pub(super) name: &'static str,
    /// The piece it is on.
    pub(super) mesh: &'static str,
    /// Its vertex.
    pub(super) vertex: u32,
    /// The vertices it moves.
    pub(super) zone: Vec<u32>,
    /// The FAPs that move them.
    pub(super) influences: Vec<Influence>,
}

impl Point {
    /// A point that only marks a place (for the FAPU, or moved through others): its zone
    /// is its vertex, and no FAP moves it.
    pub(super) fn placed(name: &'static str, mesh: &'static str, vertex: u32) -> Point {
        Point {
            name,
            mesh,
            vertex,
            zone: vec![vertex],
            influences: Vec::new(),
        }
    }
}

/// How far a brow point's zone reaches: twice the largest raise the recipes ask (surprise,
/// 370 ENS, about 15 units), so that the forehead above a raised brow falls off over the
/// zone without turning over (the three points' zones share their union, see
/// `deform::fields`, so a wide zone no longer adds up over its neighbours; at 22 the
/// forehead folded above the brows in surprise and fear).
const BROW_REACH: f32 = 30.0;
/// The lowest point of the jaw's zone. The zone leaves the neck out: it fades across the
/// skin under the jaw, which lies nearly flat and shears as the jaw opens; faded down the
/// neck's front, a steep surface, an open jaw folds it.
const JAW_ZONE_BOTTOM: f32 = -125.0;

/// The raised cosine over the 3-D distance, with weight 0.5: how most points move.
const fn sph(fap: FapId) -> Influence {
    Influence::new(fap, InfluenceType::Sph, 0.5)
}

/// The feature points on the skin, and the depth of the lips' front (where the mouth's
/// inside goes behind).
pub(super) fn skin_points(skin: &Skin) -> (Vec<Point>, f32) {
    let Skin {
        part: skin,
        slit,
        pivot,
        on_neck,
    } = skin;
    let mut items: Vec<Point> = Vec::new();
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
    for &(_, _, l) in slit {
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
        (
            "2.2",
            0.0,
            FapId::LOWER_T_MIDLIP,
            true,
            Some(FapId::PUSH_T_LIP),
        ),
        ("2.6", w / 2.0, FapId::LOWER_T_LIP_LM, true, None),
        ("2.7", -w / 2.0, FapId::LOWER_T_LIP_RM, true, None),
        (
            "2.3",
            0.0,
            FapId::RAISE_B_MIDLIP,
            false,
            Some(FapId::PUSH_B_LIP),
        ),
        ("2.8", w / 2.0, FapId::RAISE_B_LIP_LM, false, None),
        ("2.9", -w / 2.0, FapId::RAISE_B_LIP_RM, false, None),
    ] {
        let (u, l) = slit_at(x0);
        let centre = sp(if upper { u } else { l });
        let reach = if x0 == 0.0 { w * 0.75 } else { w * 0.6 };
        let zone = skin.select(|v, p| {
            let side = if upper {
                !is_lower(v) && p[1] >= ym - 0.1
            } else {
                is_lower(v) || p[1] < ym - 0.1
            };
            front(p) && side && dist(p, centre) <= reach
        });
        let mut influences = vec![sph(fap)];
        influences.extend(push.map(sph));
        items.push(Point {
            name,
            mesh: "skin",
            vertex: if upper { u } else { l },
            zone,
            influences,
        });
    }
    // Corners: stretch (6/7) and raise (12/13).
    for (name, sx, fx, fy) in [
        (
            "2.4",
            1.0f32,
            FapId::STRETCH_L_CORNERLIP,
            FapId::RAISE_L_CORNERLIP,
        ),
        (
            "2.5",
            -1.0,
            FapId::STRETCH_R_CORNERLIP,
            FapId::RAISE_R_CORNERLIP,
        ),
    ] {
        let c = skin.nearest([sx * w, ym, lip_front - 6.0]);
        let cp = sp(c);
        let zone = skin.select(|_, p| front(p) && dist(p, cp) <= 14.0);
        items.push(Point {
            name,
            mesh: "skin",
            vertex: c,
            zone,
            influences: vec![sph(fx), sph(fy)],
        });
    }
    // The jaw: everything below the mouth line on the front, tapering sideways (WaveX).
    let chin = skin.nearest([0.0, -100.0, 80.0]);
    let zone = skin.select(|v, p| {
        (is_lower(v) || p[1] < ym - 0.1 || (p[1] <= ym + 0.1 && p[0].abs() >= w - 0.5))
            && !on_neck[v as usize]
            && p[1] >= JAW_ZONE_BOTTOM
            && p[0].abs() <= 60.0
            && p[2] > 0.0
    });
    let wave_x = |fap| Influence::new(fap, InfluenceType::WaveX, 0.5);
    items.push(Point {
        name: "2.1",
        mesh: "skin",
        vertex: chin,
        zone,
        influences: vec![
            wave_x(FapId::OPEN_JAW),
            wave_x(FapId::THRUST_JAW),
            wave_x(FapId::SHIFT_JAW),
        ],
    });
    let boss = skin.nearest([0.0, -88.0, 90.0]);
    let bp = sp(boss);
    items.push(Point {
        name: "2.10",
        mesh: "skin",
        vertex: boss,
        zone: skin.select(|_, p| dist(p, bp) <= 12.0),
        influences: vec![sph(FapId::DEPRESS_CHIN)],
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
        let v = skin.nearest([x, ym + dy, lip_front]);
        items.push(Point::placed(name, "skin", v));
    }
    // Brows, left then right, each inner, middle, outer; the inner points also squeeze.
    let brows = [
        (
            1.0f32,
            [
                ("4.1", FapId::RAISE_L_I_EYEBROW),
                ("4.3", FapId::RAISE_L_M_EYEBROW),
                ("4.5", FapId::RAISE_L_O_EYEBROW),
            ],
            FapId::SQUEEZE_L_EYEBROW,
        ),
        (
            -1.0,
            [
                ("4.2", FapId::RAISE_R_I_EYEBROW),
                ("4.4", FapId::RAISE_R_M_EYEBROW),
                ("4.6", FapId::RAISE_R_O_EYEBROW),
            ],
            FapId::SQUEEZE_R_EYEBROW,
        ),
    ];
    for (sx, points, squeeze) in brows {
        for (j, (bx, (name, fap))) in [14.0f32, 29.0, 44.0].into_iter().zip(points).enumerate() {
            let v = skin.nearest([sx * bx, brow_line_y(bx), 90.0]);
            let vp = sp(v);
            let zone = skin.select(|_, p| front(p) && dist(p, vp) <= BROW_REACH);
            let mut influences = vec![sph(fap)];
            if j == 0 {
                influences.push(sph(squeeze));
            }
            items.push(Point {
                name,
                mesh: "skin",
                vertex: v,
                zone,
                influences,
            });
        }
    }
    // Cheeks (the lift's zone wide, so that the recipes' large lifts bulge the cheek
    // instead of folding it under the lower lids), nose.
    for (name, x, y, r, fap) in [
        ("5.1", 52.0f32, -30.0f32, 16.0f32, FapId::PUFF_L_CHEEK),
        ("5.2", -52.0, -30.0, 16.0, FapId::PUFF_R_CHEEK),
        ("5.3", 40.0, -14.0, 34.0, FapId::LIFT_L_CHEEK),
        ("5.4", -40.0, -14.0, 34.0, FapId::LIFT_R_CHEEK),
        ("9.1", 10.0, -22.0, 7.0, FapId::STRETCH_L_NOSE),
        ("9.2", -10.0, -22.0, 7.0, FapId::STRETCH_R_NOSE),
    ] {
        let v = skin.nearest([x, y, 100.0]);
        let vp = sp(v);
        let zone = skin.select(|_, p| front(p) && dist(p, vp) <= r);
        items.push(Point {
            name,
            mesh: "skin",
            vertex: v,
            zone,
            influences: vec![sph(fap)],
        });
    }
    let tip = skin.nearest([0.0, -16.0, 120.0]);
    let tp = sp(tip);
    items.push(Point {
        name: "9.3",
        mesh: "skin",
        vertex: tip,
        zone: skin.select(|_, p| front(p) && dist(p, tp) <= 10.0),
        influences: vec![sph(FapId::RAISE_NOSE), sph(FapId::BEND_NOSE)],
    });
    let base = skin.nearest([0.0, -28.0, 110.0]);
    items.push(Point::placed("9.15", "skin", base));
    items.push(Point::placed("7.1", "skin", *pivot));
    (items, lip_front)
}
