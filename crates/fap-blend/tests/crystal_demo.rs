//! The Crystal TTVS demo timing file from `../shared/third_party/` (skipped, with a note,
//! when absent; a failure under CI, `CI=true`): its syllables parse, and every viseme
//! event falls on its syllable's span.

use fap_blend::timing::{parse_crystal, viseme_events};

#[path = "../../../tests/support/third_party.rs"]
mod shared;

/// The demo timing file's text, or `None` (with a note) when ../shared is absent.
fn demo_timing() -> Option<String> {
    let path = shared::third_party("crystal-ttvs/Demo/demoPutonghua.txt")?;
    Some(std::fs::read_to_string(&path).expect("the demo timing file reads"))
}

#[test]
fn the_crystal_demo_timing_places_every_viseme_inside_its_syllable() {
    let Some(text) = demo_timing() else { return };
    let syllables = parse_crystal(&text).expect("valid timing file");
    let spelled: Vec<String> = syllables.iter().map(|s| s.syllable.to_string()).collect();
    assert_eq!(
        spelled,
        [
            "zhei4", "ge4", "shi1", "ge1", "shi4", "yi1", "ge4", "ce4", "shi4"
        ]
    );
    let end = syllables.last().map(|s| s.end_s).unwrap_or(0.0);
    // The file's columns 2 and 3 (pause before, duration): eight pauses of 0.3 s before
    // syllables 2-9 (2.4 s) and the nine durations, 0.291 + 0.232 + 0.391 + 0.328 + 0.347
    // + 0.311 + 0.232 + 0.313 + 0.347 = 2.792 s: 5.192 s.
    assert!(
        (end - 5.192).abs() < 1e-9,
        "{end}: pauses and durations add up"
    );
    let events = viseme_events(&syllables);
    for e in &events {
        if let Some(k) = e.syllable {
            assert!(
                e.t_c > syllables[k].start_s && e.t_c < syllables[k].end_s,
                "{e:?}"
            );
        }
    }
    // Every 0.3 s pause gets a silence of its own, plus the two outer silences.
    assert_eq!(
        events.iter().filter(|e| e.syllable.is_none()).count(),
        8 + 2
    );
}

#[test]
fn the_crystal_demo_timing_drives_a_stream_whose_targets_fall_on_it() {
    use fap_blend::generate::{GenOptions, SegmentKind, generate_timed};
    use fap_blend::model::Model;
    use fap_blend::ssml::Style;
    let Some(text) = demo_timing() else { return };
    let syllables = parse_crystal(&text).expect("valid timing file");
    let model = Model::default_model();
    let out = generate_timed(
        &syllables,
        &|_| Style::default(),
        &model,
        GenOptions::default(),
    )
    .expect("generates");
    let visemes: Vec<_> = out
        .trace
        .segments
        .iter()
        .filter(|s| s.kind == SegmentKind::Viseme)
        .collect();
    // Each syllable's visemes, in order, sit inside its span from the file.
    let mut k = 0;
    for s in &syllables {
        let name = s.syllable.to_string();
        let mine: Vec<_> = visemes[k..]
            .iter()
            .take_while(|v| v.syllable.as_deref() == Some(name.as_str()))
            .collect();
        assert!(!mine.is_empty(), "{name}");
        for v in &mine {
            assert!(v.t_c > s.start_s && v.t_c < s.end_s, "{name}: {}", v.t_c);
        }
        k += mine.len();
    }
    assert_eq!(k, visemes.len());
    // The stream covers the file's 5.192 s and a short tail.
    let dur = out.stream.frames.len() as f64 / 25.0;
    assert!((5.2..6.0).contains(&dur), "{dur}");
}
