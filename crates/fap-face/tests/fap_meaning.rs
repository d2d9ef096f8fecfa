//! A FAP value means the same motion on every face (the standard's meaning, the default
//! deformation mode), measured on the deformed meshes of the built-in face and of the Song
//! head: every bound feature point moves by value × FAPU along its FAP's direction, each
//! viseme opens the inner lips by the same number of MNS on both faces, the jaw carries the
//! whole lower lip, and no expression tears or folds the skin under it.

mod common;

use fap_blend::model::Model;
use fap_face::deform::{DeformMode, DeformOptions, Deformer};
use fap_face::{Face, LoadOptions, builtin};
use fap_format::fap::Frame;
use fap_format::fap::fill::{self, FillRules};
use fap_format::fap::scale::{UnitTable, factor};
use fap_format::tables::faps::MotionKind;
use fap_format::{FapId, FeaturePointId};

fn song() -> Option<Face> {
    let path = common::song()?;
    Some(Face::load(path, LoadOptions::default().textures(false)).expect("Song loads"))
}

/// Deformed position of vertex `v` of mesh `mesh`.
fn moved(face: &Face, d: &Deformer, frame: &Frame, mesh: usize, v: u32) -> [f32; 3] {
    let mut out = Vec::new();
    d.apply(frame, mesh, face.meshes[mesh].positions(), &mut out);
    out[v as usize]
}

/// For every feature point (its first item) and every translation FAP among its influences: one frame with
/// only that FAP at `value`; the control vertex's displacement along the FAP's direction,
/// against value × FAPU (times the sign of the author's weights). Returns the FAPs checked.
fn check_every_bound_fap(face: &Face, label: &str) -> Vec<FapId> {
    let d = Deformer::new(face, DeformOptions::default());
    let mut checked = 0;
    let mut faps_checked = Vec::new();
    let mut worst: f32 = 0.0;
    for (k, p) in face.points.iter().enumerate() {
        // A feature point's first item is the point; its other items (teeth, throat) move
        // with it in the author's proportion.
        if face.points[..k].iter().any(|q| q.name == p.name) {
            continue;
        }
        let mut faps: Vec<FapId> = p.influences.iter().map(|i| i.fap).collect();
        faps.sort_by_key(|f| f.index());
        faps.dedup();
        for fap in faps {
            let info = fap.info();
            if info.motion != MotionKind::Translation {
                continue;
            }
            let Some(dir) = info.unit_vector() else {
                continue;
            };
            let sign: f32 = p
                .influences
                .iter()
                .filter(|i| i.fap == fap)
                .map(|i| i.weight)
                .sum::<f32>()
                .signum();
            if p.influences.iter().all(|i| i.fap != fap || i.weight == 0.0) {
                continue;
            }
            let value = 200.0;
            let mut frame = Frame::new(0);
            frame.set(fap, value).expect("a low-level FAP");
            let rest = face.meshes[p.mesh].positions()[p.vertex as usize];
            let now = moved(face, &d, &frame, p.mesh, p.vertex);
            let along: f32 = (0..3).map(|k| (now[k] - rest[k]) * dir[k]).sum();
            let want = sign * value * factor(fap, &face.fapu, UnitTable::Standard);
            let err = (along - want).abs() / want.abs();
            worst = worst.max(err);
            assert!(
                err <= 0.02,
                "{label}: {} on {} moves {along} along FAP {} ({}), expected {want}",
                p.name,
                face.meshes[p.mesh].name(),
                fap.number(),
                info.name
            );
            checked += 1;
            faps_checked.push(fap);
        }
    }
    println!(
        "{label}: {checked} point/FAP pairs, worst error {:.3} %",
        worst * 100.0
    );
    assert!(checked > 20, "{label}: only {checked} pairs checked");
    faps_checked
}

#[test]
fn every_bound_fap_moves_its_feature_point_by_value_times_fapu_on_the_builtin_face() {
    let face = builtin::face().expect("the built-in face");
    let checked = check_every_bound_fap(&face, "built-in");
    // The ears (10.1-10.6) are among them: FAP 65-68 raise them and pull them back.
    for number in 65..=68 {
        let fap = FapId::new(number).expect("a FAP number");
        assert!(checked.contains(&fap), "FAP {number} not checked");
    }
}

