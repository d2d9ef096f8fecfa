//! Any text through the .fdp reader: no panic; unedited output is the input; validation
//! runs; the canonical form of whatever parses parses again to the same canonical form.
#![no_main]
use fap_format::fdp::{self, Document, FdpLimits};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut limits = FdpLimits::default();
    limits.max_bytes = 1 << 16;
    limits.max_elements = 10_000;
    limits.max_indices = 100_000;
    let Ok(doc) = Document::parse_with(text, limits) else { return };
    assert_eq!(doc.to_string(), text);
    let _ = fdp::validate(&doc);
    let canonical = fdp::write_canonical(doc.fdp());
    let again = Document::parse(&canonical).unwrap_or_else(|e| panic!("canonical output does not parse: {e}\n{canonical}"));
    assert_eq!(fdp::write_canonical(again.fdp()), canonical);
});
