//! Dialect detection on the project's own fixtures, and the documented warnings.

use std::path::{Path, PathBuf};

use fap_format::FapId;
use fap_format::fap::{self, Dialect, Fap1, Fap2, ReadMode, ReadOptions, Severity};

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

fn load(rel: &str, dialect: Option<Dialect>) -> fap::Loaded {
    let bytes = std::fs::read(fixture(rel)).expect("fixture");
    fap::read_with(&bytes[..], ReadOptions::default().dialect(dialect))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn id(n: u8) -> FapId {
    FapId::new(n).expect("valid")
}

#[test]
fn detects_each_dialect() {
    let cases = [
        ("fap/xface_001.fap", Dialect::Xface, 10),
        ("fap/xface_002.fap", Dialect::Xface, 3),
        ("fap/xface_old_001.fap", Dialect::XfaceOld, 2),
        ("fap/greta_001.fap", Dialect::Greta, 2),
        ("fap/vreng_001.fap", Dialect::Vreng, 2),
    ];
    for (rel, dialect, frames) in cases {
        let loaded = load(rel, None);
        assert_eq!(loaded.dialect, dialect, "{rel}");
        assert_eq!(loaded.stream.frames.len(), frames, "{rel}");
        assert!(
            loaded
                .diagnostics
                .iter()
                .all(|d| d.severity == Severity::Warning),
            "{rel}: {:?}",
            loaded.diagnostics
        );
        // Naming the dialect gives the same result.
        assert_eq!(load(rel, Some(dialect)).stream, loaded.stream, "{rel}");
    }
}

#[test]
fn compound_high_level_fields() {
    let s = load("fap/xface_002.fap", None).stream;
    let Some(Fap1::Viseme(v)) = s.frames[0].viseme else {
        panic!("viseme")
    };
    assert_eq!((v.select1, v.select2, v.blend, v.def), (1, 10, 63, false));
    assert_eq!(s.frames[0].get(id(3)), Some(120.0));
    let Some(Fap2::Expression(e)) = s.frames[1].expression else {
        panic!("expression")
    };
    assert_eq!(
        (e.select1, e.intensity1, e.select2, e.intensity2),
        (1, 40, 6, 20)
    );
    let f2 = &s.frames[2];
    assert!(matches!(f2.viseme, Some(Fap1::Viseme(v)) if v.def));
    assert!(matches!(f2.expression, Some(Fap2::Expression(e)) if e.init_face && !e.def));
    assert_eq!(
        (f2.get(id(3)), f2.get(id(31)), f2.get(id(32))),
        (Some(200.0), Some(40.0), Some(40.0))
    );
}

#[test]
fn single_token_dialects_and_their_quirks() {
    let old = load("fap/xface_old_001.fap", None).stream;
    assert_eq!(old.frames[0].viseme, Some(Fap1::Single(1.0)));
    assert_eq!(old.frames[0].get(id(3)), Some(-154.8));
    assert_eq!(old.frames[1].comments, [" second pose"]);

    let greta = load("fap/greta_001.fap", None).stream;
    assert_eq!(greta.header.name, "AU Interpolation_0001.fap");
    assert_eq!(greta.frames[1].get(id(20)), Some(1024.0));

    let vreng = load("fap/vreng_001.fap", None).stream;
    assert_eq!(vreng.header.version, "2.0");
    assert_eq!(
        vreng.frames.iter().map(|f| f.number).collect::<Vec<_>>(),
        [1, 2]
    );
    assert_eq!(vreng.frames[0].get(id(23)), Some(-3000.0));
    // Read as Xface, the 1-based frame 2 is out of range, with a hint.
    let bytes = std::fs::read(fixture("fap/vreng_001.fap")).expect("fixture");
    let err = fap::read_with(
        &bytes[..],
        ReadOptions::default().dialect(Some(Dialect::Xface)),
    )
    .expect_err("1-based");
    assert_eq!(err.code(), "frame-out-of-range");
    assert!(err.to_string().contains("--dialect vreng"), "{err}");
}

#[test]
fn wrong_dialect_choices_are_errors_with_hints() {
    let greta = std::fs::read(fixture("fap/greta_001.fap")).expect("fixture");
    let err = fap::read_with(
        &greta[..],
        ReadOptions::default().dialect(Some(Dialect::Xface)),
    )
    .expect_err("spaces");
    assert_eq!(err.code(), "name-has-spaces");
    let old = std::fs::read(fixture("fap/xface_old_001.fap")).expect("fixture");
    let err = fap::read_with(
        &old[..],
        ReadOptions::default().dialect(Some(Dialect::Xface)),
    )
    .expect_err("single FAP1");
    assert_eq!(err.code(), "value-count");
    assert!(err.to_string().contains("--dialect xface-old"), "{err}");
    let new = std::fs::read(fixture("fap/xface_002.fap")).expect("fixture");
    let err = fap::read_with(
        &new[..],
        ReadOptions::default().dialect(Some(Dialect::XfaceOld)),
    )
    .expect_err("compound FAP1");
    assert!(err.to_string().contains("--dialect xface"), "{err}");
}

#[test]
fn warnings_are_reported_where_expected() {
    let dir = fixture("warn");
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("fixtures/warn")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    let mut checked = 0;
    for path in entries
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "fap"))
    {
        let expected =
            std::fs::read_to_string(path.with_extension("expected")).expect("expected file");
        let bytes = std::fs::read(path).expect("fixture");
        let loaded = fap::read_with(&bytes[..], ReadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let got: String = loaded
            .diagnostics
            .iter()
            .map(|d| format!("{}:{} {}\n", d.pos.line, d.pos.column, d.code))
            .collect();
        assert_eq!(got, expected, "{}", path.display());
        assert!(
            loaded
                .diagnostics
                .iter()
                .all(|d| d.severity == Severity::Warning)
        );
        checked += 1;
    }
    assert!(checked >= 8);
}