#[test]
fn every_bound_fap_moves_its_feature_point_by_value_times_fapu_on_song() {
    let Some(face) = song() else { return };
    check_every_bound_fap(&face, "Song");
}

/// Xface's raw weights move Song's feature points by 2 × weight of the value: about half.
#[test]
fn xface_mode_keeps_the_raw_weights() {
    let Some(face) = song() else { return };
    let d = Deformer::new(&face, DeformOptions::default().mode(DeformMode::Xface));
    let jaw = FapId::OPEN_JAW;
    let chin = face
        .points
        .iter()
        .find(|p| p.name == "2.1" && face.meshes[p.mesh].name() == "song_head-FACES")
        .expect("2.1");
    let mut frame = Frame::new(0);
    frame.set(jaw, 500.0).expect("a low-level FAP");
    let rest = face.meshes[chin.mesh].positions()[chin.vertex as usize];
    let now = moved(&face, &d, &frame, chin.mesh, chin.vertex);
    let unit = factor(jaw, &face.fapu, UnitTable::Standard);
    let ratio = (rest[1] - now[1]) / (500.0 * unit);
    assert!(
        (ratio - 0.6).abs() < 1e-3,
        "2 × 0.3 of the value, got {ratio}"
    );
}

/// The inner-lip opening (2.2 above 2.3, change from rest) in MNS0 for a frame, filled as
/// fap-view fills it (left/right, then inner/outer by the standard's rule).
fn opening_mns(face: &Face, d: &Deformer, targets: &[(FapId, f64)]) -> f32 {
    let mut frame = Frame::new(0);
    for &(f, v) in targets {
        frame.set(f, v as f32).expect("a low-level FAP");
    }
    fill::left_right(&mut frame);
    fill::inner_outer(&mut frame, FillRules::Standard);
    let point = |g, i| {
        let id = FeaturePointId::new(g, i);
        face.points
            .iter()
            .find(|p| p.feature_point == id && p.mesh == 0)
            .expect("an inner lip point on the first mesh")
    };
    let (up, low) = (point(2, 2), point(2, 3));
    let rest = face.meshes[0].positions();
    let gap_rest = rest[up.vertex as usize][1] - rest[low.vertex as usize][1];
    let gap = moved(face, d, &frame, 0, up.vertex)[1] - moved(face, d, &frame, 0, low.vertex)[1];
    (gap - gap_rest) / face.fapu.mns0
}

#[test]
fn every_viseme_opens_the_lips_alike_on_both_faces() {
    let Some(song) = song() else { return };
    let builtin = builtin::face().expect("the built-in face");
    let model = Model::default_model();
    let ds = Deformer::new(&song, DeformOptions::default());
    let db = Deformer::new(&builtin, DeformOptions::default());
    let mut wrong = Vec::new();
    for (label, cat) in model.categories() {
        if !label.starts_with("viseme.") {
            continue;
        }
        let targets: Vec<(FapId, f64)> = cat.targets.iter().map(|t| (t.fap, t.target)).collect();
        let s = opening_mns(&song, &ds, &targets);
        let b = opening_mns(&builtin, &db, &targets);
        println!("{label:12} built-in {b:7.3} MNS0   Song {s:7.3} MNS0");
        if (s - b).abs() > 0.15 * b.abs().max(s.abs()) {
            wrong.push(label);
        }
    }
    assert!(wrong.is_empty(), "the lips open differently for {wrong:?}");
}

