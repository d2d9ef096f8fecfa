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

/// How often a frame's mouth, read by the nearest prototype as any stream's would be,
/// names the Oculus viseme the generator's own track holds at that frame.
fn estimate_agreement(text: &str) -> (usize, usize, usize, usize) {
    let script = ssml::parse(text, TextOptions::default()).expect("parses");
    let opts = GenOptions::default().keep_visemes(true).keep_trace(false);
    let mut g = fap_blend::Generator::new(Model::builtin(), opts).expect("a generator");
    for u in &script.units {
        g.push(u).expect("pushed");
    }
    let mut frames = Vec::new();
    g.end_input();
    g.poll(&mut frames);
    let duration = frames.len() as f64 / 25.0;
    let cues = fap_blend::cues::viseme_cues(g.placed_syllables(), duration);
    let table = VisemeTable::standard();
    let (mut agree, mut rhubarb, mut total, mut speech) = (0, 0, 0, 0);
    let reader = ExpressionReader::new(Model::builtin()).expect("reader");
    for f in &frames {
        // The track's visemes from a frame before to a frame after: the mouth reaches each
        // shape a little before or after its part starts (coarticulation).
        let rows: Vec<&fap_format::rig::VisemeRow> = [-1.0, 0.0, 1.0]
            .iter()
            .filter_map(|d| {
                let t = (f64::from(f.number) + 0.5 + d) / 25.0;
                cues.iter().find(|c| c.start <= t && t < c.end)
            })
            .filter_map(|c| fap_blend::cues::rig_row(c.value))
            .collect();
        if rows.is_empty() {
            continue;
        }
        let read = table.nearest(f);
        total += 1;
        agree += usize::from(rows.iter().any(|r| r.oculus == read.oculus));
        rhubarb += usize::from(rows.iter().any(|r| r.rhubarb == read.rhubarb));
        let spoken = table.nearest(&reader.speech_part(f));
        speech += usize::from(rows.iter().any(|r| r.oculus == spoken.oculus));
    }
    (agree, rhubarb, total, speech)
}

#[test]
fn a_frames_mouth_mostly_names_the_viseme_the_track_holds() {
    for (label, text) in [
        (
            "neutral",
            "<speak>今天天气很好，我们一起去公园散步吧。爸爸妈妈都来了。</speak>".to_owned(),
        ),
        ("expressive", {
            let path = |n: &str| {
                Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../fixtures/paper/{n}.ssml"))
            };
            std::fs::read_to_string(path("joy")).expect("the fixture")
        }),
    ] {
        let (a, r, t, sp) = estimate_agreement(&text);
        let share = |n: usize| n as f64 / t as f64;
        eprintln!(
            "{label}: Oculus {:.0} %, Rhubarb {:.0} %, Oculus of the speech part {:.0} % of {t} frames",
            share(a) * 100.0,
            share(r) * 100.0,
            share(sp) * 100.0
        );
        // The shares docs/rigs.md states, less a margin: coarticulated frames lie between
        // prototypes, and an expression moves the mouth too.
        let (oculus, rhubarb, speech) = if label == "neutral" {
            (0.45, 0.55, 0.45)
        } else {
            (0.3, 0.4, 0.35)
        };
        assert!(
            share(a) >= oculus && share(r) >= rhubarb && share(sp) >= speech,
            "{label}"
        );
    }
}
