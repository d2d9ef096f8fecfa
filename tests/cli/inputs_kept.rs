//! No program writes over one of its own inputs, however the output is named: the same
//! path, a symbolic link in the output folder, a hard link, or a plot over its own trace.
//! Each is refused before anything is written (exit 2), and the input keeps its bytes.

use std::path::Path;

use crate::util::{root, run};

/// A copy of a fixture stream in `dir`.
fn stream_in(dir: &Path) -> (std::path::PathBuf, Vec<u8>) {
    let bytes = std::fs::read(root().join("fixtures/fap/xface_001.fap")).expect("fixture");
    let p = dir.join("c.fap");
    std::fs::write(&p, &bytes).expect("write");
    (p, bytes)
}

fn refused(program: &str, args: &[&str], input: &Path, bytes: &[u8]) {
    let r = run(program, args, None);
    assert_eq!(r.code, 2, "{program} {args:?}: {}", r.stderr);
    assert!(
        r.stderr.contains("input") && r.stderr.contains("c.fap"),
        "{program} {args:?}: {}",
        r.stderr
    );
    assert_eq!(
        std::fs::read(input).expect("the input is still there"),
        bytes,
        "{program} {args:?} changed its input"
    );
    let partial: Vec<_> = std::fs::read_dir(input.parent().expect("dir"))
        .expect("dir")
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(".fap-partial"))
        .collect();
    assert!(partial.is_empty(), "{partial:?} left behind");
}

#[test]
fn fap_convert_never_replaces_its_input() {
    let dir = tempfile::tempdir().expect("temp");
    let (input, bytes) = stream_in(dir.path());
    let i = input.display().to_string();
    refused(
        "fap-convert",
        &[&i, "--to", "fba", "-o", &i],
        &input,
        &bytes,
    );
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&input, &link).expect("symlink");
    let l = link.display().to_string();
    refused("fap-convert", &[&i, "-o", &l], &input, &bytes);
    let hard = dir.path().join("hard.csv");
    std::fs::hard_link(&input, &hard).expect("hard link");
    let h = hard.display().to_string();
    refused("fap-convert", &[&i, "-o", &h], &input, &bytes);

    // --out-dir: a link in the output folder named as the output would be.
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    std::os::unix::fs::symlink(&input, out.join("c.csv")).expect("symlink");
    let o = out.display().to_string();
    refused(
        "fap-convert",
        &[&i, "--to", "csv", "--out-dir", &o],
        &input,
        &bytes,
    );
    // --out-dir onto another input of the same batch.
    let other = dir.path().join("c2.json");
    std::fs::write(&other, b"x").expect("write");
    let (a, b) = (dir.path().join("c2.fap"), other.display().to_string());
    std::fs::write(&a, &bytes).expect("write");
    let r = run(
        "fap-convert",
        &[
            &a.display().to_string(),
            &b,
            "--to",
            "json",
            "--out-dir",
            &dir.path().display().to_string(),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("would replace the input"), "{}", r.stderr);
    assert_eq!(std::fs::read(&other).expect("kept"), b"x");
}

#[test]
fn fap_view_never_replaces_its_input() {
    let dir = tempfile::tempdir().expect("temp");
    let (input, bytes) = stream_in(dir.path());
    let i = input.display().to_string();
    refused(
        "fap-view",
        &[&i, "--frame", "0", "--to", "png", "-o", &i],
        &input,
        &bytes,
    );
    refused("fap-view", &[&i, "--to", "png", "-o", &i], &input, &bytes);
    let link = dir.path().join("link.gif");
    std::os::unix::fs::symlink(&input, &link).expect("symlink");
    let l = link.display().to_string();
    refused("fap-view", &[&i, "-o", &l], &input, &bytes);
    let png_link = dir.path().join("link.png");
    std::os::unix::fs::symlink(&input, &png_link).expect("symlink");
    let p = png_link.display().to_string();
    refused("fap-view", &[&i, "--plot", "3", "-o", &p], &input, &bytes);
    // A .obj writes a .mtl beside it: that one is an output too.
    let mtl_link = dir.path().join("x.mtl");
    std::os::unix::fs::symlink(&input, &mtl_link).expect("symlink");
    let obj = dir.path().join("x.obj").display().to_string();
    refused(
        "fap-view",
        &[&i, "--frame", "0", "-o", &obj],
        &input,
        &bytes,
    );
}

#[test]
fn a_plot_is_never_drawn_over_its_own_trace() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("c.fap");
    let trace = dir.path().join("c.fap.json");
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "-o",
            &fap.display().to_string(),
            "--trace",
            &trace.display().to_string(),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let bytes = std::fs::read(&trace).expect("trace");
    let t = trace.display().to_string();
    let r = run(
        "fap-view",
        &[
            &fap.display().to_string(),
            "--plot-dominance",
            &t,
            "--to",
            "png",
            "-o",
            &t,
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("is the input"), "{}", r.stderr);
    assert_eq!(std::fs::read(&trace).expect("kept"), bytes);
}