#[test]
fn lenient_mode_reports_every_bad_frame_and_keeps_the_good_ones() {
    let mask = |n: usize| -> String {
        (1..=68)
            .map(|i| if i == n { "1" } else { "0" })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let text = format!(
        "2.1 clip 25 4\n{m}\n0 10\n{m}\n1 abc\n{m}\n2 30 40\n{m}\n3 nan\n",
        m = mask(3)
    );
    let loaded = fap::read_with(
        text.as_bytes(),
        ReadOptions::default().mode(ReadMode::Lenient),
    )
    .expect("no fatal error");
    let codes: Vec<_> = loaded
        .diagnostics
        .iter()
        .map(|d| (d.pos.line, d.code))
        .collect();
    assert_eq!(
        codes,
        [
            (5, "bad-value"),
            (7, "value-count"),
            (9, "non-finite-value")
        ]
    );
    assert_eq!(loaded.stream.frames.len(), 1);
    assert_eq!(loaded.stream.frames[0].get(id(3)), Some(10.0));
    // Strict mode stops at the first.
    let err = fap::read(text.as_bytes()).expect_err("invalid");
    assert_eq!(
        (err.pos().map(|p| p.line), err.code()),
        (Some(5), "bad-value")
    );
}

#[test]
fn streaming_reader_does_not_trust_the_declared_count() {
    // The header declares ten million frames; reading allocates for what is there.
    let text = "2.1 clip 25 10000000\n".to_owned() + &"0 ".repeat(67) + "1\n0 5\n";
    let mut reader = fap::Reader::new(text.as_bytes()).expect("header");
    assert_eq!(reader.header().declared_frames, 10_000_000);
    let frames: Vec<_> = reader
        .by_ref()
        .collect::<Result<_, _>>()
        .expect("valid frames");
    assert_eq!(frames.len(), 1);
    assert_eq!(reader.diagnostics()[0].code, "fewer-frames");
}
