//! `fap-convert`.

use std::io::Read;
use std::process::{Command, Stdio};

use crate::util::{bin, fixtures, rel, run, third_party};

#[test]
fn json_output_has_the_documented_shape() {
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_002.fap", "--to", "json"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    insta::assert_snapshot!(r.stdout, @r#"
    {"header":{"version":"2.1","name":"high_level","fps":25,"frames":3},"frames":[
    {"frame":0,"faps":{"3":120},"viseme":[1,10,63,0]},
    {"frame":1,"faps":{},"expression":[1,40,6,20,0,0]},
    {"frame":2,"faps":{"3":200,"31":40,"32":40},"viseme":[10,0,32,1],"expression":[6,63,0,0,1,0]}]}
    "#);
}

#[test]
fn fixtures_survive_fap_json_fap() {
    let dir = tempfile::tempdir().expect("temp dir");
    for path in fixtures("fap") {
        let p = rel(&path);
        let json = dir.path().join("x.json");
        let back = dir.path().join("x.fap");
        let j = json.display().to_string();
        let b = back.display().to_string();
        let r = run("fap-convert", &[&p, "-o", &j], None);
        assert_eq!(r.code, 0, "{p}: {}", r.stderr);
        // JSON keeps the dialect's FAP 1/2 form, so write back in the same dialect.
        let dialect = p
            .rsplit('/')
            .next()
            .and_then(|n| n.rsplit_once('_'))
            .map(|(d, _)| d.replace('_', "-"))
            .expect("dialect prefix");
        let r = run(
            "fap-convert",
            &[&j, "-o", &b, "--to", &dialect, "--comments"],
            None,
        );
        assert_eq!(r.code, 0, "{p}: {}", r.stderr);
        let again = run("fap-convert", &[&b, "--to", "json"], None);
        let first = std::fs::read_to_string(&json).expect("json written");
        // .fap output renumbers frames from 0 (VREng's start at 1); everything else is kept.
        assert_eq!(
            without_frame_numbers(&again.stdout),
            without_frame_numbers(&first),
            "{p}"
        );
    }
}

fn without_frame_numbers(json: &str) -> serde_json::Value {
    let mut doc: serde_json::Value = serde_json::from_str(json).expect("JSON");
    for frame in doc["frames"].as_array_mut().expect("frames") {
        frame.as_object_mut().expect("object").remove("frame");
    }
    doc
}

