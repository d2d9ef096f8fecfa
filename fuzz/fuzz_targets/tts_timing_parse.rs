//! Any text through the TTS-service timing readers (ElevenLabs, Azure, edge-tts, SRT,
//! WebVTT) and their detection: no panic; a refusal names a line inside the text; what is
//! accepted is in order, and TSV written back from it reads back as the same syllables.
#![no_main]
use fap_blend::timing;
use fap_blend::tts_timing::{self, ServiceFormat};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let lines = text.split('\n').count() as u32;
    let in_text = |e: &timing::TimingError| {
        assert!(e.line >= 1 && e.line <= lines && e.column >= 1, "{e:?}");
    };
    if let Err(e) = tts_timing::detect(&text) {
        in_text(&e);
    }
    for format in [
        ServiceFormat::ElevenLabs,
        ServiceFormat::Azure,
        ServiceFormat::EdgeTts,
        ServiceFormat::Srt,
        ServiceFormat::WebVtt,
    ] {
        match tts_timing::parse(&text, format) {
            Err(e) => in_text(&e),
            Ok(syllables) => {
                for s in &syllables {
                    assert!(s.start_s <= s.end_s, "{s:?}");
                }
                for pair in syllables.windows(2) {
                    assert!(pair[0].end_s <= pair[1].start_s, "{pair:?}");
                }
                let tsv: String = syllables
                    .iter()
                    .map(|s| format!("{:?}\t{:?}\t{}\n", s.start_s, s.end_s, s.syllable))
                    .collect();
                let back = timing::parse_tsv(&tsv).expect("our own TSV reads back");
                assert_eq!(back.len(), syllables.len());
                for (a, b) in syllables.iter().zip(&back) {
                    assert_eq!(a.syllable, b.syllable);
                }
            }
        }
    }
});
