//! Memory that does not grow with a hostile input: each case runs the real program under a
//! cap on its address space (`ulimit -v`), with an input that used to need many times the
//! cap (gap frames made in memory, `.fba` decoded or encoded whole, a live run of pauses
//! held, a mesh read from `/dev/zero`).

use std::path::Path;
use std::process::{Command, Stdio};

use fap_format::FapId;
use fap_format::fap::Frame;

use crate::util::{bin, root};

/// The cap, KiB of address space: the goal of 100 MB, with room for the
/// reservations the threads make.
const CAP_KIB: u32 = 150 * 1024;

/// Runs `program` with `args` (standard input from `stdin`, if given) under [`CAP_KIB`];
/// returns the exit code and standard error.
fn run_capped(program: &str, args: &[&str], stdin: Option<&Path>) -> (i32, String) {
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!("ulimit -v {CAP_KIB} && exec \"$0\" \"$@\""))
        .arg(bin(program))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    cmd.stdin(match stdin {
        Some(p) => Stdio::from(std::fs::File::open(p).expect("stdin file")),
        None => Stdio::null(),
    });
    let out = cmd.output().expect("sh runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{program} {args:?}: {stderr}");
    (out.status.code().unwrap_or(-1), stderr)
}

/// An `.fba` of `groups` copies of `per_group` frames written with the encoder, put
/// together as the syntax allows (each copy starts with an intra plane).
fn long_fba(path: &Path, per_group: usize, groups: usize) {
    let frames: Vec<Frame> = (0..per_group)
        .map(|i| {
            let mut f = Frame::new(i as u32);
            f.set(FapId::OPEN_JAW, (i % 200) as f32).expect("low-level");
            f
        })
        .collect();
    let opts = fap_format::fba::EncodeOptions::default();
    let one = fap_format::fba::encode(&frames, 25.0, &opts).expect("encodes");
    let (magic, rest) = one.bytes.split_at(4);
    let (body, end) = rest.split_at(rest.len() - 4);
    let mut bytes = magic.to_vec();
    for _ in 0..groups {
        bytes.extend_from_slice(body);
    }
    bytes.extend_from_slice(end);
    std::fs::write(path, bytes).expect("write");
}

#[test]
fn fba_gaps_are_filled_as_they_are_written() {
    let dir = tempfile::tempdir().expect("temp");
    // 20 frames 100,000 apart: 1.9 million frames once the gaps are filled.
    let frames: Vec<String> = (0..20)
        .map(|i| {
            format!(
                "{{\"frame\":{},\"faps\":{{\"3\":{}}}}}",
                i * 100_000,
                i * 10
            )
        })
        .collect();
    let json = dir.path().join("gaps.json");
    std::fs::write(
        &json,
        format!(
            "{{\"header\":{{\"version\":\"2.1\",\"name\":\"g\",\"fps\":25,\"frames\":1900001}},\"frames\":[\n{}]}}",
            frames.join(",\n")
        ),
    )
    .expect("write");
    let fba = dir.path().join("gaps.fba");
    let (j, f) = (json.display().to_string(), fba.display().to_string());
    let (code, err) = run_capped("fap-convert", &[&j, "-o", &f], None);
    assert_eq!(code, 0, "{err}");
    let (code, err) = run_capped("fap-convert", &[&f, "-o", "/dev/null"], None);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("1899981 empty frames were inserted"), "{err}");
}

#[test]
fn some_frames_of_a_long_fba_are_read_without_the_rest() {
    let dir = tempfile::tempdir().expect("temp");
    let fba = dir.path().join("long.fba");
    // Three million frames: gigabytes if decoded whole.
    long_fba(&fba, 100_000, 30);
    let f = fba.display().to_string();
    let png = dir.path().join("f.png").display().to_string();
    let (code, err) = run_capped("fap-view", &[&f, "--frame", "5", "-o", &png], None);
    assert_eq!(code, 0, "{err}");
    let (code, err) = run_capped("fap-convert", &[&f, "--to", "csv", "-o", "/dev/null"], None);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_long_fba_is_written_a_group_at_a_time() {
    let dir = tempfile::tempdir().expect("temp");
    let n = 300_000;
    let mut json = String::from(
        "{\"header\":{\"version\":\"2.1\",\"name\":\"k\",\"fps\":25,\"frames\":300000},\"frames\":[\n",
    );
    for i in 0..n {
        let sep = if i + 1 < n { "," } else { "]}" };
        json.push_str(&format!(
            "{{\"frame\":{i},\"faps\":{{\"3\":{}}}}}{sep}\n",
            (i * 7) % 200
        ));
    }
    let input = dir.path().join("k.json");
    std::fs::write(&input, json).expect("write");
    let out = dir.path().join("k.fba");
    let (i, o) = (input.display().to_string(), out.display().to_string());
    let (code, err) = run_capped("fap-convert", &[&i, "-o", &o], None);
    assert_eq!(code, 0, "{err}");
    let back =
        fap_format::fba::decode_all(std::fs::File::open(&out).expect("written"), "k", 1 << 20)
            .expect("decodes");
    assert_eq!(back.frames.len(), n);
}

#[test]
fn a_live_run_of_pauses_goes_out_in_constant_memory() {
    let dir = tempfile::tempdir().expect("temp");
    let input = dir.path().join("breaks.txt");
    // 400 s of pause at 1000 frames a second after one sentence, ended by the input.
    let mut text = String::from("你好。\n");
    for _ in 0..8 {
        text.push_str("<break time=\"50s\"/>\n");
    }
    std::fs::write(&input, text).expect("write");
    let (code, err) = run_capped("fap-gen", &["--stream", "--fps", "1000"], Some(&input));
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_mesh_linked_to_the_zero_device_is_refused_at_once() {
    let dir = tempfile::tempdir().expect("temp");
    let fdp = dir.path().join("grid.fdp");
    std::fs::copy(root().join("fixtures/face/grid.fdp"), &fdp).expect("copy");
    std::os::unix::fs::symlink("/dev/zero", dir.path().join("grid.wrl")).expect("symlink");
    let png = dir.path().join("x.png").display().to_string();
    let (code, err) = run_capped(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--face",
            &fdp.display().to_string(),
            "--frame",
            "0",
            "-o",
            &png,
        ],
        None,
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("grid.wrl") && err.contains("NUL"), "{err}");
    assert!(!Path::new(&png).exists());
}
