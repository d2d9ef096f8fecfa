//! Timed input to the generator on its own: syllables placed where they sound in audio
//! (`Generator::push_sounded`) and frames made final at a wall-clock time
//! (`Generator::commit_frames`).

use fap_blend::generate::{
    GenError, GenOptions, Generator, MAX_DURATION_S, SegmentKind, TraceSegment,
};
use fap_blend::model::Model;
use fap_blend::pinyin::{self, Syllable};
use fap_blend::ssml::{self, Style, TextOptions};
use fap_blend::timing::{EDGE_SILENCE_S, Sounded};
use fap_format::fap::Frame;

fn syllable(text: &str) -> Syllable {
    pinyin::parse(text).expect("a pinyin syllable")
}

/// The viseme segments of a trace: (label, t_c).
fn visemes(segments: &[TraceSegment]) -> Vec<(String, f64)> {
    segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Viseme)
        .map(|s| (s.label.clone(), s.t_c))
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn a_sounded_stop_closes_in_the_silence_before_its_burst() {
    let model = Model::default_model();
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    let style = Style::default();
    // `ba1` sounds from 1.0 s to 1.2 s, after 60 ms of closure; `ma1` from 1.3 s, its
    // murmur to 1.38 s.
    let ba = Sounded {
        start_s: 1.0,
        release_s: 1.05,
        end_s: 1.2,
        closure_s: 0.06,
    };
    let ma = Sounded {
        start_s: 1.3,
        release_s: 1.38,
        end_s: 1.6,
        closure_s: 0.0,
    };
    g.push_sounded(&syllable("ba1"), ba, style).expect("ba1");
    g.push_sounded(&syllable("ma1"), ma, style).expect("ma1");
    g.end_input();
    let mut frames = Vec::new();
    let trace = g.finish(&mut frames);
    let placed = visemes(&trace.segments);
    let labels: Vec<&str> = placed.iter().map(|(l, _)| l.as_str()).collect();
    // m shares b's viseme (both close the lips: the paper's bilabial class).
    assert_eq!(labels, ["b", "a", "b", "a"], "{placed:?}");
    // b in the middle of its closure (0.94..1.0), its final over all of the sound; m in
    // the middle of its murmur (1.3..1.38), its final over the rest (1.38..1.6).
    for ((_, t_c), want) in placed.iter().zip([0.97, 1.1, 1.34, 1.49]) {
        assert!(close(*t_c, want), "{placed:?}");
    }
    // The trace keeps where each syllable sounds, not where its closure starts.
    let spans: Vec<_> = trace
        .syllables
        .iter()
        .map(|s| (s.syllable.as_str(), s.start, s.end))
        .collect();
    assert_eq!(spans, [("ba1", 1.0, 1.2), ("ma1", 1.3, 1.6)]);
    // The stream lasts past the last sound: every frame up to 1.6 s is there.
    assert_eq!(frames.len() as u32, trace.frames);
    assert!(f64::from(trace.frames) / trace.fps > 1.6);
}

#[test]
fn a_sounded_syllable_without_closure_or_release_is_placed_as_a_timed_one() {
    let model = Model::default_model();
    let style = Style::default();
    let (start_s, end_s) = (0.5, 0.8);
    let mut sounded = Generator::new(&model, GenOptions::default()).expect("generator");
    // A release at the onset is too near it (under MIN_SOUNDED_INITIAL_S), so the initial
    // takes its share of the syllable, as push_timed gives it.
    let times = Sounded {
        start_s,
        release_s: start_s,
        end_s,
        closure_s: 0.0,
    };
    sounded
        .push_sounded(&syllable("ta1"), times, style)
        .expect("ta1");
    let mut timed = Generator::new(&model, GenOptions::default()).expect("generator");
    timed
        .push_timed(&syllable("ta1"), start_s, end_s, style)
        .expect("ta1");
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let (a, b) = (sounded.finish(&mut a), timed.finish(&mut b));
    let (a, b) = (visemes(&a.segments), visemes(&b.segments));
    assert_eq!(a.len(), b.len());
    for ((la, ta), (lb, tb)) in a.iter().zip(&b) {
        assert!(la == lb && close(*ta, *tb), "{a:?} {b:?}");
    }
}

