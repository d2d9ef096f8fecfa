//! Generated streams on avatar rigs: FAP -> ARKit -> FAP keeps every FAP the ARKit mapping
//! reads, within the errors `docs/rigs.md` states, and each expression drives the ARKit
//! shapes and the VRM expression that stand for it.

use std::collections::BTreeMap;
use std::path::Path;

use fap_blend::emotion::ExpressionReader;
use fap_blend::generate::{GenOptions, Generated, SegmentKind, generate};
use fap_blend::model::Model;
use fap_blend::ssml::{self, TextOptions};
use fap_format::FapId;
use fap_format::rig::{ArkitMap, ArkitShape, VisemeTable, VrmExpression, VrmFrame};

const EXPRESSIONS: [&str; 6] = ["joy", "sadness", "anger", "fear", "disgust", "surprise"];

fn sentence(dir: &str, name: &str) -> Generated {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(dir)
        .join(format!("{name}.ssml"));
    let text = std::fs::read_to_string(&path).expect("the fixture");
    let script = ssml::parse(&text, TextOptions::default()).expect("parses");
    generate(
        &script,
        Model::builtin(),
        GenOptions::default().head_motion(true),
    )
    .expect("generates")
}

/// The largest error per FAP over a FAP -> ARKit -> FAP round trip, FAPU (rotations in AU).
fn round_trip_errors(g: &Generated, errors: &mut BTreeMap<u8, f32>) {
    let map = ArkitMap::standard();
    let readable: Vec<FapId> = map.readable().collect();
    for f in &g.stream.frames {
        let back = map.to_fap(&map.to_arkit(f), f.number);
        for (fap, v) in f.low_level() {
            if !readable.contains(&fap) {
                continue;
            }
            let e = (back.value_or_zero(fap) - v).abs();
            let slot = errors.entry(fap.number()).or_insert(0.0);
            *slot = slot.max(e);
        }
    }
}

/// The error a round trip may leave on a FAP, FAPU (rotations in AU): the bounds of the
/// table in `docs/rigs.md`. The jaw, the lip corners, protrusion, cheeks and rotations each
/// have shapes of their own and come back exactly (within the CSV's rounding); the mid-lip,
/// lid, brow and nose FAPs are shared by shapes whose recipes are Greta's AUs, which the
/// model combines by Greta's rule (the largest, not the sum, where AUs agree), so that some
/// combinations have no exact set of weights (where two AUs meet often, as AU1 and AU2 in
/// surprise, the second AU's recipe is what it adds to the first under that rule).
fn bound(fap: u8) -> f32 {
    match fap {
        4 | 5 | 8..=11 => 85.0,
        19..=22 => 50.0,
        31..=38 => 35.0,
        41 | 42 => 12.0,
        61 | 62 => 30.0,
        16 | 17 => 5.0,
        _ => 2.0,
    }
}

#[test]
fn a_round_trip_keeps_every_fap_the_mapping_reads() {
    let mut errors = BTreeMap::new();
    for dir in ["paper", "expressions"] {
        for name in EXPRESSIONS {
            round_trip_errors(&sentence(dir, name), &mut errors);
        }
    }
    let table: Vec<String> = errors.iter().map(|(f, e)| format!("{f}:{e:.1}")).collect();
    eprintln!("largest round-trip error per FAP: {}", table.join(" "));
    for (fap, e) in &errors {
        assert!(
            *e <= bound(*fap),
            "FAP {fap}: {e} FAPU (all: {})",
            table.join(" ")
        );
    }
}

/// Mean ARKit weights and VRM weights over the frames of the expression's span.
fn span_means(name: &str) -> (BTreeMap<ArkitShape, f32>, BTreeMap<VrmExpression, f32>, f32) {
    let g = sentence("expressions", name);
    let span = g
        .trace
        .segments
        .iter()
        .find(|s| s.kind == SegmentKind::Expression)
        .map(|s| (s.t_on, s.t_off))
        .expect("an expression span");
    let map = ArkitMap::standard();
    let table = VisemeTable::standard();
    let reader = ExpressionReader::new(Model::builtin()).expect("reader");
    let index = EXPRESSIONS.iter().position(|e| *e == name).expect("a name");
    let (mut arkit, mut vrm) = (BTreeMap::new(), BTreeMap::new());
    let (mut n, mut recognised) = (0.0f32, 0.0f32);
    for f in &g.stream.frames {
        let t = f64::from(f.number) / 25.0;
        if t < span.0 + 0.5 || t > span.1 {
            continue;
        }
        n += 1.0;
        let rig = map.to_arkit(f);
        let emotions = reader.read(f);
        let best = (0..6).max_by(|a, b| emotions[*a].total_cmp(&emotions[*b]));
        if best == Some(index) {
            recognised += 1.0;
        }
        let v = VrmFrame::new(&table.oculus_weights(f), &rig, &emotions);
        for s in ArkitShape::ALL {
            *arkit.entry(s).or_insert(0.0) += rig.weight(s);
        }
        for e in VrmExpression::ALL {
            *vrm.entry(e).or_insert(0.0) += v.weight(e);
        }
    }
    assert!(n > 10.0, "{name}: a span of {n} frames");
    arkit.values_mut().for_each(|w| *w /= n);
    vrm.values_mut().for_each(|w| *w /= n);
    (arkit, vrm, recognised / n)
}

#[test]
fn each_expression_drives_its_shapes() {
    use ArkitShape as A;
    use VrmExpression as V;
    let cases: [(&str, &[A], V); 6] = [
        (
            "joy",
            &[A::MouthSmileLeft, A::MouthSmileRight, A::CheekSquintLeft],
            V::Happy,
        ),
        (
            "sadness",
            &[A::BrowInnerUp, A::MouthFrownLeft, A::MouthFrownRight],
            V::Sad,
        ),
        ("anger", &[A::BrowDownLeft, A::BrowDownRight], V::Angry),
        (
            "fear",
            &[A::BrowInnerUp, A::EyeWideLeft, A::MouthStretchLeft],
            V::Fear,
        ),
        (
            "disgust",
            &[A::NoseSneerLeft, A::MouthUpperUpLeft],
            V::Disgust,
        ),
        (
            "surprise",
            &[
                A::JawOpen,
                A::BrowInnerUp,
                A::BrowOuterUpLeft,
                A::EyeWideLeft,
            ],
            V::Surprised,
        ),
    ];
    for (name, shapes, preset) in cases {
        let (arkit, vrm, recognised) = span_means(name);
        let shown: Vec<String> = shapes
            .iter()
            .map(|s| format!("{} {:.2}", s.name(), arkit[s]))
            .collect();
        eprintln!(
            "{name}: {}; VRM {} {:.2}; read as {name} on {:.0} % of the span's frames",
            shown.join(", "),
            preset.name(),
            vrm[&preset],
            recognised * 100.0
        );
        for s in shapes {
            assert!(arkit[s] >= 0.2, "{name}: {} is {:.2}", s.name(), arkit[s]);
        }
        assert!(
            vrm[&preset] >= 0.5,
            "{name}: VRM {} is {:.2}",
            preset.name(),
            vrm[&preset]
        );
        assert!(
            recognised >= 0.9,
            "{name}: read right on {recognised:.2} of the frames"
        );
    }
}
