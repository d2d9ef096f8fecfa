//! The paper's six sentences (fixtures/paper), its Fig. 6 example, and the properties the
//! generator promises: valid streams, plausible durations, b/p/m closure, open jaw on
//! a/ai/ao, expressions inside their spans only, blinks, reproducibility, incremental ==
//! batch, and streams recomputable from their traces.

use std::path::{Path, PathBuf};

use fap_blend::BlendMode;
use fap_blend::generate::{GenOptions, Generated, Generator, SegmentKind, generate};
use fap_blend::model::Model;
use fap_blend::ssml::{self, Script, TextOptions};
use fap_format::FapId;
use fap_format::fap::Frame;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/paper")
        .join(name)
}

fn script(name: &str) -> Script {
    let text = std::fs::read_to_string(fixture(name)).expect("fixture");
    ssml::parse(&text, TextOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn run(s: &Script, opts: GenOptions) -> Generated {
    generate(s, Model::builtin(), opts).expect("generates")
}

fn v(f: &Frame, n: u8) -> f32 {
    f.value_or_zero(FapId::new(n).expect("fap"))
}

fn frame_at(out: &Generated, t: f64) -> &Frame {
    let n = ((t * out.trace.fps).round() as usize).min(out.stream.frames.len() - 1);
    &out.stream.frames[n]
}

/// Inner-lip gap in MNS (model convention): FAP3 − FAP4 − FAP5.
fn gap(f: &Frame) -> f32 {
    v(f, 3) - v(f, 4) - v(f, 5)
}

const SENTENCES: [(&str, &str, u8, i32, bool); 6] = [
    // file, expression, a FAP that shows it, its sign, whether the whole text is tagged
    ("anger.ssml", "anger", 31, -1, true),
    ("disgust.ssml", "disgust", 61, 1, false),
    ("fear.ssml", "fear", 31, 1, false),
    ("joy.ssml", "joy", 12, 1, false),
    ("sadness.ssml", "sadness", 31, 1, false),
    ("surprise.ssml", "surprise", 33, 1, false),
];

#[test]
fn the_six_sentences_give_valid_plausible_streams() {
    for (file, _, _, _, _) in SENTENCES {
        let s = script(file);
        assert!(s.warnings.is_empty(), "{file}: {:?}", s.warnings);
        let n = s.syllables().count();
        for mode in [BlendMode::Paper, BlendMode::Layered] {
            let out = run(&s, GenOptions::default().mode(mode));
            let dur = out.trace.duration_s;
            // 0.13 to 0.33 s a syllable, plus pauses.
            assert!(
                dur > n as f64 * 0.13 && dur < n as f64 * 0.33 + 4.0,
                "{file}: {n} syllables in {dur} s"
            );
            // The stream writes and reads back unchanged.
            let bytes = fap_format::fap::write(
                Vec::new(),
                &out.stream,
                &fap_format::fap::WriteOptions::new(),
            )
            .expect("writes");
            let back = fap_format::fap::read(&bytes[..]).expect("reads back");
            assert_eq!(back.frames, out.stream.frames, "{file}");
        }
    }
}

#[test]
fn lips_close_on_every_bpm_and_open_on_every_open_vowel() {
    for (file, _, _, _, _) in SENTENCES {
        let s = script(file);
        for mode in [BlendMode::Paper, BlendMode::Layered] {
            let out = run(&s, GenOptions::default().mode(mode));
            let mut checked = 0;
            for seg in &out.trace.segments {
                if seg.kind != SegmentKind::Viseme {
                    continue;
                }
                let f = frame_at(&out, seg.t_c);
                match seg.label.as_str() {
                    "b" => {
                        assert!(
                            gap(f) <= 0.0,
                            "{file} {mode:?}: {} at {:.3} s: gap {}",
                            seg.syllable.as_deref().unwrap_or("?"),
                            seg.t_c,
                            gap(f)
                        );
                        checked += 1;
                    }
                    "a" | "ai" | "ao" => {
                        assert!(
                            gap(f) >= 200.0,
                            "{file} {mode:?}: {} at {:.3} s: gap {}",
                            seg.syllable.as_deref().unwrap_or("?"),
                            seg.t_c,
                            gap(f)
                        );
                        checked += 1;
                    }
                    _ => {}
                }
            }
            assert!(checked > 3, "{file}");
        }
    }
}

#[test]
fn each_expression_shows_inside_its_span_and_not_outside() {
    for (file, name, fap, sign, whole) in SENTENCES {
        let s = script(file);
        for mode in [BlendMode::Paper, BlendMode::Layered] {
            let out = run(&s, GenOptions::default().mode(mode).blinks(false));
            let span = out
                .trace
                .segments
                .iter()
                .find(|g| g.kind == SegmentKind::Expression)
                .unwrap_or_else(|| panic!("{file}: no expression span"));
            assert_eq!(span.label, name);
            // Held on the plateau, after the onset has had time to rise.
            let from = if whole { 0.0 } else { span.t_on + 0.5 };
            let mut inside = 0;
            for (n, f) in out.stream.frames.iter().enumerate() {
                let t = n as f64 / 25.0;
                let x = v(f, fap) * sign as f32;
                if t >= from && t <= span.t_off {
                    assert!(
                        x > 80.0,
                        "{file} {mode:?}: FAP {fap} = {} at {t:.2} s",
                        v(f, fap)
                    );
                    inside += 1;
                }
                if !whole && t < span.t_on - 1.0 {
                    for brow in [12, 19, 31, 33, 37, 61] {
                        assert!(
                            v(f, brow).abs() < 20.0,
                            "{file}: FAP {brow} = {} at {t:.2} s, before the span",
                            v(f, brow)
                        );
                    }
                }
            }
            assert!(inside > 5, "{file}");
        }
    }
}

#[test]
fn blinks_are_present_and_reproducible() {
    let s = script("joy.ssml");
    let a = run(&s, GenOptions::default().seed(7));
    let b = run(&s, GenOptions::default().seed(7));
    let c = run(&s, GenOptions::default().seed(8));
    assert_eq!(a.stream.frames, b.stream.frames);
    assert_ne!(a.stream.frames, c.stream.frames);
    let closed = a.stream.frames.iter().filter(|f| v(f, 19) > 900.0).count();
    assert!(closed >= 1, "a blink closes the lids");
    assert!(
        a.trace
            .additive
            .contains_key(&fap_format::FapId::CLOSE_T_L_EYELID)
    );
    let none = run(&s, GenOptions::default().blinks(false));
    assert!(none.trace.additive.is_empty());
    assert!(none.stream.frames.iter().all(|f| v(f, 19) < 400.0));
}

#[test]
fn incremental_generation_gives_the_batch_frames() {
    let model = Model::default_model();
    for file in ["anger.ssml", "surprise.ssml"] {
        let s = script(file);
        for opts in [
            GenOptions::default(),
            GenOptions::default()
                .mode(BlendMode::Layered)
                .head_motion(true),
        ] {
            let batch = generate(&s, &model, opts).expect("batch");
            let mut g = Generator::new(&model, opts).expect("generator");
            let mut frames = Vec::new();
            let mut first_ready = None;
            for (k, u) in s.units.iter().enumerate() {
                g.push(u).expect("push");
                g.poll(&mut frames);
                if first_ready.is_none() && !frames.is_empty() {
                    first_ready = Some(k);
                }
            }
            let trace = g.finish(&mut frames);
            assert_eq!(frames, batch.stream.frames, "{file}");
            assert_eq!(trace, batch.trace);
            // Frames came out before the input ended.
            assert!(
                first_ready.is_some_and(|k| k + 5 < s.units.len()),
                "{file}: {first_ready:?}"
            );
        }
    }
}

#[test]
fn every_value_is_eq3_over_the_trace_plus_the_additive_part() {
    for mode in [BlendMode::Paper, BlendMode::Layered] {
        let s = script("surprise.ssml");
        let out = run(&s, GenOptions::default().mode(mode).head_motion(true));
        let json = serde_json::to_string(&out.trace).expect("serializes");
        let trace: fap_blend::Trace = serde_json::from_str(&json).expect("reads back");
        for f in &out.stream.frames {
            let values = trace.recompute(f.number);
            for (fap, value) in f.low_level() {
                let r = values.get(&fap).copied().unwrap_or(0.0);
                assert_eq!(
                    value as f64,
                    r.round(),
                    "{mode:?} frame {} FAP {}",
                    f.number,
                    fap.number()
                );
            }
        }
    }
}

#[test]
fn figure_6_er4_ba2_from_neutral_to_surprise() {
    let s = script("fig6.ssml");
    let labels: Vec<String> = s.syllables().map(|s| s.to_string()).collect();
    assert_eq!(labels, ["er4", "ba2"]);
    let out = run(&s, GenOptions::default().blinks(false));
    let seg = |label: &str| {
        out.trace
            .segments
            .iter()
            .find(|g| g.kind == SegmentKind::Viseme && g.label == label)
            .map(|g| g.t_c)
            .unwrap_or_else(|| panic!("no {label}"))
    };
    let (er, b, a) = (seg("er"), seg("b"), seg("a"));
    assert!(er < b && b < a);
    // The mouth opens on er, closes on b, opens wide on a.
    assert!(gap(frame_at(&out, er)) > 150.0);
    assert!(gap(frame_at(&out, b)) <= 0.0);
    assert!(gap(frame_at(&out, a)) > gap(frame_at(&out, er)));
    // The brows go from neutral to surprise across the utterance.
    let first = &out.stream.frames[0];
    let last = out.stream.frames.last().expect("frames");
    assert!(v(first, 33).abs() < 30.0);
    assert!(v(last, 33) > 200.0);
}

#[test]
fn text_without_syllables_still_gives_a_resting_stream() {
    let s = ssml::parse("。", TextOptions::default()).expect("reads");
    let out = run(&s, GenOptions::default().blinks(false));
    assert!(!out.stream.frames.is_empty());
    assert!(
        out.stream
            .frames
            .iter()
            .all(|f| f.low_level().all(|(_, x)| x == 0.0))
    );
}

/// Found by the `generate` fuzz target: a pause longer than the lookahead (here two
/// unread Latin words, 1.6 s) let frames out before the silence placed in it was known, so
/// incremental and batch frames differed. Also a leading break and a long `<break>`.
#[test]
fn incremental_equals_batch_across_long_pauses() {
    let model = Model::default_model();
    for text in [
        "好久没有见到的老gggggggggggggggggggggggggggggggggggg(gggggggggggggggggggggggg是<expression=\"joy\"> 太高兴了.</expression>",
        "<break time=\"3s\"/>你好<break time=\"5s\"/>再见",
        "你<break time=\"1.2s\"/>好<break time=\"2s\"/><expression type=\"sad\">好</expression>",
    ] {
        let s = ssml::parse(text, TextOptions::default()).expect("parses");
        for opts in [
            GenOptions::default(),
            GenOptions::default().mode(BlendMode::Layered),
        ] {
            let batch = generate(&s, &model, opts).expect("batch");
            let mut g = Generator::new(&model, opts).expect("generator");
            let mut frames = Vec::new();
            for u in &s.units {
                g.push(u).expect("push");
                g.poll(&mut frames);
            }
            let trace = g.finish(&mut frames);
            assert_eq!(frames, batch.stream.frames, "{text}");
            assert_eq!(trace, batch.trace);
        }
    }
}
