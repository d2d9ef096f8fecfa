//! Shared harness for the fuzz targets: tight limits, and checks that hold for every input.

use fap_format::fap::{self, Limits, ReadMode, ReadOptions, Severity};

/// Limits small enough that the fuzzer explores structure, not size.
pub fn limits() -> Limits {
    Limits::default().max_line_len(4096).max_frames(10_000).max_comments(64)
}

/// Reads `data` in every mode and dialect; checks the invariants that must hold whatever the
/// input: no panic, strict and lenient agree on validity, and whatever is read writes and
/// reads back unchanged.
pub fn read_everything(data: &[u8]) {
    for dialect in [None, Some(fap::Dialect::Xface), Some(fap::Dialect::XfaceOld), Some(fap::Dialect::Greta), Some(fap::Dialect::Vreng)] {
        let opts = ReadOptions::default().dialect(dialect).limits(limits());
        let strict = fap::read_with(data, opts);
        let lenient = fap::read_with(data, opts.mode(ReadMode::Lenient));
        match (&strict, &lenient) {
            (Ok(s), Ok(l)) => {
                assert!(!l.has_errors(), "strict accepted what lenient rejects");
                assert_eq!(s.stream, l.stream);
                rewrite(&s.stream, s.dialect);
            }
            (Err(_), Ok(l)) => assert!(l.has_errors() || l.diagnostics.iter().any(|d| d.severity == Severity::Error)),
            (Ok(_), Err(e)) => panic!("lenient failed where strict did not: {e}"),
            (Err(_), Err(_)) => {}
        }
    }
}

/// Writes `stream` exactly in `dialect` and checks it reads back the same.
pub fn rewrite(stream: &fap::Stream, dialect: fap::Dialect) {
    let opts = fap::WriteOptions::default().dialect(dialect).values(fap::ValueFormat::Shortest).comments(true);
    let Ok(bytes) = fap::write(Vec::new(), stream, &opts) else {
        // Streams the dialect cannot write (e.g. gaps are fine, but comments with a CR are
        // not) are refused with an error, never written wrongly.
        return;
    };
    let again = fap::read_with(&bytes[..], ReadOptions::default().dialect(Some(dialect)).limits(Limits::default()))
        .unwrap_or_else(|e| panic!("our own output does not read back: {e}\n{}", String::from_utf8_lossy(&bytes)));
    assert_eq!(again.stream, *stream);
}