/// A machine-made face with thousands of overlapping zones (every point's zone the whole
/// mesh, the same FAPs everywhere) still gets its weights: the coupled solve, the neighbour
/// separation and the edge taper have bounds, so the work stays near linear.
#[test]
fn thousands_of_overlapping_zones_do_not_stall_the_deformer() {
    use fap_face::Mesh;
    use fap_format::fdp::Document;
    let n = 40u32;
    let positions: Vec<[f32; 3]> = (0..n * n)
        .map(|k| [(k % n) as f32, (k / n) as f32, 0.0])
        .collect();
    let mut triangles = Vec::new();
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let a = y * n + x;
            triangles.push([a, a + 1, a + n + 1]);
            triangles.push([a, a + n + 1, a + n]);
        }
    }
    let mesh = Mesh::new("grid", positions, triangles, Vec::new(), Vec::new()).expect("mesh");
    let zone: String = (0..n * n).map(|v| format!("{v} ")).collect();
    let mut fdp = String::from(
        "<?xml version=\"1.0\"?>\n<xfdp><head><file version=\"0.2\"/>\
         <fapu ENS0=\"20\" ES0=\"40\" IRISD0=\"5\" MNS0=\"10\" MW0=\"30\"/></head>\
         <source><entity alias=\"Rest\" category=\"Expression\"><mesh file=\"grid.obj\" \
         format=\"obj\"/></entity></source>\n",
    );
    // 600 points: more than the coupled solve (64 a FAP) and the neighbour separation (256
    // an axis) take on.
    for k in 0..600u32 {
        let fap = 2 + k % 8; // FAPs 3-10 (0-based 2-9), several on one axis
        fdp.push_str(&format!(
            "<fdp name=\"p{k}\" index=\"{}\" affects=\"grid\"><indices>{zone}</indices>\
             <influence weight=\"0.25\" fap=\"{fap}\" type=\"RaisedCosInfluenceSph\"/></fdp>\n",
            (k * 7) % (n * n)
        ));
    }
    fdp.push_str("</xfdp>\n");
    let doc = Document::parse(&fdp).expect("parses");
    let face = Face::from_parts(doc, vec![mesh], vec![None], Vec::new()).expect("binds");
    assert_eq!(face.points.len(), 600);
    let d = Deformer::new(&face, DeformOptions::default());
    let mut frame = Frame::new(0);
    frame.set(FapId::OPEN_JAW, 100.0).expect("a low-level FAP");
    let mut out = Vec::new();
    d.apply(&frame, 0, face.meshes[0].positions(), &mut out);
    assert!(out.iter().flatten().all(|v| v.is_finite()));
}

/// On the built-in face, no expression (at intensity 1, alone and with a blink) pushes an
/// eyelid into its eyeball.
#[test]
fn the_expressions_keep_lids_outside_the_eyeballs() {
    let face = builtin::face().expect("the built-in face");
    let model = Model::builtin();
    let d = Deformer::new(&face, DeformOptions::default());
    let centre = |name: &str| {
        let (_, m) = face.mesh(name).expect("eyeball");
        let (lo, hi) = m.bounds().expect("bounds");
        [
            (lo[0] + hi[0]) / 2.0,
            (lo[1] + hi[1]) / 2.0,
            (lo[2] + hi[2]) / 2.0,
        ]
    };
    let eyes = [centre("eyeball_left"), centre("eyeball_right")];
    let mut worst = f32::INFINITY;
    for id in fap_format::tables::expressions::ExpressionId::ALL {
        for blink in [0.0f32, 1150.0] {
            let mut frame = Frame::new(0);
            for t in &model.expression(id).targets {
                frame.set(t.fap, t.target as f32).expect("a low-level FAP");
            }
            for lid in [FapId::CLOSE_T_L_EYELID, FapId::CLOSE_T_R_EYELID] {
                frame
                    .set(lid, frame.value_or_zero(lid) + blink)
                    .expect("a low-level FAP");
            }
            for (k, m) in face.meshes.iter().enumerate() {
                if !m.name().starts_with("lid_") {
                    continue;
                }
                let c = if m.name().ends_with("left") {
                    eyes[0]
                } else {
                    eyes[1]
                };
                let mut out = Vec::new();
                d.apply(&frame, k, m.positions(), &mut out);
                for p in &out {
                    let r = ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2))
                        .sqrt();
                    worst = worst.min(r - builtin::EYE_RADIUS);
                }
            }
        }
    }
    println!("closest lid vertex to an eyeball's surface: {worst:.2} units");
    assert!(worst >= 0.0, "a lid goes {} units into its eyeball", -worst);
}

