//! The Crystal TTVS demo timing file from `../shared/third_party/` (skipped, with a note,
//! when absent): its syllables parse, and every viseme event falls on its syllable's span.

use std::path::Path;

use fap_blend::timing::{parse_crystal, viseme_events};

#[test]
fn the_crystal_demo_timing_places_every_viseme_inside_its_syllable() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/third_party/crystal-ttvs/Demo/demoPutonghua.txt");
    let Ok(text) = std::fs::read_to_string(&path) else {
        eprintln!("note: {} is absent; skipping", path.display());
        return;
    };
    let syllables = parse_crystal(&text).expect("valid timing file");
    let spelled: Vec<String> = syllables.iter().map(|s| s.syllable.to_string()).collect();
    assert_eq!(
        spelled,
        [
            "zhei4", "ge4", "shi1", "ge1", "shi4", "yi1", "ge4", "ce4", "shi4"
        ]
    );
    let end = syllables.last().map(|s| s.end_s).unwrap_or(0.0);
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