#[test]
fn sounded_times_that_go_backwards_or_are_not_numbers_are_refused() {
    let model = Model::default_model();
    let style = Style::default();
    let ok = Sounded {
        start_s: 1.0,
        release_s: 1.05,
        end_s: 1.2,
        closure_s: 0.06,
    };
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    for bad in [
        Sounded {
            release_s: f64::NAN,
            ..ok
        },
        Sounded {
            closure_s: -0.01,
            ..ok
        },
        Sounded { end_s: 0.9, ..ok },
    ] {
        let err = g.push_sounded(&syllable("ba1"), bad, style);
        assert!(
            matches!(err, Err(GenError::Order { .. })),
            "{bad:?}: {err:?}"
        );
    }
    g.push_sounded(&syllable("ba1"), ok, style).expect("ba1");
    // The next closure may not reach back before 1.2 s: 1.25 - 0.06 = 1.19.
    let next = Sounded {
        start_s: 1.25,
        release_s: 1.3,
        end_s: 1.4,
        closure_s: 0.06,
    };
    match g.push_sounded(&syllable("da1"), next, style) {
        Err(GenError::Order {
            start_s, cursor_s, ..
        }) => {
            assert!(
                close(start_s, 1.19) && close(cursor_s, 1.2),
                "{start_s} {cursor_s}"
            );
        }
        other => panic!("{other:?}"),
    }
    // A closure that just fits is taken.
    let fits = Sounded {
        closure_s: 0.05,
        ..next
    };
    g.push_sounded(&syllable("da1"), fits, style).expect("da1");
    g.end_input();
    assert!(matches!(
        g.push_sounded(
            &syllable("ba1"),
            Sounded {
                start_s: 9.0,
                release_s: 9.0,
                end_s: 9.1,
                closure_s: 0.0
            },
            style
        ),
        Err(GenError::Ended)
    ));
}