#[test]
fn vreng_frames_are_renumbered_from_zero_for_xface() {
    let r = run("fap-convert", &["fixtures/fap/vreng_001.fap"], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let lines: Vec<&str> = r.stdout.lines().collect();
    assert_eq!(lines[0], "2.0 eyes.fap 2 2");
    assert!(
        lines[2].starts_with("0 ") && lines[4].starts_with("1 "),
        "{}",
        r.stdout
    );
    let v = run(
        "fap-validate",
        &["--dialect", "xface", "-"],
        Some(r.stdout.as_bytes()),
    );
    assert_eq!(v.code, 0, "{}", v.stdout);
}

#[test]
fn resampling_and_frame_ranges() {
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_001.fap", "--fps", "50", "--to", "json"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).expect("json");
    assert_eq!(doc["header"]["fps"], 50);
    assert_eq!(doc["frames"].as_array().map(Vec::len), Some(20));
    assert_eq!(
        doc["frames"][1]["faps"]["3"], 30,
        "halfway between 0 and 60"
    );
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_001.fap", "--frames", "3..5"],
        None,
    );
    assert_eq!(r.code, 0);
    assert!(
        r.stdout.starts_with("2.1 jaw_open_close 25 3\n"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout
            .lines()
            .nth(2)
            .is_some_and(|l| l.starts_with("0 260 ")),
        "{}",
        r.stdout
    );
    assert!(r.stderr.is_empty(), "{}", r.stderr);
}

#[test]
fn fill_copies_missing_counterparts() {
    let mask = (1..=68)
        .map(|i| if i == 5 || i == 31 { "1" } else { "0" })
        .collect::<Vec<_>>()
        .join(" ");
    let text = format!("2.1 fill 25 1\n{mask}\n0 -46 40\n");
    let r = run(
        "fap-convert",
        &["-", "--fill", "--to", "json"],
        Some(text.as_bytes()),
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout
            .contains(r#""faps":{"5":-46,"31":40,"32":40,"52":-46}"#),
        "{}",
        r.stdout
    );
    let r = run(
        "fap-convert",
        &["-", "--fill", "xface", "--to", "json"],
        Some(text.as_bytes()),
    );
    assert!(
        r.stdout.contains(r#""faps":{"5":-46,"31":40,"52":-46}"#),
        "Xface fills no sides: {}",
        r.stdout
    );
}

#[test]
fn fractional_values_are_kept_with_a_note() {
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_old_001.fap", "--to", "xface-old"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("-154.8"), "{}", r.stdout);
    assert!(r.stderr.contains("not whole numbers"), "{}", r.stderr);
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_old_001.fap",
            "--to",
            "xface-old",
            "--values",
            "int",
        ],
        None,
    );
    assert!(
        r.stdout.contains("-155") && r.stderr.is_empty(),
        "{}{}",
        r.stdout,
        r.stderr
    );
}

#[test]
fn invalid_input_exits_1_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out.fap");
    std::fs::write(&out, "keep me").expect("write");
    let o = out.display().to_string();
    let r = run(
        "fap-convert",
        &["fixtures/bad/values_004_err.fap", "-o", &o],
        None,
    );
    assert_eq!(r.code, 1);
    assert!(
        r.stderr
            .starts_with("fap-convert: fixtures/bad/values_004_err.fap:3:3: "),
        "{}",
        r.stderr
    );
    assert_eq!(
        std::fs::read_to_string(&out).expect("still there"),
        "keep me",
        "an existing file is not clobbered"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).expect("dir").collect();
    assert_eq!(leftovers.len(), 1, "no temporary file is left behind");
    // A stream the target cannot hold: nothing on standard output either.
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_002.fap", "--to", "greta"],
        None,
    );
    assert_eq!(r.code, 1);
    assert!(r.stdout.is_empty(), "{}", r.stdout);
    assert!(
        r.stderr.contains("greta dialect cannot write")
            && r.stderr
                .contains("fap-convert: fixtures/fap/xface_002.fap: cannot convert: "),
        "the input is named: {}",
        r.stderr
    );
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_002.fap",
            "--to",
            "greta",
            "--drop-high-level",
        ],
        None,
    );
    assert_eq!(r.code, 0);
}

#[test]
fn io_and_usage_errors_exit_2() {
    assert_eq!(run("fap-convert", &["no/such.fap"], None).code, 2);
    assert_eq!(
        run(
            "fap-convert",
            &["fixtures/fap/xface_001.fap", "-o", "/no/such/dir/x.fap"],
            None
        )
        .code,
        2
    );
    assert_eq!(
        run(
            "fap-convert",
            &["fixtures/fap/xface_001.fap", "--fps", "-3"],
            None
        )
        .code,
        2
    );
    assert_eq!(
        run(
            "fap-convert",
            &["fixtures/fap/xface_001.fap", "--frames", "9..2"],
            None
        )
        .code,
        2
    );
    assert_eq!(run("fap-convert", &[], None).code, 2);
}

