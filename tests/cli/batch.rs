//! Batches: `fap-gen` and `fap-convert` with several inputs and `--out-dir`, Greta names
//! converted for Xface, and the recipes of docs/batch.md (GNU parallel, a Slurm array task).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::util::{bin, ci, root, run};

/// Twenty small SSML inputs in `dir`, each a different sentence and expression.
fn corpus(dir: &Path) -> Vec<PathBuf> {
    let sentences = ["你好", "我们走吧", "爸爸妈妈", "太高兴了", "八百标兵"];
    let expressions = ["joy", "sadness", "surprise", "anger"];
    let mut files = Vec::new();
    for (i, s) in sentences.iter().enumerate() {
        for (j, e) in expressions.iter().enumerate() {
            let p = dir.join(format!("s{:02}.ssml", i * expressions.len() + j));
            let text = format!("<speak><expression type=\"{e}\">{s}</expression></speak>");
            std::fs::write(&p, text).expect("write input");
            files.push(p);
        }
    }
    files
}

fn strings(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| p.display().to_string()).collect()
}

/// Every `.fap` in `dir`, sorted, with its bytes.
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("output folder")
        .map(|e| e.expect("entry").path())
        .map(|p| {
            let name = p.file_name().expect("name").to_string_lossy().into_owned();
            (name, std::fs::read(&p).expect("read"))
        })
        .collect();
    files.sort();
    files
}

#[test]
fn fap_gen_batch_keeps_going_and_reports_each_failure() {
    let dir = tempfile::tempdir().expect("temp");
    let mut inputs = corpus(dir.path());
    inputs.truncate(3);
    let bad = dir.path().join("bad.ssml");
    std::fs::write(
        &bad,
        "<speak><expression type=\"glee\">你好</expression></speak>",
    )
    .expect("w");
    inputs.insert(1, bad);
    let out = dir.path().join("out");
    let mut args = strings(&inputs);
    args.extend(["--out-dir".into(), out.display().to_string(), "-q".into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = run("fap-gen", &args, None);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("bad.ssml:1:"), "{}", r.stderr);
    assert!(
        r.stderr.contains("4 inputs: 3 generated, 1 failed"),
        "{}",
        r.stderr
    );
    let made = outputs(&out);
    let names: Vec<&str> = made.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["s00.fap", "s01.fap", "s02.fap"]);
    // Each output is what a single run writes.
    for (name, bytes) in &made {
        let input = dir.path().join(name.replace(".fap", ".ssml"));
        let single = run("fap-gen", &[&input.display().to_string(), "-q"], None);
        assert_eq!(single.code, 0);
        assert_eq!(&single.stdout_bytes, bytes, "{name}");
    }
    // A missing input is an I/O failure: the worst outcome, exit 2.
    let r = run(
        "fap-gen",
        &[
            &inputs[0].display().to_string(),
            "nope.ssml",
            "--out-dir",
            &out.display().to_string(),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("nope.ssml"), "{}", r.stderr);
}

#[test]
fn batch_usage_errors_write_nothing() {
    let dir = tempfile::tempdir().expect("temp");
    let inputs = corpus(dir.path());
    let a = inputs[0].display().to_string();
    let b = inputs[1].display().to_string();
    let out = dir.path().join("out");
    let o = out.display().to_string();
    let sub = dir.path().join("sub");
    std::fs::create_dir_all(&sub).expect("mkdir");
    let twin = sub.join("s00.ssml");
    std::fs::copy(&inputs[0], &twin).expect("copy");
    let t = twin.display().to_string();
    for (program, args, says) in [
        ("fap-gen", vec![a.as_str(), b.as_str()], "--out-dir"),
        (
            "fap-gen",
            vec![a.as_str(), "-", "--out-dir", &o],
            "standard input",
        ),
        (
            "fap-gen",
            vec![a.as_str(), t.as_str(), "--out-dir", &o],
            "both be written",
        ),
        (
            "fap-gen",
            vec![a.as_str(), "--out-dir", &o, "-o", "x.fap"],
            "cannot be used",
        ),
        (
            "fap-gen",
            vec![a.as_str(), "--out-dir", &o, "--trace", "t.json"],
            "cannot be used",
        ),
        (
            "fap-convert",
            vec!["fixtures/fap/xface_001.fap", "fixtures/fap/vreng_001.fap"],
            "--out-dir",
        ),
        (
            "fap-convert",
            vec!["fixtures/fap/xface_001.fap", "--out-dir", "fixtures/fap"],
            "replace the input",
        ),
    ] {
        let r = run(program, &args, None);
        assert_eq!(r.code, 2, "{program} {args:?}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{program} {args:?}: {}", r.stderr);
        assert!(
            !out.exists() || outputs(&out).is_empty(),
            "{program} {args:?} wrote {:?}",
            outputs(&out)
        );
    }
}

#[test]
fn fap_convert_batch_converts_every_good_input() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("fap");
    let o = out.display().to_string();
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_001.fap",
            "fixtures/bad/frame_002_err.fap",
            "fixtures/fap/greta_001.fap",
            "fixtures/face/grid.fdp",
            "--out-dir",
            &o,
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("frame_002_err.fap:3:1:"), "{}", r.stderr);
    assert!(
        r.stderr.contains("greta_001.fap: warning: the stream name"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr
            .contains("4 inputs: 3 converted, 1 failed (1 invalid"),
        "{}",
        r.stderr
    );
    let names: Vec<String> = outputs(&out).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["greta_001.fap", "grid.fdp", "xface_001.fap"]);
    // Each is what a conversion of that input alone writes.
    for (input, name) in [
        ("fixtures/fap/xface_001.fap", "xface_001.fap"),
        ("fixtures/fap/greta_001.fap", "greta_001.fap"),
        ("fixtures/face/grid.fdp", "grid.fdp"),
    ] {
        let single = run("fap-convert", &[input], None);
        assert_eq!(
            std::fs::read(out.join(name)).expect("read"),
            single.stdout_bytes,
            "{name}"
        );
    }
    // Stream flags apply to every input, as without --out-dir: a face definition among
    // them is reported, the streams still converted.
    let json = dir.path().join("json");
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_002.fap",
            "fixtures/face/grid.fdp",
            "--to",
            "json",
            "--out-dir",
            &json.display().to_string(),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("grid.fdp is a face definition"),
        "{}",
        r.stderr
    );
    let single = run(
        "fap-convert",
        &["fixtures/fap/xface_002.fap", "--to", "json"],
        None,
    );
    assert_eq!(
        std::fs::read(json.join("xface_002.json")).expect("read"),
        single.stdout_bytes
    );
}

