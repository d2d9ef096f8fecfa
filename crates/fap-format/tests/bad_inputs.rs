//! The malformed-input corpus: every `fixtures/bad/*_err.fap` must fail, in strict mode,
//! with the position and code written in its `.expected` file (`line:column code`), and
//! never panic. In lenient mode it must fail the same way or report that error among its
//! diagnostics.

use std::path::Path;

use fap_format::fap::{self, ReadMode, ReadOptions, Severity};

#[test]
fn every_bad_fixture_fails_where_expected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad");
    let mut checked = 0;
    let mut mismatches = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("fixtures/bad")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.extension().is_none_or(|e| e != "fap") {
            continue;
        }
        let expected_path = path.with_extension("expected");
        let expected = std::fs::read_to_string(&expected_path)
            .unwrap_or_else(|_| panic!("{} is missing", expected_path.display()));
        let expected = expected.trim();
        let bytes = std::fs::read(&path).expect("fixture");

        let err = match fap::read(&bytes[..]) {
            Ok(_) => panic!("{} was accepted", path.display()),
            Err(e) => e,
        };
        let pos = err.pos().expect("format and limit errors have a position");
        let got = format!("{}:{} {}", pos.line, pos.column, err.code());
        if got != expected {
            mismatches.push(format!(
                "{}: expected {expected}, got {got}: {err}",
                path.display()
            ));
            continue;
        }

        match fap::read_with(&bytes[..], ReadOptions::default().mode(ReadMode::Lenient)) {
            Err(e) => assert_eq!(e.code(), err.code(), "{}", path.display()),
            Ok(loaded) => {
                let first = loaded
                    .diagnostics
                    .iter()
                    .find(|d| d.severity == Severity::Error);
                let first = first
                    .unwrap_or_else(|| panic!("{}: lenient mode found no error", path.display()));
                assert_eq!(
                    format!("{}:{} {}", first.pos.line, first.pos.column, first.code),
                    expected,
                    "{}",
                    path.display()
                );
            }
        }
        checked += 1;
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n"));
    assert!(checked >= 30, "only {checked} bad fixtures");
}

/// Every `fixtures/bad/*_err.fdp` fails to parse, or parses and fails validation, with the
/// position and code in its `.expected` file.
#[test]
fn every_bad_fdp_fixture_fails_where_expected() {
    use fap_format::fdp;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/bad");
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("fixtures/bad")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    let mut checked = 0;
    let mut mismatches = Vec::new();
    for path in entries
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "fdp"))
    {
        let expected =
            std::fs::read_to_string(path.with_extension("expected")).expect("expected file");
        let got = match fdp::Document::open(path) {
            Err(e) => {
                let p = e.pos().expect("a position");
                format!("{}:{} {}", p.line, p.column, e.code())
            }
            Ok(doc) => match fdp::validate(&doc)
                .into_iter()
                .find(|d| d.severity == Severity::Error)
            {
                Some(d) => format!("{}:{} {}", d.pos.line, d.pos.column, d.code),
                None => "accepted".to_owned(),
            },
        };
        if got != expected.trim() {
            mismatches.push(format!(
                "{}: expected {}, got {got}",
                path.display(),
                expected.trim()
            ));
        }
        checked += 1;
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n"));
    assert!(checked >= 20, "only {checked} bad .fdp fixtures");
}