/// On the built-in face, no viseme and no expression (each target alone, filled as fap-view
/// fills it) pushes a lip through the teeth: every skin vertex in front of a row of teeth at
/// rest stays in front of it.
#[test]
fn no_target_pushes_the_lips_through_the_teeth() {
    let face = builtin::face().expect("the built-in face");
    let model = Model::default_model();
    let d = Deformer::new(&face, DeformOptions::default());
    let (skin_index, skin) = face.mesh("skin").expect("skin");
    // Each row of teeth as its front surface: for a column x, the largest z of its vertices
    // there, over its height (the lower teeth's far anchor vertex is left out), as the frame
    // moves them (the lower row follows the jaw).
    let teeth_rows = |frame: &Frame| -> Vec<(f32, f32, Vec<[f32; 3]>)> {
        ["teeth_upper", "teeth_lower"]
            .iter()
            .map(|name| {
                let (k, m) = face.mesh(name).expect("teeth");
                let mut moved = Vec::new();
                d.apply(frame, k, m.positions(), &mut moved);
                let p: Vec<[f32; 3]> = moved.into_iter().filter(|p| p[1] > -1000.0).collect();
                let lo = p.iter().map(|q| q[1]).fold(f32::MAX, f32::min);
                let hi = p.iter().map(|q| q[1]).fold(f32::MIN, f32::max);
                (lo, hi, p)
            })
            .collect()
    };
    let rest_rows = teeth_rows(&Frame::new(0));
    let front_at = |teeth: &[[f32; 3]], x: f32| {
        teeth
            .iter()
            .filter(|q| (q[0] - x).abs() <= 2.0)
            .map(|q| q[2])
            .fold(f32::MIN, f32::max)
    };
    let mut worst = f32::INFINITY;
    let mut at = String::new();
    for (label, cat) in model.categories() {
        let mut frame = Frame::new(0);
        for t in &cat.targets {
            frame.set(t.fap, t.target as f32).expect("a low-level FAP");
        }
        fill::left_right(&mut frame);
        fill::inner_outer(&mut frame, FillRules::Standard);
        let mut moved = Vec::new();
        d.apply(&frame, skin_index, skin.positions(), &mut moved);
        let rows = teeth_rows(&frame);
        for (rest, now) in skin.positions().iter().zip(&moved) {
            for ((lo, hi, teeth), (_, _, moved_teeth)) in rest_rows.iter().zip(&rows) {
                let x_span = teeth.iter().map(|q| q[0].abs()).fold(0.0f32, f32::max);
                if rest[0].abs() > x_span - 1.0 || rest[1] < *lo || rest[1] > *hi {
                    continue;
                }
                let front = front_at(teeth, rest[0]);
                if rest[2] <= front {
                    continue;
                }
                // Still in front of that row where the lip is now, if the row is there.
                let (mlo, mhi) = (
                    moved_teeth.iter().map(|q| q[1]).fold(f32::MAX, f32::min),
                    moved_teeth.iter().map(|q| q[1]).fold(f32::MIN, f32::max),
                );
                if now[1] < mlo || now[1] > mhi {
                    continue;
                }
                let gap = now[2] - front_at(moved_teeth, now[0]);
                if gap < worst {
                    worst = gap;
                    at = format!("{label} at ({:.1}, {:.1})", rest[0], rest[1]);
                }
            }
        }
    }
    println!("closest lip vertex to the teeth: {worst:.2} units in front ({at})");
    assert!(
        worst > 0.0,
        "a lip goes {:.2} units through the teeth: {at}",
        -worst
    );
}

/// The mesh that feature point `name` is on (its first item's).
fn mesh_of(face: &Face, name: &str) -> usize {
    face.points
        .iter()
        .find(|p| p.name == name)
        .map(|p| p.mesh)
        .unwrap_or_else(|| panic!("{name} is bound"))
}

/// Folds in the skin between the lower lip and the chin that a frame makes: front-facing
/// triangles there (below 15 % of the way from the outer lower lip's middle, 8.2, to the
/// chin, 2.1, and within the mouth's width) that the frame, filled as fap-view fills it,
/// turns over in the front view (by at least a twentieth of their area).
#[derive(Clone, Copy, Debug, Default)]
struct ChinFolds {
    /// Folds whose upper vertex went down further than the jaw: the lip pulled down through
    /// the skin below it (a tear under the lip).
    pulled_down: usize,
    /// Folds whose upper vertex went down less than the jaw, or up: the skin below a raised
    /// lip bunched up (a crease).
    lifted: usize,
    /// Their projected area, in the face's square units.
    area: f32,
}

