//! Any bytes through the text front end (decoding, SSML, reading): no panic, no hang;
//! whatever parses has positions inside the text, in order, and reads the same when the
//! text is given with a UTF-8 byte-order mark.
#![no_main]
use fap_blend::ssml::{self, TextOptions, Unit};
use fap_blend::text_encoding::{self, TextEncoding};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = text_encoding::decode(data, TextEncoding::Auto) else { return };
    for pinyin in [false, true] {
        let Ok(script) = ssml::parse(&text, TextOptions::pinyin(pinyin)) else { continue };
        let mut last = 0;
        for u in &script.units {
            let p = u.pos();
            assert!(p.line >= 1 && p.column >= 1);
            assert!(p.offset as usize <= text.len(), "{p:?} past the end");
            if !matches!(u, Unit::Pause { .. }) {
                assert!(p.offset >= last, "positions go backwards");
                last = p.offset;
            }
        }
        let with_bom = format!("\u{feff}{text}");
        let again = ssml::parse(&with_bom, TextOptions::pinyin(pinyin)).expect("a BOM changes nothing");
        assert_eq!(again.units.len(), script.units.len());
    }
});
