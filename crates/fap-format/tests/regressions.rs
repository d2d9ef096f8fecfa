//! Bugs found by fuzzing, each replayed as a plain test.

use fap_format::fap::{self, Frame, Header, Stream, WriteOptions};

/// fuzz target `fap_roundtrip`, crash-897d4ef1: the writer accepted a header name with
/// control characters (a NUL) that the reader then rejects as binary input, so our own
/// output did not read back.
#[test]
fn writer_refuses_what_the_reader_rejects() {
    for name in ["\0\u{1}", "a\u{b}b", "tab\tinside", "del\u{7f}"] {
        let s = Stream {
            header: Header::new(name, 25.0, 0),
            frames: vec![],
            trailing_comments: vec![],
        };
        let err = fap::write(Vec::new(), &s, &WriteOptions::default()).expect_err(name);
        assert_eq!(err.code(), "usage", "{name:?}");
    }
    for version in ["2.1e0", "inf", "v2", ""] {
        let mut s = Stream {
            header: Header::new("n", 25.0, 0),
            frames: vec![],
            trailing_comments: vec![],
        };
        s.header.version = version.to_owned();
        assert!(
            fap::write(Vec::new(), &s, &WriteOptions::default()).is_err(),
            "{version:?}"
        );
    }
    let mut s = Stream {
        header: Header::new("n", 25.0, 1),
        frames: vec![Frame::new(0)],
        trailing_comments: vec![],
    };
    s.frames[0].comments = vec!["nul\0here".to_owned()];
    assert!(fap::write(Vec::new(), &s, &WriteOptions::default().comments(true)).is_err());
}

/// A NUL in a comment after the header is binary input, as it is before the header.
#[test]
fn nul_bytes_in_comments_are_rejected_everywhere() {
    let mask = "0 ".repeat(67) + "0";
    let text = format!("2.1 n 25 1\n#a\0b\n{mask}\n0\n");
    let err = fap::read(text.as_bytes()).expect_err("NUL");
    assert_eq!(
        (err.code(), err.pos().map(|p| (p.line, p.column))),
        ("not-text", Some((2, 3)))
    );
}