#[test]
fn greta_names_with_spaces_convert_for_xface() {
    let greta = "fixtures/fap/greta_001.fap";
    let r = run("fap-convert", &[greta, "--to", "xface"], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.starts_with("2.1 AU_Interpolation_0001.fap 25 2\n"),
        "{}",
        r.stdout
    );
    assert!(
        r.stderr
            .contains("warning: the stream name `AU Interpolation_0001.fap` has white space"),
        "{}",
        r.stderr
    );
    // Xface's reader takes it: one name field, Xface's dialect.
    let v = run(
        "fap-validate",
        &["--dialect", "xface", "-"],
        Some(&r.stdout_bytes),
    );
    assert_eq!(v.code, 0, "{}{}", v.stdout, v.stderr);
    // --name chooses the name; no warning then.
    let r = run(
        "fap-convert",
        &[greta, "--to", "vreng", "--name", "greeting"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        r.stdout.split_whitespace().nth(1),
        Some("greeting"),
        "{}",
        r.stdout
    );
    assert!(!r.stderr.contains("warning"), "{}", r.stderr);
    // Greta keeps its spaces, and a name with spaces is refused for Xface.
    let r = run("fap-convert", &[greta, "--to", "greta"], None);
    assert!(
        r.stdout.starts_with("2.1 AU Interpolation_0001.fap 25 2"),
        "{}",
        r.stdout
    );
    let r = run("fap-convert", &[greta, "--name", "two words"], None);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stdout.is_empty());
    let r = run("fap-convert", &[greta, "--name", ""], None);
    assert_eq!(r.code, 2, "{}", r.stderr);
}

/// The program folder, first on PATH, as a user who installed the programs has it.
fn path_with_programs() -> String {
    let programs = bin("fap-gen").parent().expect("bin dir").to_path_buf();
    let old = std::env::var("PATH").unwrap_or_default();
    format!("{}:{old}", programs.display())
}

