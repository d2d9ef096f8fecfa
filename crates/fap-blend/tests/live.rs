//! The live session: fragments in, frames out, with and without real time.

use std::time::Duration;

use fap_blend::generate::{self, GenOptions, Generator, SegmentKind};
use fap_blend::live::{self, Event, LiveOptions};
use fap_blend::model::Model;
use fap_blend::ssml::{self, PauseKind, Style, TextOptions, Unit};
use fap_format::Pos;
use fap_format::fap::Frame;

fn frames(events: &[Event]) -> Vec<Frame> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Frame(f) => Some(f.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn fragments_without_real_time_give_the_batch_frames() {
    let text = "<speak>\n<expression type=\"joy\">\n今天天气很好，\n我们去公园吧。\n</expression>\n\
                <s>好的</s>\n</speak>\n";
    let (tx, rx) = live::spawn(Model::default_model(), LiveOptions::default()).expect("spawn");
    for line in text.split_inclusive('\n') {
        tx.send(line.to_owned()).expect("send");
    }
    drop(tx);
    let events: Vec<Event> = rx.collect();
    let script = ssml::parse(text, TextOptions::default()).expect("text");
    let batch =
        generate::generate(&script, Model::builtin(), GenOptions::default()).expect("batch");
    assert_eq!(frames(&events), batch.stream.frames);
}

#[test]
fn a_bad_fragment_is_rejected_and_the_rest_goes_on() {
    let (tx, rx) = live::spawn(Model::default_model(), LiveOptions::default()).expect("spawn");
    tx.send("你好。\n".into()).expect("send");
    tx.send("<break time=\"x\"/>\n".into()).expect("send");
    tx.send("<expression type=\"joy\">再见。\n".into())
        .expect("send");
    drop(tx);
    let events: Vec<Event> = rx.collect();
    let rejected: Vec<String> = events
        .iter()
        .filter_map(|e| match e {
            Event::Rejected(e) => Some(e.to_string()),
            _ => None,
        })
        .collect();
    assert_eq!(rejected.len(), 1, "{rejected:?}");
    assert!(rejected[0].starts_with("2:1: break time"), "{rejected:?}");
    // The element never closed was said: it is not a rejected fragment.
    let unclosed: Vec<String> = events
        .iter()
        .filter_map(|e| match e {
            Event::Unclosed(e) => Some(e.to_string()),
            _ => None,
        })
        .collect();
    assert_eq!(unclosed.len(), 1, "{unclosed:?}");
    assert!(unclosed[0].contains("never closed"), "{unclosed:?}");
    assert!(frames(&events).len() > 30);
}

/// Runs `fragments` in real time with `gap` between them; returns the events.
fn realtime(fragments: &[&str], gap: Duration, lead_s: f64) -> Vec<Event> {
    let opts = LiveOptions::default()
        .generation(GenOptions::default().fps(50.0))
        .realtime(true)
        .lead_s(lead_s)
        .events(true);
    let start = std::time::Instant::now();
    let (tx, rx) = live::spawn(Model::default_model(), opts).expect("spawn");
    // The sender hears of each viseme placed and each frame sent, so that the gap after a
    // fragment runs from when its last viseme has been shown, not from when it was sent:
    // on a loaded machine the generator's thread may start or take a fragment late, and a
    // gap timed from the send (or from the first viseme) then shrank the pause between the
    // fragments to nothing.
    enum Heard {
        Viseme(f64),
        Frame(f64),
    }
    let (heard_tx, heard) = std::sync::mpsc::channel::<Heard>();
    let worker = std::thread::spawn(move || {
        rx.map(|e| {
            // The sender may be gone (after the last fragment): nothing to tell.
            match &e {
                Event::Viseme { t_off, .. } => {
                    let _ = heard_tx.send(Heard::Viseme(*t_off));
                }
                Event::Frame(f) => {
                    let _ = heard_tx.send(Heard::Frame(f64::from(f.number) / 50.0));
                }
                _ => {}
            }
            (e, start.elapsed().as_secs_f64())
        })
        .collect::<Vec<_>>()
    });
    let next = || {
        heard
            .recv_timeout(Duration::from_secs(30))
            .expect("the generator goes on")
    };
    for f in fragments {
        tx.send((*f).to_owned()).expect("send");
        let (mut visemes, mut last) = (0, 0.0f64);
        let mut shown = 0.0f64;
        while visemes < viseme_count(f) || shown < last {
            match next() {
                Heard::Viseme(t) => {
                    visemes += 1;
                    last = last.max(t);
                }
                Heard::Frame(t) => shown = t,
            }
        }
        std::thread::sleep(gap);
    }
    drop(tx);
    let timed = worker.join().expect("events");
    // Paced: frame n comes at n / fps, not before.
    for (e, at) in &timed {
        if let Event::Frame(f) = e {
            let due = f64::from(f.number) / 50.0;
            assert!(
                *at >= due - 0.005,
                "frame {} at {at:.3} s, due {due:.3} s",
                f.number
            );
        }
    }
    timed.into_iter().map(|(e, _)| e).collect()
}

/// How many visemes a fragment places.
fn viseme_count(fragment: &str) -> usize {
    let model = Model::default_model();
    let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
    for u in ssml::parse(fragment, TextOptions::default())
        .expect("text")
        .units
    {
        g.push(&u).expect("push");
    }
    g.end_input();
    (0..g.segment_count())
        .filter(|&k| g.segment(k).is_some_and(|s| s.kind == SegmentKind::Viseme))
        .count()
}

/// The batch frames of the fragments with each reported rest as a pause, and the onset
/// time of every fragment after the first (frames shown before it came may miss its
/// anticipation).
fn batch_with_rests(fragments: &[&str], events: &[Event]) -> (Vec<Frame>, Vec<f64>) {
    let model = Model::default_model();
    let mut g = Generator::new(&model, GenOptions::default().fps(50.0)).expect("generator");
    let counts: Vec<usize> = fragments.iter().map(|f| viseme_count(f)).collect();
    // Viseme events seen, the next fragment, and how many visemes start it.
    let (mut seen, mut next, mut starts_at) = (0usize, 0usize, 0usize);
    let mut onsets = Vec::new();
    for e in events {
        match e {
            Event::Rest { from_s, to_s } => {
                g.push(&Unit::Pause {
                    seconds: to_s - from_s,
                    kind: PauseKind::Break,
                    pos: Pos::default(),
                    style: Style::default(),
                })
                .expect("pause");
            }
            Event::Viseme { t_on, .. } => {
                if seen == starts_at && next < fragments.len() {
                    let units = ssml::parse(fragments[next], TextOptions::default())
                        .expect("text")
                        .units;
                    for u in units {
                        g.push(&u).expect("push");
                    }
                    if next > 0 {
                        onsets.push(*t_on);
                    }
                    starts_at += counts[next];
                    next += 1;
                }
                seen += 1;
            }
            _ => {}
        }
    }
    assert_eq!(next, fragments.len(), "every fragment placed");
    let mut out = Vec::new();
    g.finish(&mut out);
    (out, onsets)
}

#[test]
fn real_time_rests_are_pauses_and_frames_come_paced() {
    let fragments = ["今天天气很好。\n", "我们去公园吧。\n"];
    let lookahead = Generator::new(Model::builtin(), GenOptions::default())
        .expect("generator")
        .lookahead_s();
    // A lead of the whole lookahead cuts nothing: exactly the batch frames.
    let events = realtime(&fragments, Duration::from_millis(1500), lookahead);
    let rests = events
        .iter()
        .filter(|e| matches!(e, Event::Rest { .. }))
        .count();
    assert!(rests >= 1, "the gap is a rest");
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::Rest { from_s, .. } if *from_s > 1.0)),
        "a rest between the fragments: {events:?}"
    );
    let (batch, _) = batch_with_rests(&fragments, &events);
    assert_eq!(frames(&events), batch);

    // The default lead: the same frames except in the lookahead before each later
    // fragment's onset, where its anticipation is cut if the frames were out already.
    let events = realtime(
        &fragments,
        Duration::from_millis(1500),
        live::DEFAULT_LEAD_S,
    );
    let got = frames(&events);
    let (batch, onsets) = batch_with_rests(&fragments, &events);
    assert_eq!(got.len(), batch.len());
    let near_onset = |t: f64| onsets.iter().any(|&o| t > o - lookahead - 0.2 && t < o);
    let mut differing = 0;
    for (a, b) in got.iter().zip(&batch) {
        let t = f64::from(a.number) / 50.0;
        if a != b {
            assert!(
                near_onset(t),
                "frame {} at {t} s differs, onsets {onsets:?}",
                a.number
            );
            differing += 1;
        }
    }
    assert!(
        differing < got.len() / 4,
        "{differing} of {} differ",
        got.len()
    );
}
