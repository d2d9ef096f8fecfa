//! Live input: `Generator::rest_until` makes frames final while no text comes, and a
//! stream fed with rests equals one fed the same units with pauses of the same lengths.

use fap_blend::BlendMode;
use fap_blend::FrameBatch;
use fap_blend::duration;
use fap_blend::generate::{GenOptions, Generator};
use fap_blend::model::Model;
use fap_blend::ssml::{self, PauseKind, Style, TextOptions, Unit};
use fap_format::Pos;
use fap_format::fap::Frame;

fn units(text: &str) -> Vec<Unit> {
    ssml::parse(text, TextOptions::default())
        .expect("test text")
        .units
}

fn pause(seconds: f64, style: Style) -> Unit {
    Unit::Pause {
        seconds,
        kind: PauseKind::Break,
        pos: Pos::default(),
        style,
    }
}

/// What a live caller pushes.
enum Step {
    Text(&'static str),
    /// Rest for this long after where the input stands.
    Rest(f64, Style),
}

/// Rests for `seconds` after where the input stands. A time already passed only ends the
/// held syllable's phrase; a pause before any text comes after the duration model's lead
/// silence.
fn rest(g: &mut Generator<'_>, seconds: f64, style: Style) {
    g.rest_until(0.0, style).expect("release");
    let from = if g.segment_count() == 0 {
        g.input_end_s().max(duration::LEAD_S)
    } else {
        g.input_end_s()
    };
    g.rest_until(from + seconds, style).expect("rest");
}

/// Feeds `steps` with rests; returns the frames and, for every step, how many frames had
/// been polled when it was pushed.
fn live(model: &Model, opts: GenOptions, steps: &[Step]) -> (Vec<Frame>, Vec<u32>) {
    let mut g = Generator::new(model, opts).expect("generator");
    let mut frames = Vec::new();
    let mut polled = Vec::new();
    for step in steps {
        match step {
            Step::Text(t) => {
                for u in units(t) {
                    g.push(&u).expect("push");
                }
            }
            Step::Rest(seconds, style) => rest(&mut g, *seconds, *style),
        }
        g.poll(&mut frames);
        polled.push(g.next_frame());
    }
    g.finish(&mut frames);
    (frames, polled)
}

/// [`live`], with the frames planned into one batch that goes on across every step (its
/// segments change as the input comes: open silences close, spans end) and computed at the
/// end in uneven pieces.
fn planned(model: &Model, opts: GenOptions, steps: &[Step]) -> Vec<Frame> {
    fn plan(g: &mut Generator<'_>, batch: &mut FrameBatch) {
        // A few frames at a time, so that planning stops and starts inside a batch.
        while g.plan_frames(batch, 3) > 0 {}
    }
    let mut g = Generator::new(model, opts).expect("generator");
    let mut batch = FrameBatch::new();
    for step in steps {
        match step {
            Step::Text(t) => {
                for u in units(t) {
                    g.push(&u).expect("push");
                    plan(&mut g, &mut batch);
                }
            }
            Step::Rest(seconds, style) => rest(&mut g, *seconds, *style),
        }
        plan(&mut g, &mut batch);
    }
    g.end_input();
    plan(&mut g, &mut batch);
    assert_eq!(batch.first_frame(), 0, "one batch from the first frame");
    assert_eq!(batch.len() as u32, g.frame_count().expect("ended"));
    let mut frames = Vec::new();
    let mut at = 0;
    for piece in [1, 7, 50].into_iter().cycle() {
        if at >= batch.len() {
            break;
        }
        batch.compute(at..at + piece, &mut frames);
        at += piece;
    }
    frames
}

/// The same steps with every rest a pause unit.
fn batch(model: &Model, opts: GenOptions, steps: &[Step]) -> Vec<Frame> {
    let mut g = Generator::new(model, opts).expect("generator");
    for step in steps {
        match step {
            Step::Text(t) => {
                for u in units(t) {
                    g.push(&u).expect("push");
                }
            }
            Step::Rest(seconds, style) => g.push(&pause(*seconds, *style)).expect("pause"),
        }
    }
    let mut frames = Vec::new();
    g.finish(&mut frames);
    frames
}

fn joy() -> Style {
    Style {
        expression: fap_format::tables::expressions::ExpressionId::Joy,
        ..Style::default()
    }
}

#[test]
fn rests_give_the_frames_of_pauses() {
    let model = Model::default_model();
    let cases: Vec<Vec<Step>> = vec![
        vec![
            Step::Text("今天天气很好。"),
            Step::Rest(1.3, Style::default()),
            Step::Text("我们去公园吧。"),
        ],
        // Before any text, several rests in a row, and at the end.
        vec![
            Step::Rest(0.2, Style::default()),
            Step::Rest(0.9, Style::default()),
            Step::Text("<expression type=\"surprise\">真的吗？</expression>"),
            Step::Rest(0.04, Style::default()),
            Step::Rest(2.0, Style::default()),
        ],
        // A rest inside an expression holds it; a short rest opens no silence.
        vec![
            Step::Text("<expression type=\"joy\">太高兴了。</expression>"),
            Step::Rest(0.1, joy()),
            Step::Rest(0.7, joy()),
            Step::Text("<expression type=\"joy\">你好。</expression>"),
            Step::Text("不吃饭"),
            Step::Rest(0.5, Style::default()),
        ],
    ];
    for mode in [BlendMode::Layered, BlendMode::Paper] {
        let opts = GenOptions::default().mode(mode);
        for (k, steps) in cases.iter().enumerate() {
            let (got, _) = live(&model, opts, steps);
            let want = batch(&model, opts, steps);
            assert_eq!(got.len(), want.len(), "case {k}, {mode:?}: frame count");
            for (a, b) in got.iter().zip(&want) {
                assert_eq!(a, b, "case {k}, {mode:?}: frame {}", a.number);
            }
        }
    }
}

#[test]
fn frames_planned_into_one_batch_across_the_input_are_the_batch_frames() {
    let model = Model::default_model();
    let steps = [
        Step::Rest(0.5, Style::default()),
        Step::Text("<expression type=\"joy\">今天天气很好。</expression>"),
        Step::Rest(1.3, joy()),
        Step::Text("<expression type=\"surprise\">真的吗？</expression>"),
        Step::Rest(0.9, Style::default()),
        Step::Text("我们去公园吧。"),
    ];
    for mode in [BlendMode::Layered, BlendMode::Paper] {
        for keep in [true, false] {
            let opts = GenOptions::default().mode(mode).keep_trace(keep);
            let got = planned(&model, opts, &steps);
            let want = batch(&model, opts, &steps);
            assert_eq!(got.len(), want.len(), "{mode:?}: frame count");
            for (a, b) in got.iter().zip(&want) {
                assert_eq!(a, b, "{mode:?}, keep_trace {keep}: frame {}", a.number);
            }
        }
    }
}

#[test]
fn a_rest_releases_the_frames_before_it() {
    let model = Model::default_model();
    let opts = GenOptions::default();
    let g = Generator::new(&model, opts).expect("generator");
    let lookahead = g.lookahead_s();
    let steps = [
        Step::Text("今天天气很好。"),
        Step::Rest(3.0, Style::default()),
        Step::Text("再见。"),
    ];
    let (frames, polled) = live(&model, opts, &steps);
    let batch_first = batch(&model, opts, &steps[..1]);
    // The first sentence, its pause and its tail of rest are out before the second comes:
    // everything up to the rest's end minus the lookahead.
    let sentence_frames = batch_first.len() as u32;
    assert!(
        polled[1] >= sentence_frames,
        "{} frames out after the rest, the sentence alone has {sentence_frames}",
        polled[1]
    );
    let mut g = Generator::new(&model, opts).expect("generator");
    for u in units("今天天气很好。") {
        g.push(&u).expect("push");
    }
    let until = g.input_end_s() + 3.0;
    g.rest_until(until, Style::default()).expect("rest");
    let mut out = Vec::new();
    g.poll(&mut out);
    let last_t = f64::from(out.len() as u32 - 1) / 25.0;
    assert!(last_t < until - lookahead.max(0.15) + 1e-9);
    assert!(
        last_t > until - lookahead.max(0.15) - 0.08,
        "{last_t} vs {until}"
    );
    assert!(frames.len() > out.len());
}

#[test]
fn rest_frames_before_any_text_are_the_rest_face() {
    let model = Model::default_model();
    let mut g = Generator::new(&model, GenOptions::default().blinks(false)).expect("generator");
    g.rest_until(5.0, Style::default()).expect("rest");
    let mut out = Vec::new();
    g.poll(&mut out);
    let expected = ((5.0 - g.lookahead_s()) * 25.0).ceil() as usize;
    assert_eq!(out.len(), expected, "rest frames");
    // The mouth at rest: every frame the same without blinks.
    assert!(
        out.windows(2)
            .all(|w| w[0].low_level().eq(w[1].low_level()))
    );
    assert!(g.rest_until(f64::NAN, Style::default()).is_err());
    g.end_input();
    assert!(g.rest_until(4.0, Style::default()).is_err());
}

#[test]
fn forgetting_finished_segments_changes_no_frame() {
    // Long enough that finished segments are dropped many times, with expression spans
    // that stay open over many of them, pauses, and both modes.
    let sentence = "<expression type=\"joy\">今天天气很好，我们去公园吧。</expression>\
                    <break time=\"700ms\"/>好久没有见到你了。\
                    <expression type=\"sadness\" intensity=\"0.6\">真是太难过了！</expression>";
    let text = sentence.repeat(60);
    let model = Model::default_model();
    for mode in [BlendMode::Layered, BlendMode::Paper] {
        let run = |keep: bool| {
            let opts = GenOptions::default().mode(mode).keep_trace(keep);
            let mut g = Generator::new(&model, opts).expect("generator");
            let mut frames = Vec::new();
            for u in units(&text) {
                g.push(&u).expect("push");
                g.poll(&mut frames);
            }
            g.end_input();
            g.poll(&mut frames);
            (frames, g.segment_count())
        };
        let (kept, placed) = run(true);
        let (forgot, placed_forgetting) = run(false);
        assert!(placed > 3000, "{placed} segments");
        assert_eq!(placed, placed_forgetting);
        assert_eq!(kept, forgot, "{mode:?}");
    }
    // A timing-only generator counts the same frames and gives none.
    let opts = GenOptions::default();
    let mut timer = Generator::timing_only(&model, opts).expect("generator");
    let mut g = Generator::new(&model, opts).expect("generator");
    let mut none = Vec::new();
    for u in units(&text) {
        timer.push(&u).expect("push");
        g.push(&u).expect("push");
        timer.poll(&mut none);
    }
    timer.end_input();
    g.end_input();
    timer.poll(&mut none);
    assert!(none.is_empty());
    assert_eq!(timer.frame_count(), g.frame_count());
}