#[test]
fn a_closed_pipe_is_not_an_error() {
    // A large output into a reader that stops after a few bytes (`| head -c 100`).
    let mask = "0 0 ".to_owned() + &"1 ".repeat(65) + "1";
    let values: String = (3..=68).map(|v| format!(" {v}")).collect();
    let mut text = String::from("2.1 big 25 20000\n");
    for i in 0..20000 {
        text.push_str(&mask);
        text.push('\n');
        text.push_str(&i.to_string());
        text.push_str(&values);
        text.push('\n');
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let input = dir.path().join("big.fap");
    std::fs::write(&input, text).expect("write");
    let mut child = Command::new(bin("fap-convert"))
        .args([input.to_str().expect("utf8"), "--to", "json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let mut head = [0u8; 100];
    child
        .stdout
        .take()
        .expect("stdout")
        .read_exact(&mut head)
        .expect("some output");
    let out = child.wait_with_output().expect("ends");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn third_party_files_convert_losslessly() {
    let Some(dir) = third_party("") else { return };
    let tmp = tempfile::tempdir().expect("temp dir");
    for name in [
        "anger",
        "beg",
        "disgust",
        "fear",
        "happy-for",
        "hate",
        "joy",
        "pride",
    ] {
        let src = dir.join(format!("xface/faps/{name}.fap"));
        let s = src.display().to_string();
        let json = tmp.path().join(format!("{name}.json"));
        let back = tmp.path().join(format!("{name}.fap"));
        assert_eq!(
            run(
                "fap-convert",
                &[&s, "-o", json.to_str().expect("utf8")],
                None
            )
            .code,
            0
        );
        let r = run(
            "fap-convert",
            &[
                json.to_str().expect("utf8"),
                "--to",
                "xface-exact",
                "-o",
                back.to_str().expect("utf8"),
            ],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(
            std::fs::read(&src).expect("src") == std::fs::read(&back).expect("back"),
            "{name}: .fap -> JSON -> xface-exact is not byte-identical"
        );
    }
    for rel in [
        "crystal-ttvs/Expression/basic_emotion.fap",
        "crystal-ttvs/Expression/interpolation_emot.fap",
        "crystal-ttvs/Expression/7_basic_emotion.fap",
    ] {
        let src = dir.join(rel).display().to_string();
        let a = run("fap-convert", &[&src, "--to", "json"], None);
        assert_eq!(a.code, 0, "{rel}: {}", a.stderr);
        let fap = run(
            "fap-convert",
            &["-", "--comments"],
            Some(a.stdout.as_bytes()),
        );
        assert_eq!(fap.code, 0, "{rel}: {}", fap.stderr);
        let b = run(
            "fap-convert",
            &["-", "--to", "json"],
            Some(&fap.stdout_bytes),
        );
        assert_eq!(
            a.stdout, b.stdout,
            "{rel}: JSON -> .fap -> JSON changed the values"
        );
    }
}

#[test]
fn fdp_files_are_rewritten_losslessly_or_canonically() {
    let r = run("fap-convert", &["fixtures/face/grid.fdp"], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        r.stdout,
        std::fs::read_to_string(crate::util::root().join("fixtures/face/grid.fdp"))
            .expect("fixture")
    );
    let r = run("fap-convert", &["fixtures/bad/fdp_fdp_missing.fdp"], None);
    assert_eq!(r.code, 2);
    let r = run(
        "fap-convert",
        &["fixtures/bad/fdp_version_001_err.fdp", "-o", "/dev/null"],
        None,
    );
    assert_eq!(r.code, 1);
    assert!(
        r.stderr
            .contains("fixtures/bad/fdp_version_001_err.fdp:4:20: the file version is `0.3`"),
        "{}",
        r.stderr
    );
    let Some(dir) = third_party("") else { return };
    for rel in ["xface/alice/alice.fdp", "crystal-ttvs/Song/song.fdp"] {
        let src = dir.join(rel);
        let s = src.to_str().expect("utf8");
        let same = run("fap-convert", &[s], None);
        assert!(
            same.stdout_bytes == std::fs::read(&src).expect("read"),
            "{rel}: not byte-identical"
        );
        let canonical = run("fap-convert", &[s, "--canonical"], None);
        assert_eq!(canonical.code, 0);
        let again = run(
            "fap-convert",
            &["-", "--canonical"],
            Some(&canonical.stdout_bytes),
        );
        assert_eq!(
            again.stdout, canonical.stdout,
            "{rel}: the canonical form is a fixed point"
        );
    }
    let alice = dir.join("xface/alice/alice.fdp");
    let canonical = run(
        "fap-convert",
        &[alice.to_str().expect("utf8"), "--canonical"],
        None,
    );
    assert!(
        canonical.stdout_bytes == std::fs::read(&alice).expect("read"),
        "XFaceEd's own file is already canonical"
    );
}

#[test]
fn retargeting_between_faces_scales_by_the_fapu_ratio() {
    let dir = tempfile::tempdir().expect("temp dir");
    let big = dir.path().join("big.fdp");
    let fdp = std::fs::read_to_string(crate::util::root().join("fixtures/face/grid.fdp"))
        .expect("fixture")
        .replace("MNS0=\"10\"", "MNS0=\"20\"");
    std::fs::write(&big, fdp).expect("write");
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_001.fap",
            "--scale-from",
            "fixtures/face/grid.fdp",
            "--scale-to",
            big.to_str().expect("utf8"),
            "--to",
            "json",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).expect("json");
    // FAP 3 is in MNS: 60 on a face with MNS0 10 is 30 on one with MNS0 20.
    assert_eq!(doc["frames"][1]["faps"]["3"], 30);
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_001.fap",
            "--scale-from",
            "fixtures/face/grid.fdp",
        ],
        None,
    );
    assert_eq!(r.code, 2, "--scale-from needs --scale-to");
}

#[test]
fn vreng_output_and_exact_values() {
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_old_001.fap",
            "--to",
            "vreng",
            "--values",
            "exact",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("-154.8") && r.stderr.is_empty(),
        "{}{}",
        r.stdout,
        r.stderr
    );
    let back = run(
        "fap-validate",
        &["--dialect", "vreng", "-"],
        Some(r.stdout.as_bytes()),
    );
    assert_eq!(back.code, 0, "{}", back.stdout);
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_001.fap", "--to", "csv", "--frames", "2"],
        None,
    );
    assert_eq!(r.code, 0);
    assert_eq!(
        r.stdout.lines().count(),
        2,
        "a header and the one selected frame"
    );
}