fn chin_folds(face: &Face, d: &Deformer, frame: &Frame) -> ChinFolds {
    let point = |name: &str| {
        face.feature_point_position(name.parse().expect("a feature point"))
            .unwrap_or_else(|| panic!("the face binds {name}"))
    };
    let (lip, chin) = (point("8.2"), point("2.1"));
    let (left, right) = (point("8.4"), point("8.3"));
    let centre = (left[0] + right[0]) / 2.0;
    let half_width = 0.9 * (left[0] - right[0]).abs() / 2.0;
    let span = lip[1] - chin[1];
    let (bottom, top) = (chin[1] + 0.1 * span, lip[1] - 0.15 * span);
    let mut frame = frame.clone();
    fill::left_right(&mut frame);
    fill::inner_outer(&mut frame, FillRules::Standard);
    // The skin: the mesh the outer lower lip's feature point is on.
    let skin = mesh_of(face, "8.2");
    let rest = face.meshes[skin].positions();
    let mut moved = Vec::new();
    d.apply(&frame, skin, rest, &mut moved);
    let projected =
        |[a, b, c]: [[f32; 3]; 3]| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let mut folds = ChinFolds::default();
    for t in face.meshes[skin].triangles() {
        let was = t.map(|i| rest[i as usize]);
        let now = t.map(|i| moved[i as usize]);
        let [a, b, c] = was;
        let (u, v) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let normal = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let area = (normal[0].powi(2) + normal[1].powi(2) + normal[2].powi(2)).sqrt();
        let (gx, gy) = ((a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0);
        let inside = (gx - centre).abs() < half_width && gy > bottom && gy < top;
        // Facing the viewer at rest (its normal at least 17° from edge-on).
        let facing = area > 1e-6 && projected(was) > 0.3 * area;
        // Turned over by a twentieth of its own area at least: a sliver that barely turns is
        // edge-on and shows nothing.
        if !(inside && facing && projected(now) < -0.05 * projected(was)) {
            continue;
        }
        let upper = (0..3)
            .max_by(|&i, &j| was[i][1].total_cmp(&was[j][1]))
            .expect("three vertices");
        // Relative to the jaw, which carries the lower lip (FAP 3 is down, in MNS).
        let jaw = -frame.value_or_zero(FapId::OPEN_JAW)
            * factor(FapId::OPEN_JAW, &face.fapu, UnitTable::Standard);
        if now[upper][1] - was[upper][1] < jaw {
            folds.pulled_down += 1;
        } else {
            folds.lifted += 1;
        }
        folds.area += -projected(now) / 2.0;
    }
    folds
}

/// Each expression's target (intensity 1) alone, and added to each viseme's target but
/// b/p/m's (what the layered mode gives on a syllable's plateau; b/p/m closure holds the
/// expression's mouth back), with the pose's name.
fn expression_poses(model: &Model) -> Vec<(String, Frame)> {
    let targets = |cat: &fap_blend::model::Category| -> Vec<(FapId, f32)> {
        cat.targets
            .iter()
            .map(|t| (t.fap, t.target as f32))
            .collect()
    };
    let mut bases: Vec<(String, Vec<(FapId, f32)>)> = vec![("alone".to_owned(), Vec::new())];
    for (name, cat) in model.categories() {
        if name.starts_with("viseme.") && name != "viseme.b" {
            bases.push((name, targets(cat)));
        }
    }
    let mut poses = Vec::new();
    for (name, cat) in model.categories() {
        if !name.starts_with("expression.") {
            continue;
        }
        for (base, base_targets) in &bases {
            let mut frame = Frame::new(0);
            for &(fap, v) in base_targets.iter().chain(&targets(cat)) {
                frame
                    .set(fap, frame.value_or_zero(fap) + v)
                    .expect("a low-level FAP");
            }
            poses.push((format!("{name} on {base}"), frame));
        }
    }
    poses
}

/// On the built-in face, no expression folds the skin under the lower lip, alone or on any
/// viseme. With AU26 putting most of the jaw drop in the lower lip, surprise did.
#[test]
fn no_expression_folds_the_skin_under_the_lower_lip_of_the_builtin_face() {
    let face = builtin::face().expect("the built-in face");
    let d = Deformer::new(&face, DeformOptions::default());
    let poses = expression_poses(&Model::default_model());
    for (name, frame) in &poses {
        let folds = chin_folds(&face, &d, frame);
        assert_eq!(
            folds.pulled_down + folds.lifted,
            0,
            "{name} folds the skin under the lower lip: {folds:?}"
        );
    }
    println!("{} poses, no fold under the lower lip", poses.len());
}

/// On Song, no expression pulls the lower lip down through the skin below it, alone or on
/// any viseme. With AU26 putting most of the jaw drop in the lip (337 FAPU below the jaw),
/// surprise tore the skin under the lip. Song's small lower-lip zones do crease when the
/// lip is raised (joy's and anger's lower lip, and b/p/m's): that is counted and shown, not
/// failed (`docs/expressions.md`).
#[test]
fn no_expression_pulls_the_lower_lip_through_the_skin_on_song() {
    let Some(face) = song() else { return };
    let d = Deformer::new(&face, DeformOptions::default());
    let poses = expression_poses(&Model::default_model());
    let mut creased = 0;
    for (name, frame) in &poses {
        let folds = chin_folds(&face, &d, frame);
        assert_eq!(
            folds.pulled_down, 0,
            "{name} pulls the lower lip through the skin: {folds:?}"
        );
        creased += usize::from(folds.lifted > 0);
    }
    println!(
        "{} poses: none pulls the lower lip through the skin; {creased} crease it",
        poses.len()
    );
}

/// The jaw carries the whole lower lip between its side points (2.8 and 2.9), from its
/// inner edge (2.3) to its outer edge (8.2), not only the feature points: on every face each
/// of those vertices moves down by the jaw's motion, to 5 %. The middle of Song's lower lip
/// lagged to 70 % and stood up as a notch in every open vowel; the built-in face's lip lost
/// riders for want of slots and lagged to 94 % here (and to 21 % between 2.8 and its corner,
/// which made an open mouth a box).
#[test]
fn the_jaw_carries_the_whole_lower_lip() {
    let mut faces = vec![("built-in", builtin::face().expect("the built-in face"))];
    faces.extend(song().map(|f| ("Song", f)));
    for (label, face) in &faces {
        let d = Deformer::new(face, DeformOptions::default());
        let point = |name: &str| {
            face.feature_point_position(name.parse().expect("a feature point"))
                .unwrap_or_else(|| panic!("{label} binds {name}"))
        };
        let (inner, outer, side) = (point("2.3"), point("8.2"), point("2.8"));
        let skin = mesh_of(face, "2.3");
        let value = 500.0;
        let mut frame = Frame::new(0);
        frame.set(FapId::OPEN_JAW, value).expect("a low-level FAP");
        let jaw = value * factor(FapId::OPEN_JAW, &face.fapu, UnitTable::Standard);
        let rest = face.meshes[skin].positions();
        let mut moved = Vec::new();
        d.apply(&frame, skin, rest, &mut moved);
        let (mut worst, mut at, mut checked) = (f32::INFINITY, [0.0f32; 3], 0);
        for (p, q) in rest.iter().zip(&moved) {
            let on_lip = p[0].abs() <= side[0].abs()
                && p[1] <= inner[1] + 0.01
                && p[1] >= outer[1] - 0.01
                && p[2] > inner[2] - 3.0;
            // The upper lip's vertices on the mouth line (the built-in face's slit) stay.
            if !on_lip || (q[1] - p[1]).abs() < 1e-4 {
                continue;
            }
            let share = (p[1] - q[1]) / jaw;
            if share < worst {
                (worst, at) = (share, *p);
            }
            checked += 1;
        }
        println!(
            "{label}: {checked} lower-lip vertices; the least carried moves {worst:.3} of the jaw, at {at:?}"
        );
        assert!(
            checked >= 10,
            "{label}: only {checked} lower-lip vertices found"
        );
        assert!(
            worst >= 0.95,
            "{label}: a lower-lip vertex at {at:?} moves {worst:.3} of the jaw"
        );
    }
}