#[test]
fn gnu_parallel_recipe_generates_the_corpus_on_every_core() {
    if Command::new("parallel").arg("--version").output().is_err() {
        assert!(
            !ci(),
            "GNU parallel (Debian package `parallel`) is missing under CI"
        );
        eprintln!("note: GNU parallel is not installed; skipping the docs/batch.md recipe");
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let inputs = corpus(dir.path());
    assert_eq!(inputs.len(), 20);
    // docs/batch.md: one process per chunk of inputs, one chunk per core.
    let status = Command::new("parallel")
        .current_dir(dir.path())
        .env("PATH", path_with_programs())
        .args([
            "--will-cite",
            "-X",
            "-j2",
            "fap-gen",
            "-q",
            "--out-dir",
            "faps",
            ":::",
        ])
        .args(&inputs)
        .status()
        .expect("parallel runs");
    assert!(status.success());
    // docs/batch.md: one process per input, each exit code in the job log.
    std::fs::create_dir_all(dir.path().join("one")).expect("mkdir");
    let status = Command::new("parallel")
        .current_dir(dir.path())
        .env("PATH", path_with_programs())
        .args([
            "--will-cite",
            "-j2",
            "--joblog",
            "gen.log",
            "fap-gen",
            "-q",
            "{}",
            "-o",
            "one/{/.}.fap",
            ":::",
        ])
        .args(&inputs)
        .status()
        .expect("parallel runs");
    assert!(status.success());
    let log = std::fs::read_to_string(dir.path().join("gen.log")).expect("job log");
    assert_eq!(
        log.lines().count(),
        21,
        "a header and one line a job:\n{log}"
    );
    let chunked = outputs(&dir.path().join("faps"));
    let single = outputs(&dir.path().join("one"));
    assert_eq!(chunked.len(), 20);
    assert_eq!(chunked, single, "both recipes give the same streams");
    // And the same as the sequential batch.
    let seq = dir.path().join("seq");
    let mut args = strings(&inputs);
    args.extend(["-q".into(), "--out-dir".into(), seq.display().to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    assert_eq!(run("fap-gen", &args, None).code, 0);
    assert_eq!(outputs(&seq), chunked);
    // docs/batch.md's xargs recipe: the same streams, and exit 123 when a run failed.
    let xargs = |inputs: &[PathBuf], out: &str| {
        let list: String = strings(inputs).iter().map(|p| format!("{p}\0")).collect();
        let list_file = dir.path().join(format!("{out}.list"));
        std::fs::write(&list_file, list).expect("list");
        Command::new("sh")
            .arg("-c")
            .arg(format!(
                "xargs -0 -P2 -n 100 fap-gen -q --out-dir {out} < {}",
                list_file.display()
            ))
            .current_dir(dir.path())
            .env("PATH", path_with_programs())
            .output()
            .expect("sh runs")
    };
    let done = xargs(&inputs, "x");
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    assert_eq!(outputs(&dir.path().join("x")), chunked);
    let bad = dir.path().join("bad.ssml");
    std::fs::write(
        &bad,
        "<speak><expression type=\"glee\">好</expression></speak>",
    )
    .expect("w");
    let mut with_bad = inputs.clone();
    with_bad.push(bad);
    let failed = xargs(&with_bad, "y");
    // GNU xargs exits 123 when a command it ran exited with 1 to 125 (its manual, "Exit
    // status"): here fap-gen's 1 for the file with an unknown expression.
    assert_eq!(
        failed.status.code(),
        Some(123),
        "{}",
        String::from_utf8_lossy(&failed.stderr)
    );
    assert_eq!(outputs(&dir.path().join("y")).len(), 20);
}

#[test]
fn slurm_array_script_gives_each_input_to_exactly_one_task() {
    let dir = tempfile::tempdir().expect("temp");
    let inputs = corpus(dir.path());
    let list = dir.path().join("list.txt");
    std::fs::write(&list, strings(&inputs).join("\n") + "\n").expect("list");
    let script = root().join("docs/batch/fap-gen-array.sh");
    // Four tasks of an array `--array=3-6`, run one after another here.
    for task in 3..=6 {
        let status = Command::new("bash")
            .arg(&script)
            .current_dir(dir.path())
            .env("PATH", path_with_programs())
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("SLURM_ARRAY_TASK_MIN", "3")
            .env("SLURM_ARRAY_TASK_COUNT", "4")
            .env("LIST", &list)
            .env("OUT_DIR", dir.path().join("faps"))
            .status()
            .expect("bash runs");
        assert!(status.success(), "task {task}");
    }
    let made = outputs(&dir.path().join("faps"));
    assert_eq!(
        made.len(),
        20,
        "{:?}",
        made.iter().map(|m| &m.0).collect::<Vec<_>>()
    );
    // Outside an array job it says so and exits 2.
    let out = Command::new("bash")
        .arg(&script)
        .current_dir(dir.path())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .expect("bash runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("array"));
}
