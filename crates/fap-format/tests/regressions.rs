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

/// fuzz target `fap_roundtrip`, crash-055c4f7b (found by the CI smoke run on a fresh
/// corpus): the writer wrote a 259-byte header name that the reader refuses (limit 254).
#[test]
fn writer_refuses_names_longer_than_readers_take() {
    let long = "/".repeat(259);
    let s = Stream {
        header: Header::new(long, 25.0, 0),
        frames: vec![],
        trailing_comments: vec![],
    };
    let err = fap::write(Vec::new(), &s, &WriteOptions::default()).expect_err("too long");
    assert_eq!(err.code(), "usage");
    let ok = Stream {
        header: Header::new("n".repeat(254), 25.0, 0),
        frames: vec![],
        trailing_comments: vec![],
    };
    let bytes = fap::write(Vec::new(), &ok, &WriteOptions::default()).expect("254 bytes is fine");
    assert_eq!(fap::read(&bytes[..]).expect("reads back"), ok);
}

/// The writer refuses every other input limit the reader enforces, for the same reason.
#[test]
fn writer_refuses_counts_the_reader_would_refuse() {
    let s = Stream {
        header: Header::new("n", 25.0, 10_000_001),
        frames: vec![],
        trailing_comments: vec![],
    };
    assert!(fap::write(Vec::new(), &s, &WriteOptions::default()).is_err());
    let mut s = Stream {
        header: Header::new("n", 25.0, 1),
        frames: vec![Frame::new(0)],
        trailing_comments: vec![],
    };
    s.frames[0].comments = vec![String::new(); 10_001];
    assert!(fap::write(Vec::new(), &s, &WriteOptions::default().comments(true)).is_err());
    assert!(
        fap::write(Vec::new(), &s, &WriteOptions::default()).is_ok(),
        "comments are not written by default"
    );
}

/// Review: `fdp::Document::open` read the whole file before checking `max_bytes`.
#[test]
fn fdp_files_over_the_limit_are_refused_without_reading_them_whole() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("big.fdp");
    std::fs::write(&path, format!("<xfdp>{}</xfdp>", " ".repeat(2000))).expect("write");
    let mut limits = fap_format::fdp::FdpLimits::default();
    limits.max_bytes = 1000;
    let err = fap_format::fdp::Document::open_with(&path, limits).expect_err("over the limit");
    assert_eq!(err.code(), "limit");
}
