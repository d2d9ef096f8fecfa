//! Running the binaries and finding fixtures.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

#[path = "../support/third_party.rs"]
mod shared;
pub use shared::third_party;
#[path = "../support/fnv.rs"]
mod fnv;
pub use fnv::fnv1a64;

/// What a run of a program gave.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stdout_bytes: Vec<u8>,
    pub stderr: String,
}

pub fn bin(name: &str) -> PathBuf {
    match name {
        "fap-validate" => PathBuf::from(env!("CARGO_BIN_EXE_fap-validate")),
        "fap-convert" => PathBuf::from(env!("CARGO_BIN_EXE_fap-convert")),
        "fap-gen" => PathBuf::from(env!("CARGO_BIN_EXE_fap-gen")),
        "fap-view" => PathBuf::from(env!("CARGO_BIN_EXE_fap-view")),
        "fap-serve" => PathBuf::from(env!("CARGO_BIN_EXE_fap-serve")),
        other => panic!("unknown program {other}"),
    }
}

/// Runs `name` with `args` (and `stdin`), and checks that it did not panic.
pub fn run(name: &str, args: &[&str], stdin: Option<&[u8]>) -> Run {
    let mut cmd = Command::new(bin(name));
    cmd.args(args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd.stdin(if stdin.is_some() {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let mut child = cmd.spawn().expect("the program starts");
    if let Some(input) = stdin {
        let mut pipe = child.stdin.take().expect("stdin");
        pipe.write_all(input).expect("write stdin");
    }
    let out = child.wait_with_output().expect("the program ends");
    let run = Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stdout_bytes: out.stdout,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert_ne!(run.code, 101, "{name} {args:?} panicked:\n{}", run.stderr);
    assert!(
        !run.stderr.contains("panicked"),
        "{name} {args:?} panicked:\n{}",
        run.stderr
    );
    run
}

/// The workspace root (commands run there, so fixture paths are relative).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("workspace root")
}

pub fn fixtures(sub: &str) -> Vec<PathBuf> {
    let dir = root().join("fixtures").join(sub);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("fixture folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "fap"))
        .collect();
    files.sort();
    files
}

/// A path relative to the workspace root, as the tests pass it to the programs.
/// Every file in `fixtures/SUB` with extension `ext`, sorted.
pub fn fixtures_ext(sub: &str, ext: &str) -> Vec<PathBuf> {
    let dir = root().join("fixtures").join(sub);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("fixture folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

pub fn rel(path: &Path) -> String {
    path.strip_prefix(root())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// True under CI (`CI=true`), where a missing tool is a failure, not a skip.
pub fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

/// True if `program` runs (`program --version`); its absence is a printed skip, or a failure
/// under CI (`.ci/run` installs the Debian `package`).
pub fn have(program: &str, package: &str) -> bool {
    let found = Command::new(program).arg("--version").output().is_ok();
    if !found {
        assert!(
            !ci(),
            "{program} (Debian package {package}) is missing under CI"
        );
        eprintln!("note: {program} is not installed; skipping the part of this test that needs it");
    }
    found
}