#[test]
fn a_mark_with_its_own_time_is_kept_at_it_and_a_time_outside_a_stream_is_refused() {
    let model = Model::default_model();
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    let style = Style::default();
    // Before any syllable, and earlier than the duration model's lead: the first syllable
    // may still start at 0.1 s.
    g.push_mark("start", 0.05).expect("a mark at 0.05 s");
    let ba = Sounded {
        start_s: 0.1,
        release_s: 0.15,
        end_s: 0.4,
        closure_s: 0.0,
    };
    g.push_sounded(&syllable("ba1"), ba, style).expect("ba1");
    g.push_mark("after", 0.6)
        .expect("a mark in the silence after it");
    for bad in [f64::NAN, f64::INFINITY, -0.5, 1e9] {
        match g.push_mark("bad", bad) {
            Err(e @ GenError::MarkTime { .. }) => {
                assert!(e.to_string().starts_with("the mark `bad` at "), "{e}");
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    g.end_input();
    assert_eq!(g.push_mark("late", 1.0), Err(GenError::Ended));
    let trace = g.into_trace();
    let marks: Vec<(&str, f64)> = trace.marks.iter().map(|m| (m.name.as_str(), m.t)).collect();
    assert_eq!(marks, [("start", 0.05), ("after", 0.6)]);
    assert_eq!(trace.syllables[0].start, 0.1);
}

#[test]
fn a_mark_after_the_last_sound_is_still_in_the_stream() {
    let model = Model::default_model();
    let ba = Sounded {
        start_s: 0.1,
        release_s: 0.15,
        end_s: 0.4,
        closure_s: 0.0,
    };
    let run = |mark: Option<f64>| -> (Vec<Frame>, Vec<f64>) {
        let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
        g.push_sounded(&syllable("ba1"), ba, Style::default())
            .expect("ba1");
        if let Some(t) = mark {
            g.push_mark("end", t).expect("a mark after the tail");
        }
        let mut frames = Vec::new();
        g.end_input();
        g.poll(&mut frames);
        let trace = g.into_trace();
        assert_eq!(trace.frames as usize, frames.len());
        (frames, trace.marks.iter().map(|m| m.t).collect())
    };
    let (without, _) = run(None);
    // 0.4 s of tail after ba1: 0.8 s, 21 frames at 25 fps.
    assert_eq!(without.len(), 21);
    let (with, marks) = run(Some(3.0));
    assert_eq!(marks, [3.0]);
    // The stream lasts to the mark (frame 75 is at 3.0 s), and is the same up to where it
    // ended without it.
    assert_eq!(with.len(), 76);
    assert_eq!(with[..without.len()], without[..]);
}

fn text_units(text: &str) -> Vec<ssml::Unit> {
    ssml::parse(text, TextOptions::default())
        .expect("test text")
        .units
}

#[test]
fn committed_frames_are_final_and_later_text_starts_after_them() {
    let model = Model::default_model();
    let style = Style::default();
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    // Nothing to commit before frame 0.
    assert_eq!(g.commit_frames(0, 0.0, style).expect("commit"), None);
    for u in text_units("你好") {
        g.push(&u).expect("push");
    }
    let mut frames = Vec::new();
    g.poll(&mut frames);
    // Nothing is final yet (the next syllable could still
    // reach back into it). Commit the frames up to 5 past the text's end.
    let fps = GenOptions::default().fps;
    let n = (g.input_end_s() * fps).ceil() as u32 + 5;
    let (from, to) = g
        .commit_frames(n, 0.0, style)
        .expect("commit")
        .expect("a rest was added");
    // The rest lasts to the shortest lead after frame n: the silence's edge and a frame.
    assert!(
        close(to, f64::from(n) / fps + EDGE_SILENCE_S + 1.0 / fps),
        "{from} {to}"
    );
    assert!(from < to);
    assert!(g.input_end_s() >= to);
    g.poll(&mut frames);
    assert!(
        frames.len() as u32 >= n,
        "{} frames after commit({n})",
        frames.len()
    );
    // Committing what is final already changes nothing.
    assert_eq!(g.commit_frames(n, 0.0, style).expect("commit"), None);
    assert_eq!(g.input_end_s(), to);
    // Text pushed next starts after the rest.
    for u in text_units("再见") {
        g.push(&u).expect("push");
    }
    g.end_input();
    let trace = g.finish(&mut frames);
    let second = trace
        .syllables
        .iter()
        .find(|s| s.syllable.starts_with("zai"))
        .expect("zai4");
    assert!(second.start >= to, "{} < {to}", second.start);
    assert!(matches!(
        Generator::new(&model, GenOptions::default())
            .map(|mut g| {
                g.end_input();
                g.commit_frames(1, 0.0, style)
            })
            .expect("generator"),
        Err(GenError::Ended)
    ));
}

/// With a lead of at least the lookahead, committing is resting: the frames are those of
/// `rest_until` to the same time.
#[test]
fn a_commit_with_the_full_lookahead_gives_the_frames_of_a_rest() {
    let model = Model::default_model();
    let style = Style::default();
    let run = |commit: bool| -> Vec<Frame> {
        let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
        for u in text_units("今天天气很好") {
            g.push(&u).expect("push");
        }
        let mut frames = Vec::new();
        g.poll(&mut frames);
        let n = frames.len() as u32 + 3;
        let lead = g.lookahead_s() + 0.1;
        if commit {
            g.commit_frames(n, lead, style).expect("commit");
        } else {
            let fps = GenOptions::default().fps;
            g.rest_until(f64::from(n) / fps + lead, style)
                .expect("rest");
        }
        g.poll(&mut frames);
        for u in text_units("我们去公园吧") {
            g.push(&u).expect("push");
        }
        g.end_input();
        g.finish(&mut frames);
        frames
    };
    let (committed, rested) = (run(true), run(false));
    assert_eq!(committed.len(), rested.len());
    assert!(committed == rested, "the frames differ");
}

#[test]
fn a_sounded_syllable_past_the_longest_stream_is_refused_and_changes_nothing() {
    let model = Model::default_model();
    let style = Style::default();
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    // The stream may last MAX_DURATION_S, and a syllable needs a second of tail after it.
    let late = Sounded {
        start_s: MAX_DURATION_S - 0.9,
        release_s: MAX_DURATION_S - 0.85,
        end_s: MAX_DURATION_S - 0.5,
        closure_s: 0.0,
    };
    assert_eq!(
        g.push_sounded(&syllable("ba1"), late, style),
        Err(GenError::TooLong)
    );
    // A refused syllable is not in the stream, and the next one may start where it would.
    let ba = Sounded {
        start_s: 0.2,
        release_s: 0.25,
        end_s: 0.5,
        closure_s: 0.05,
    };
    g.push_sounded(&syllable("ba1"), ba, style).expect("ba1");
    let trace = g.into_trace();
    let spans: Vec<_> = trace
        .syllables
        .iter()
        .map(|s| (s.syllable.as_str(), s.start, s.end))
        .collect();
    assert_eq!(spans, [("ba1", 0.2, 0.5)]);
}

#[test]
fn commits_while_no_text_comes_chain_their_rests() {
    let model = Model::default_model();
    let style = Style::default();
    let fps = GenOptions::default().fps;
    let shortest = EDGE_SILENCE_S + 1.0 / fps;
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    for u in text_units("你好") {
        g.push(&u).expect("push");
    }
    // A second past the text's end, beyond its held last syllable.
    let n1 = (g.input_end_s() * fps).ceil() as u32 + 25;
    let (_, to1) = g
        .commit_frames(n1, 0.0, style)
        .expect("commit")
        .expect("a first rest");
    assert!(close(to1, f64::from(n1) / fps + shortest), "{to1}");
    // An earlier frame is final already: nothing to add.
    assert_eq!(g.commit_frames(n1 - 1, 0.0, style).expect("commit"), None);
    // The wall clock goes on with no text: the next rest starts where the first ended,
    // and a longer lead than the shortest is kept as given.
    let n2 = (to1 * fps).ceil() as u32 + 3;
    let (from2, to2) = g
        .commit_frames(n2, 0.5, style)
        .expect("commit")
        .expect("a second rest");
    assert!(close(from2, to1), "{from2} {to1}");
    assert!(close(to2, f64::from(n2) / fps + 0.5), "{to2}");
    let mut frames = Vec::new();
    g.poll(&mut frames);
    assert!(frames.len() as u32 >= n2, "{} < {n2}", frames.len());
}

#[test]
fn a_commit_past_the_longest_stream_is_refused() {
    let model = Model::default_model();
    let style = Style::default();
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    let fps = GenOptions::default().fps;
    // Frame n is at n / fps seconds; the rest would reach past MAX_DURATION_S.
    let n = (MAX_DURATION_S * fps) as u32;
    assert_eq!(g.commit_frames(n, 0.0, style), Err(GenError::TooLong));
    assert_eq!(
        g.commit_frames(10, MAX_DURATION_S, style),
        Err(GenError::TooLong)
    );
    // Nothing was committed: the generator still takes text from the start.
    for u in text_units("好") {
        g.push(&u).expect("push");
    }
    g.end_input();
    let trace = g.into_trace();
    assert!(trace.syllables[0].start < 1.0, "{:?}", trace.syllables);
}
