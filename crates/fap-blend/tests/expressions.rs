//! Expressions survive speech: during an expression span, its mouth features stay visible
//! on every frame (lip corners up for joy, down for sadness, lips stretched for fear, upper
//! lip raised for disgust, jaw dropped for surprise), while b/p/m still close the lips.
//! The sentences are the project's own (`fixtures/expressions`), not the paper's.

use std::path::Path;

use fap_blend::BlendMode;
use fap_blend::generate::{GenOptions, Generated, SegmentKind, generate};
use fap_blend::model::Model;
use fap_blend::ssml::{self, TextOptions};
use fap_format::FapId;
use fap_format::fap::Frame;

/// (expression, the FAPs whose mean shows it, the sign it takes, whether b/p/m override it)
const FEATURES: [(&str, &[u8], f64, bool); 5] = [
    ("joy", &[12, 13], 1.0, false),
    ("sadness", &[12, 13], -1.0, false),
    ("fear", &[6, 7], 1.0, false),
    ("disgust", &[8, 9], -1.0, true),
    ("surprise", &[3], 1.0, true),
];

fn generate_text(text: &str, mode: BlendMode) -> Generated {
    let script = ssml::parse(text, TextOptions::default()).expect("parses");
    let opts = GenOptions::default().mode(mode).blinks(false);
    generate(&script, Model::builtin(), opts).expect("generates")
}

fn mean(f: &Frame, faps: &[u8]) -> f64 {
    faps.iter()
        .map(|&n| f64::from(f.value_or_zero(FapId::new(n).expect("fap"))))
        .sum::<f64>()
        / faps.len() as f64
}

/// The model's own value of the feature at intensity 1.
fn target(name: &str, faps: &[u8]) -> f64 {
    let id = fap_format::tables::expressions::ExpressionId::from_name(name).expect("an expression");
    let cat = Model::builtin().expression(id);
    faps.iter()
        .map(|&n| {
            cat.targets
                .iter()
                .find(|t| t.fap.number() == n)
                .map_or(0.0, |t| t.target)
        })
        .sum::<f64>()
        / faps.len() as f64
}

/// The share of the span's frames (away from its flanks and, where closure overrides the
/// feature, from b/p/m) on which the tagged sentence shows at least half of the feature's
/// target more than the same sentence untagged.
fn share_shown(name: &str, faps: &[u8], sign: f64, bpm: bool, mode: BlendMode) -> (f64, usize) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/expressions")
        .join(format!("{name}.ssml"));
    let tagged = std::fs::read_to_string(&file).expect("fixture");
    let plain = tagged
        .replace(&format!("<expression type=\"{name}\">"), "")
        .replace("</expression>", "");
    let with = generate_text(&tagged, mode);
    let without = generate_text(&plain, mode);
    assert_eq!(with.stream.frames.len(), without.stream.frames.len());
    let want = target(name, faps);
    assert!(
        want * sign > 0.0,
        "{name}: the model's feature has the wrong sign"
    );
    let fps = with.trace.fps;
    let span = with
        .trace
        .segments
        .iter()
        .find(|s| s.kind == SegmentKind::Expression && s.label == name)
        .expect("the span");
    let closures: Vec<f64> = with
        .trace
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Viseme && s.label == "b")
        .map(|s| s.t_c)
        .collect();
    let (mut shown, mut counted) = (0, 0);
    for (n, (a, b)) in with
        .stream
        .frames
        .iter()
        .zip(&without.stream.frames)
        .enumerate()
    {
        let t = n as f64 / fps;
        if t < span.t_on + 0.3 || t > span.t_off - 0.3 {
            continue;
        }
        if bpm && closures.iter().any(|&c| (t - c).abs() < 0.12) {
            continue;
        }
        counted += 1;
        if (mean(a, faps) - mean(b, faps)) * sign >= 0.5 * want.abs() {
            shown += 1;
        }
    }
    (f64::from(shown) / counted.max(1) as f64, counted)
}

#[test]
fn every_expression_keeps_its_mouth_features_through_speech() {
    for (name, faps, sign, bpm) in FEATURES {
        let (layered, n) = share_shown(name, faps, sign, bpm, BlendMode::Layered);
        let (paper, _) = share_shown(name, faps, sign, bpm, BlendMode::Paper);
        println!(
            "{name:9} FAPs {faps:?}: shown on {:5.1} % of {n} span frames (layered), {:5.1} % (paper)",
            layered * 100.0,
            paper * 100.0
        );
        assert!(n > 20, "{name}: only {n} frames in the span");
        assert_eq!(layered, 1.0, "{name}: the feature fades during speech");
    }
}

#[test]
fn layered_is_the_default_mode() {
    assert_eq!(GenOptions::default().mode, BlendMode::Layered);
}

/// A FAP that one expression uses and the next leaves alone returns to rest inside the
/// next span (Eq. 3 normalises: were it defined by the first expression alone, it would
/// keep that expression's full target as long as any of its dominance is left).
#[test]
fn an_expression_leaves_nothing_behind_in_the_next_span() {
    let text = "<speak><expression type=\"joy\">好久没有见到你了</expression>\
                <expression type=\"sadness\">他走了以后家里只剩下我一个人</expression></speak>";
    for mode in [BlendMode::Layered, BlendMode::Paper] {
        let out = generate_text(text, mode);
        let span = out
            .trace
            .segments
            .iter()
            .find(|s| s.kind == SegmentKind::Expression && s.label == "sadness")
            .expect("the sadness span");
        let n = ((span.t_on + 1.0) * out.trace.fps) as usize;
        let f = &out.stream.frames[n];
        for fap in [41u8, 42, 21, 22, 59, 60] {
            let v = f.value_or_zero(FapId::new(fap).expect("fap"));
            let want = target("sadness", &[fap]) as f32;
            assert!(
                (v - want).abs() <= 5.0,
                "{mode:?}: FAP {fap} is {v} a second into sadness (its target {want})"
            );
        }
    }
}
