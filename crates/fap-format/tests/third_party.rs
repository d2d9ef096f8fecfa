//! Compatibility with files written by other tools, read from `../shared/third_party/`.
//! Each test prints a note and passes when that folder is absent (a user's clone), and
//! fails under CI (`CI=true`).

use std::path::{Path, PathBuf};

use fap_format::FapId;
use fap_format::fap::{self, Dialect, ReadMode, ReadOptions, Severity, WriteOptions};

#[path = "../../../tests/support/third_party.rs"]
mod shared;
use shared::third_party;

fn fap_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("readable folder") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "fap") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

const XFACE_SAMPLES: [(&str, usize); 8] = [
    ("anger", 108),
    ("beg", 107),
    ("disgust", 107),
    ("fear", 107),
    ("happy-for", 107),
    ("hate", 107),
    ("joy", 108),
    ("pride", 107),
];

#[test]
fn xface_samples_round_trip_byte_for_byte() {
    let Some(dir) = third_party("") else { return };
    for (name, frames) in XFACE_SAMPLES {
        let path = dir.join(format!("xface/faps/{name}.fap"));
        let bytes = std::fs::read(&path).expect("sample present");
        let loaded = fap::read_with(&bytes[..], ReadOptions::default()).expect("valid sample");
        assert_eq!(loaded.dialect, Dialect::Xface, "{name}");
        assert!(
            loaded.diagnostics.is_empty(),
            "{name}: {:?}",
            loaded.diagnostics
        );
        assert_eq!(loaded.stream.frames.len(), frames, "{name}");
        assert_eq!(
            loaded.stream.header.name,
            r"C:\Users\balci\Work\FACE\exml2fap\files\TempFile"
        );
        let out =
            fap::write(Vec::new(), &loaded.stream, &WriteOptions::xface_exact()).expect("writes");
        assert!(
            out == bytes,
            "{name}: xface-exact output differs from the sample"
        );
    }
}

#[test]
fn xface_sample_values_match_the_documented_facts() {
    let Some(dir) = third_party("") else { return };
    let jaw = FapId::OPEN_JAW;
    let lip = FapId::LOWER_T_MIDLIP;
    let stream = fap::Stream::open(dir.join("xface/faps/anger.fap")).expect("valid");
    // Frame 0 of every sample is the "10" lip pose: FAPs 4, 5, 8-11, 51, 52, 55-58 = 10.
    let f0 = &stream.frames[0];
    for n in [4u8, 5, 8, 9, 10, 11, 51, 52, 55, 56, 57, 58] {
        assert_eq!(f0.get(FapId::new(n).expect("valid")), Some(10.0), "FAP {n}");
    }
    assert_eq!(f0.get(jaw), Some(0.0));
    // FAP 3 stays within the documented range -7..713 across the file.
    let max_jaw = stream
        .frames
        .iter()
        .filter_map(|f| f.get(jaw))
        .fold(f32::MIN, f32::max);
    assert!((0.0..=713.0).contains(&max_jaw), "{max_jaw}");
    assert!(
        stream
            .frames
            .iter()
            .all(|f| f.viseme.is_none() && f.expression.is_none())
    );
    assert!(stream.frames.iter().any(|f| f.get(lip) != Some(10.0)));
}

#[test]
fn every_third_party_fap_converts_to_json_and_back_losslessly() {
    let Some(dir) = third_party("") else { return };
    let files = fap_files(&dir);
    assert!(
        files.len() >= 12,
        "expected the 8 Xface and 4 Crystal files, found {}",
        files.len()
    );
    for path in files {
        let loaded = fap::read_with(
            std::io::BufReader::new(std::fs::File::open(&path).expect("open")),
            ReadOptions::default().mode(ReadMode::Lenient),
        )
        .expect("readable");
        let errors: Vec<_> = loaded
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .collect();
        assert!(errors.is_empty(), "{}: {errors:?}", path.display());
        let stream = loaded.stream;
        assert!(!stream.frames.is_empty(), "{}", path.display());
        let json = fap::json::to_writer(Vec::new(), &stream).expect("in memory");
        let back = fap::json::from_reader(&json[..]).expect("reads its own JSON");
        assert_eq!(back, stream, "{}: JSON round trip", path.display());
        let opts = WriteOptions::default()
            .values(fap::ValueFormat::Shortest)
            .comments(true);
        let text = fap::write(Vec::new(), &stream, &opts).expect("writes");
        let again = fap::read_with(&text[..], ReadOptions::default().mode(ReadMode::Lenient))
            .expect("reads");
        assert_eq!(again.stream, stream, "{}: .fap round trip", path.display());
    }
}

#[test]
fn crystal_files_keep_floats_and_comment_separators() {
    let Some(dir) = third_party("") else { return };
    let path = dir.join("crystal-ttvs/Expression/7_basic_emotion.fap");
    let loaded = fap::read_with(
        std::io::BufReader::new(std::fs::File::open(path).expect("open")),
        ReadOptions::default(),
    )
    .expect("valid");
    let stream = loaded.stream;
    assert_eq!(stream.frames.len(), 7);
    let names: Vec<&str> = stream.frames.iter().map(|f| f.comments[0].trim()).collect();
    assert_eq!(names[0], "anger");
    assert_eq!(names.len(), 7);
    assert_eq!(stream.frames[0].get(FapId::LOWER_T_MIDLIP), Some(-154.8));
    // Xface 1.0 rejects `#` lines between blocks: each one is reported as a warning.
    let warnings = loaded
        .diagnostics
        .iter()
        .filter(|d| d.code == "comment-not-at-top")
        .count();
    assert_eq!(warnings, 7, "{:?}", loaded.diagnostics);
}