#[test]
fn flags_that_do_not_apply_to_the_input_are_usage_errors() {
    for (args, says) in [
        (
            vec!["fixtures/face/grid.fdp", "--to", "json"],
            "--to applies to FAP streams",
        ),
        (
            vec!["fixtures/face/grid.fdp", "--fps", "50"],
            "--fps applies to FAP streams",
        ),
        (
            vec!["fixtures/fap/xface_001.fap", "--canonical"],
            "--canonical applies to face definitions",
        ),
    ] {
        let r = run("fap-convert", &args, None);
        assert_eq!(r.code, 2, "{args:?}");
        assert!(
            r.stderr.contains(says) && r.stdout.is_empty(),
            "{args:?}: {}",
            r.stderr
        );
    }
}

#[test]
fn files_convert_a_frame_at_a_time_to_the_same_bytes_as_whole_input() {
    // A file is converted in two streaming passes; standard input is read whole. Both give
    // the same output and the same messages, for every fixture, form and edit.
    let dir = tempfile::tempdir().expect("temp dir");
    let json = dir.path().join("xface_001.json");
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_001.fap",
            "--to",
            "json",
            "-o",
            json.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut inputs: Vec<String> = fixtures("fap").iter().map(|p| rel(p)).collect();
    inputs.extend(fixtures("warn").iter().map(|p| rel(p)));
    inputs.push(json.to_str().expect("utf-8").to_owned());
    // Frames out of order: the streaming pass finds it and falls back to sorting whole.
    let unsorted = dir.path().join("unsorted.fap");
    let mask = format!("0 0 1{}", " 0".repeat(65));
    std::fs::write(
        &unsorted,
        format!("2.1 unsorted 25 3\n{mask}\n0 10\n{mask}\n2 30\n{mask}\n1 20\n"),
    )
    .expect("write");
    inputs.push(unsorted.to_str().expect("utf-8").to_owned());
    let edits: [&[&str]; 7] = [
        &["--to", "xface"],
        &["--to", "xface-exact"],
        &["--to", "json"],
        &["--to", "csv", "--frames", "1..3"],
        &["--to", "greta", "--fill", "standard"],
        &["--to", "vreng", "--values", "exact"],
        &["--to", "xface-old", "--name", "renamed"],
    ];
    let mut compared = 0;
    for input in &inputs {
        let bytes = std::fs::read(crate::util::root().join(input)).expect("fixture");
        for edit in edits {
            let mut args = vec![input.as_str()];
            args.extend_from_slice(edit);
            let file = run("fap-convert", &args, None);
            let mut args = vec!["-"];
            args.extend_from_slice(edit);
            let whole = run("fap-convert", &args, Some(&bytes));
            assert_eq!(
                file.code, whole.code,
                "{input} {edit:?}: {} / {}",
                file.stderr, whole.stderr
            );
            assert_eq!(file.stdout, whole.stdout, "{input} {edit:?}");
            assert_eq!(
                file.stderr.replace(input.as_str(), "<stdin>"),
                whole.stderr,
                "{input} {edit:?}"
            );
            compared += 1;
        }
    }
    assert!(compared > 50, "{compared}");
}