/// Every other way of naming an input as an output: exit 2 (as `--help` and the README
/// promise for I/O and usage errors), a message naming it, the input unchanged, and no
/// warning about an output that was never written.
#[test]
fn every_program_refuses_each_input_as_an_output_with_exit_2() {
    let dir = tempfile::tempdir().expect("temp");
    let d = |n: &str| dir.path().join(n).display().to_string();
    let text = dir.path().join("t.txt");
    std::fs::write(&text, "你好\n").expect("write");
    std::os::unix::fs::symlink(&text, dir.path().join("t.fap")).expect("symlink");
    let model = run("fap-gen", &["--print-model"], None);
    std::fs::write(dir.path().join("m.toml"), &model.stdout).expect("write");
    let live = run("fap-gen", &["--stream"], Some("你好\n".as_bytes()));
    std::fs::write(dir.path().join("live.jsonl"), &live.stdout).expect("write");
    std::os::unix::fs::symlink(dir.path().join("live.jsonl"), dir.path().join("live.y4m"))
        .expect("symlink");
    let (fap, _) = stream_in(dir.path());
    let f = fap.display().to_string();
    std::fs::copy(
        root().join("fixtures/face/grid.fdp"),
        dir.path().join("f.fdp"),
    )
    .expect("copy");
    // A WAV of a second, and an MP4 name that is a link to it.
    let rate = 8000u32;
    let mut wav = Vec::new();
    for (tag, v) in [(b"RIFF", 36 + 2 * rate), (b"WAVE", 0), (b"fmt ", 16)] {
        wav.extend_from_slice(tag);
        if &tag[..] != b"WAVE" {
            wav.extend_from_slice(&v.to_le_bytes());
        }
    }
    for v in [1u16, 1] {
        wav.extend_from_slice(&v.to_le_bytes());
    }
    wav.extend_from_slice(&rate.to_le_bytes());
    wav.extend_from_slice(&(2 * rate).to_le_bytes());
    for v in [2u16, 16] {
        wav.extend_from_slice(&v.to_le_bytes());
    }
    wav.extend_from_slice(b"data");
    wav.extend_from_slice(&(2 * rate).to_le_bytes());
    wav.extend(std::iter::repeat_n(0u8, 2 * rate as usize));
    std::fs::write(dir.path().join("a.wav"), &wav).expect("write");
    std::os::unix::fs::symlink(dir.path().join("a.wav"), dir.path().join("a.mp4"))
        .expect("symlink");
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).expect("mkdir");
    std::os::unix::fs::symlink(&text, out_dir.join("t.fap")).expect("symlink");
    let cases: Vec<(&str, Vec<String>, &str)> = vec![
        (
            "fap-gen",
            vec![d("t.txt"), "-o".into(), d("t.txt")],
            "t.txt",
        ),
        (
            "fap-gen",
            vec![d("t.txt"), "-o".into(), d("t.fap")],
            "t.txt",
        ),
        (
            "fap-gen",
            vec![
                d("t.txt"),
                "--model".into(),
                d("m.toml"),
                "-o".into(),
                d("m.toml"),
            ],
            "m.toml",
        ),
        (
            "fap-gen",
            vec![
                d("t.txt"),
                "--out-dir".into(),
                out_dir.display().to_string(),
            ],
            "t.txt",
        ),
        (
            "fap-gen",
            vec![
                d("t.txt"),
                "--trace".into(),
                d("t.txt"),
                "-o".into(),
                d("x.fap"),
            ],
            "t.txt",
        ),
        (
            "fap-view",
            vec![d("live.jsonl"), "--live".into(), d("live.y4m")],
            "live.jsonl",
        ),
        (
            "fap-convert",
            vec![
                f.clone(),
                "--scale-from".into(),
                d("f.fdp"),
                "--scale-to".into(),
                d("f.fdp"),
                "-o".into(),
                d("f.fdp"),
            ],
            "f.fdp",
        ),
    ];
    let mut cases = cases;
    if fap_tools::encode::have_ffmpeg() {
        cases.push((
            "fap-view",
            vec![
                f.clone(),
                "-o".into(),
                d("a.mp4"),
                "--audio".into(),
                d("a.wav"),
                "--size".into(),
                "16x16".into(),
            ],
            "a.wav",
        ));
    }
    let snapshot = |dir: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .expect("dir")
            .filter_map(Result::ok)
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .map(|e| {
                let p = e.path();
                (p.display().to_string(), std::fs::read(&p).expect("read"))
            })
            .collect();
        v.sort();
        v
    };
    let before = snapshot(dir.path());
    for (program, args, input) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = run(program, &args, None);
        assert_eq!(r.code, 2, "{program} {args:?}: {}", r.stderr);
        assert!(r.stderr.contains(input), "{program} {args:?}: {}", r.stderr);
        assert!(
            !r.stderr.contains("warning"),
            "{program} {args:?}: {}",
            r.stderr
        );
        assert_eq!(
            snapshot(dir.path()),
            before,
            "{program} {args:?} changed a file"
        );
        assert!(
            std::fs::read_dir(&out_dir).expect("dir").count() == 1,
            "{program} {args:?} wrote into out/"
        );
    }
}
