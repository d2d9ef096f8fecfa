//! The one way every test suite of the workspace reaches the files other tools wrote.
//!
//! Those files live in `../shared/third_party/` beside the clone and are never committed.
//! Each crate's tests include this file by path
//! (`#[path = "../../../tests/support/third_party.rs"] mod third_party;`), and so does the
//! command-line suite; every crate sits at `crates/NAME`, so the folder is found from
//! `CARGO_MANIFEST_DIR` the same way in each.

use std::path::{Path, PathBuf};

/// `rel` inside `../shared/third_party/` (the folder itself when `rel` is empty), or `None`
/// with a printed note when it is absent, as in a user's clone. Under CI (`CI=true`) its
/// absence is a failure, not a skip.
pub fn third_party(rel: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/third_party");
    let path = if rel.is_empty() { dir } else { dir.join(rel) };
    if path.exists() {
        Some(path)
    } else if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{} is absent under CI", path.display());
    } else {
        eprintln!(
            "note: {} is absent; skipping the part of this test that reads it",
            path.display()
        );
        None
    }
}
