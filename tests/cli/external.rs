//! External programs on a leash: an eSpeak NG or ffmpeg that never ends, never reads,
//! leaves a FIFO where its WAV should be, leaves a child holding its standard error,
//! writes an unusable WAV or prints terminal control sequences. Each is stopped after its
//! time limit (`FAP_PROGRAM_TIMEOUT` shortens it here) with an error naming the program,
//! exit 2, and nothing is written.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use crate::util::{bin, root};

/// A script named `name` in `dir` that runs `body` (with `$out` the path after `-w`).
fn fake_program(dir: &Path, name: &str, body: &str) -> PathBuf {
    let path = dir.join(name);
    let script = format!(
        "#!/bin/sh\nout=\nfor a in \"$@\"; do case \"$prev\" in -w) out=$a;; esac; prev=$a; done\n{body}\n"
    );
    std::fs::write(&path, script).expect("write");
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    path
}

/// Runs `program` with `args`, a one-second time limit and `path` first on PATH; returns
/// the exit code, standard error and how long it took.
fn run_limited(program: &str, args: &[&str], path: Option<&Path>) -> (i32, String, Duration) {
    let mut cmd = Command::new(bin(program));
    cmd.args(args)
        .current_dir(root())
        .env("FAP_PROGRAM_TIMEOUT", "1");
    if let Some(p) = path {
        let old = std::env::var_os("PATH").unwrap_or_default();
        let mut dirs = vec![p.to_path_buf()];
        dirs.extend(std::env::split_paths(&old));
        cmd.env("PATH", std::env::join_paths(dirs).expect("PATH"));
    }
    let t = Instant::now();
    let out = cmd.output().expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{program} {args:?}: {stderr}");
    (out.status.code().unwrap_or(-1), stderr, t.elapsed())
}

/// Runs `fap-gen --audio` with `espeak`; checks exit 2, the message, and that nothing was
/// written.
fn espeak_fails(espeak: &Path, out: &Path, expected: &str) -> String {
    let fap = out.join("s.fap").display().to_string();
    let wav = out.join("s.wav").display().to_string();
    let e = espeak.display().to_string();
    let (code, err, took) = run_limited(
        "fap-gen",
        &[
            "--text", "你好", "-o", &fap, "--audio", &wav, "--espeak", &e,
        ],
        None,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(expected), "{err}");
    assert!(err.contains(&e), "the program is named: {err}");
    // Well before the minute the sleeping programs would take.
    assert!(took < Duration::from_secs(30), "{took:?}");
    let left: Vec<_> = std::fs::read_dir(out).expect("dir").collect();
    assert!(left.is_empty(), "{left:?}");
    err
}

#[test]
fn an_espeak_that_never_ends_is_stopped() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let fake = fake_program(dir.path(), "espeak-ng", "exec sleep 60");
    espeak_fails(&fake, &out, "did not finish saying");
}

#[test]
fn an_espeak_that_leaves_a_fifo_is_refused() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let fake = fake_program(dir.path(), "espeak-ng", "mkfifo \"$out\"");
    espeak_fails(&fake, &out, "not a regular file");
}

#[test]
fn an_espeak_whose_child_holds_its_stderr_is_not_waited_for() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let fake = fake_program(
        dir.path(),
        "espeak-ng",
        "echo 'no voice' >&2; sleep 60 >&2 & exit 1",
    );
    espeak_fails(&fake, &out, "failed to say");
}

#[test]
fn an_espeak_wav_at_one_sample_a_second_is_refused() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let slow = dir.path().join("slow.wav");
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 1,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(&slow, spec).expect("create");
    for s in [0i16, 100, -100, 0] {
        w.write_sample(s).expect("write");
    }
    w.finalize().expect("finalize");
    let fake = fake_program(
        dir.path(),
        "espeak-ng",
        &format!("cp {} \"$out\"", slow.display()),
    );
    espeak_fails(&fake, &out, "1 samples a second");
}

#[test]
fn control_sequences_from_a_program_are_escaped() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let fake = fake_program(
        dir.path(),
        "espeak-ng",
        "printf '\\033]0;pwned\\007\\033[31mred\\n' >&2; exit 1",
    );
    let err = espeak_fails(&fake, &out, "\\u{1b}]0;pwned\\u{7}\\u{1b}[31mred");
    assert!(!err.contains('\u{1b}'), "{err:?}");
}

#[test]
fn espeak_is_found_on_path_by_name_and_a_folder_is_no_program() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let bin_dir = dir.path().join("bin");
    std::fs::create_dir(&bin_dir).expect("mkdir");
    fake_program(&bin_dir, "espeak-ng", "echo 'the fake on PATH' >&2; exit 1");
    let fap = out.join("s.fap").display().to_string();
    let wav = out.join("s.wav").display().to_string();
    let (code, err, _) = run_limited(
        "fap-gen",
        &[
            "--text",
            "你好",
            "-o",
            &fap,
            "--audio",
            &wav,
            "--espeak",
            "espeak-ng",
        ],
        Some(&bin_dir),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the fake on PATH"), "it was run: {err}");
    let folder = bin_dir.display().to_string();
    let (code, err, _) = run_limited(
        "fap-gen",
        &[
            "--text", "你好", "-o", &fap, "--audio", &wav, "--espeak", &folder,
        ],
        None,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is a folder"), "{err}");
}

#[test]
fn an_ffmpeg_that_never_reads_is_stopped() {
    let dir = tempfile::tempdir().expect("temp");
    let bin_dir = dir.path().join("bin");
    std::fs::create_dir(&bin_dir).expect("mkdir");
    fake_program(
        &bin_dir,
        "ffmpeg",
        "[ \"$1\" = -version ] && exit 0; exec sleep 60",
    );
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let mp4 = out.join("x.mp4").display().to_string();
    let (code, err, took) = run_limited(
        "fap-view",
        &["fixtures/fap/xface_001.fap", "-o", &mp4, "-q"],
        Some(&bin_dir),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("ffmpeg stopped reading frames"), "{err}");
    assert!(err.contains("FAP_PROGRAM_TIMEOUT"), "{err}");
    assert!(took < Duration::from_secs(30), "{took:?}");
    let left: Vec<_> = std::fs::read_dir(&out).expect("dir").collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn an_ffmpeg_that_never_says_its_version_is_stopped() {
    let dir = tempfile::tempdir().expect("temp");
    let bin_dir = dir.path().join("bin");
    std::fs::create_dir(&bin_dir).expect("mkdir");
    fake_program(&bin_dir, "ffmpeg", "exec sleep 60");
    let mp4 = dir.path().join("x.mp4").display().to_string();
    let (code, err, took) = run_limited(
        "fap-view",
        &["fixtures/fap/xface_001.fap", "-o", &mp4],
        Some(&bin_dir),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("ffmpeg did not say its version"), "{err}");
    assert!(took < Duration::from_secs(30), "{took:?}");
}

#[test]
fn a_flood_on_a_programs_stderr_is_not_passed_on() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let fake = fake_program(
        dir.path(),
        "espeak-ng",
        "head -c 5000000 /dev/zero | tr '\\000' a >&2; exit 1",
    );
    let err = espeak_fails(&fake, &out, "failed to say");
    assert!(err.len() < 2000, "{} bytes of message", err.len());
}
