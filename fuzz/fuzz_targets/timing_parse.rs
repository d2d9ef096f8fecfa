//! Any text through the two timing readers (TSV and Crystal TTVS): no panic; a refusal names
//! a line inside the text; what is accepted is in order, and TSV written back from it reads
//! back as the same syllables and times.
#![no_main]
use fap_blend::timing;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let lines = text.split('\n').count() as u32;
    for parsed in [timing::parse_tsv(&text), timing::parse_crystal(&text)] {
        match parsed {
            Err(e) => assert!(e.line >= 1 && e.line <= lines && e.column >= 1, "{e:?}"),
            Ok(syllables) => {
                for pair in syllables.windows(2) {
                    assert!(pair[0].end_s <= pair[1].start_s + 1e-9);
                }
                let tsv: String = syllables
                    .iter()
                    .map(|s| format!("{:?}\t{:?}\t{}\n", s.start_s, s.end_s, s.syllable))
                    .collect();
                let back = timing::parse_tsv(&tsv).expect("our own TSV reads back");
                assert_eq!(back.len(), syllables.len());
                for (a, b) in syllables.iter().zip(&back) {
                    assert_eq!((a.start_s, a.end_s), (b.start_s, b.end_s));
                    assert_eq!(a.syllable, b.syllable);
                }
            }
        }
    }
});
