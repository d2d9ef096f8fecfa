//! `fap-validate`.

use crate::util::{fixtures, rel, run, third_party};

#[test]
fn good_fixtures_are_valid() {
    for path in fixtures("fap") {
        let p = rel(&path);
        let r = run("fap-validate", &[&p], None);
        assert_eq!(r.code, 0, "{p}: {}", r.stdout);
        assert!(
            r.stdout
                .lines()
                .last()
                .is_some_and(|l| l.starts_with(&format!("{p}: valid ("))),
            "{}",
            r.stdout
        );
    }
}

/// Runs `fap-validate` (with `extra` flags) on a bad fixture and checks that it exits 1 and
/// that its first error is at the position the `.expected` file gives; returns the output.
fn assert_rejected_at_expected_position(path: &std::path::Path, extra: &[&str]) -> String {
    let p = rel(path);
    let expected = std::fs::read_to_string(path.with_extension("expected")).expect("expected file");
    let (pos, _code) = expected.trim().split_once(' ').expect("`line:col code`");
    let mut args = vec![p.as_str()];
    args.extend_from_slice(extra);
    let r = run("fap-validate", &args, None);
    assert_eq!(r.code, 1, "{p} {extra:?}: {}{}", r.stdout, r.stderr);
    let first_error = r
        .stdout
        .lines()
        .find(|l| l.contains(": error: "))
        .unwrap_or_default();
    assert!(
        first_error.starts_with(&format!("{p}:{pos}: error: ")),
        "{p}: {}",
        r.stdout
    );
    r.stdout
}

#[test]
fn every_bad_fixture_is_rejected_at_its_position() {
    let bad = fixtures("bad");
    assert!(bad.len() >= 30);
    for path in bad {
        let p = rel(&path);
        for strict in [false, true] {
            let out = assert_rejected_at_expected_position(
                &path,
                if strict { &["--strict"] } else { &[] },
            );
            assert!(
                out.lines()
                    .last()
                    .is_some_and(|l| l.starts_with(&format!("{p}: invalid ("))),
                "{out}"
            );
            if strict {
                assert_eq!(out.matches(": error: ").count(), 1, "{out}");
            }
        }
    }
}

#[test]
fn warnings_do_not_fail_and_quiet_hides_them() {
    for path in fixtures("warn") {
        let p = rel(&path);
        let r = run("fap-validate", &[&p], None);
        assert_eq!(r.code, 0, "{p}: {}", r.stdout);
        assert!(r.stdout.contains(": warning: "), "{p}: {}", r.stdout);
        let q = run("fap-validate", &["--quiet", &p], None);
        assert_eq!(q.code, 0);
        assert!(!q.stdout.contains(": warning: "), "{}", q.stdout);
        assert_eq!(q.stdout.lines().count(), 1);
    }
}

#[test]
fn reports_every_file_and_exits_with_the_worst_status() {
    let r = run(
        "fap-validate",
        &[
            "fixtures/fap/xface_001.fap",
            "no/such.fap",
            "fixtures/bad/values_003_err.fap",
        ],
        None,
    );
    assert_eq!(r.code, 2, "an unreadable file outranks invalid content");
    insta::assert_snapshot!(r.stdout, @r"
    fixtures/fap/xface_001.fap: valid (xface dialect, 10 frames, 0 warnings)
    no/such.fap: error: cannot read: No such file or directory (os error 2)
    no/such.fap: unreadable
    fixtures/bad/values_003_err.fap:3:3: error: the value of FAP 3 (open_jaw) is `abc`; expected a number
    fixtures/bad/values_003_err.fap: invalid (1 error, 0 warnings)
    ");
    let r = run(
        "fap-validate",
        &[
            "fixtures/fap/xface_001.fap",
            "fixtures/bad/values_003_err.fap",
        ],
        None,
    );
    assert_eq!(r.code, 1);
}

#[test]
fn lenient_by_default_lists_every_error() {
    let mask = (1..=68)
        .map(|i| if i == 3 { "1" } else { "0" })
        .collect::<Vec<_>>()
        .join(" ");
    let text = format!(
        "2.1 clip 25 4\n# note\n{mask}\n0 10\n{mask}\n1 abc\n{mask}\n2 30 40\n{mask}\n2 nan\n"
    );
    let r = run("fap-validate", &["-"], Some(text.as_bytes()));
    assert_eq!(r.code, 1);
    insta::assert_snapshot!(r.stdout, @r"
    <stdin>:2:1: warning: comment line after the start of the file; Xface 1.0 only skips `#` lines at the very top and fails to open this file
    <stdin>:6:3: error: the value of FAP 3 (open_jaw) is `abc`; expected a number
    <stdin>:8:6: error: the value line has 2 value(s) after the frame number; the mask needs 1 (a long line: Xface would read the extra values as the next mask)
    <stdin>:10:3: error: the value of FAP 3 (open_jaw) is `nan`, which is not a finite 32-bit number
    <stdin>: invalid (3 errors, 1 warning)
    ");
}

#[test]
fn json_report() {
    let r = run(
        "fap-validate",
        &[
            "--format",
            "json",
            "fixtures/fap/greta_001.fap",
            "fixtures/bad/frame_001_err.fap",
        ],
        None,
    );
    assert_eq!(r.code, 1);
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON");
    let files = doc["files"].as_array().expect("files");
    assert_eq!(files.len(), 2);
    assert_eq!(files[0]["status"], "valid");
    assert_eq!(files[0]["dialect"], "greta");
    assert_eq!(files[0]["frames"], 2);
    assert_eq!(files[1]["status"], "invalid");
    let d = &files[1]["diagnostics"][0];
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64(), d["code"].as_str()),
        (Some(5), Some(1), Some("frame-out-of-range"))
    );
    assert_eq!(d["severity"], "error");
}

#[test]
fn dialect_flag_checks_against_that_dialect() {
    let r = run(
        "fap-validate",
        &["--dialect", "xface", "fixtures/fap/greta_001.fap"],
        None,
    );
    assert_eq!(r.code, 1);
    assert!(r.stdout.contains("contains spaces"), "{}", r.stdout);
    let r = run(
        "fap-validate",
        &["--dialect", "vreng", "fixtures/fap/vreng_001.fap"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stdout);
}

#[test]
fn usage_errors_exit_2() {
    let r = run("fap-validate", &[], None);
    assert_eq!(r.code, 2);
    let r = run("fap-validate", &["--format", "xml", "a.fap"], None);
    assert_eq!(r.code, 2);
    let r = run("fap-validate", &["fixtures"], None);
    assert_eq!(r.code, 2, "a directory is not a file: {}", r.stdout);
}

#[test]
fn third_party_files_are_valid() {
    let Some(dir) = third_party("") else { return };
    let mut files = Vec::new();
    for sub in ["xface/faps", "crystal-ttvs/Expression", "crystal-ttvs/Fap"] {
        for e in std::fs::read_dir(dir.join(sub)).expect("folder") {
            let p = e.expect("entry").path();
            if p.extension().is_some_and(|x| x == "fap") {
                files.push(p.display().to_string());
            }
        }
    }
    // `ls xface/faps crystal-ttvs/Expression crystal-ttvs/Fap | grep -c '\.fap$'`.
    assert_eq!(files.len(), 12);
    let args: Vec<&str> = files.iter().map(String::as_str).collect();
    let r = run("fap-validate", &args, None);
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert_eq!(r.stdout.matches(": valid (").count(), 12, "{}", r.stdout);
}

#[test]
fn face_definitions_and_meshes() {
    let r = run(
        "fap-validate",
        &[
            "fixtures/face/grid.fdp",
            "fixtures/face/grid.wrl",
            "fixtures/mesh/quad.obj",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stdout);
    insta::assert_snapshot!(r.stdout, @r"
    fixtures/face/grid.fdp: valid (face definition, 3 feature points, 3 influences, 0 warnings)
    fixtures/face/grid.wrl: valid (2 meshes, 28 vertices, 33 triangles, 0 warnings)
    fixtures/mesh/quad.obj: valid (1 mesh, 4 vertices, 2 triangles, 0 warnings)
    ");
    let r = run(
        "fap-validate",
        &["--mesh", "fixtures/face", "fixtures/face/grid.fdp"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(
        r.stdout.contains("checked against 2 meshes (28 vertices)"),
        "{}",
        r.stdout
    );
    // Against meshes it does not match: every bad reference is reported.
    let dir = tempfile::tempdir().expect("temp dir");
    let fdp = std::fs::read_to_string(crate::util::root().join("fixtures/face/grid.fdp"))
        .expect("fixture")
        .replace("index=\"17\"", "index=\"99\"")
        .replace("grid.wrl_0", "nothing");
    let p = dir.path().join("grid.fdp");
    std::fs::write(&p, fdp).expect("write");
    std::fs::copy(
        crate::util::root().join("fixtures/face/grid.wrl"),
        dir.path().join("grid.wrl"),
    )
    .expect("copy");
    let r = run(
        "fap-validate",
        &[
            "--mesh",
            dir.path().to_str().expect("utf8"),
            p.to_str().expect("utf8"),
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stdout);
    assert!(
        r.stdout
            .contains(":28:36: error: vertex 99 does not exist: `grid-FACES` has 25 vertices"),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout
            .contains("error: `affects` names `nothing`, which is no mesh of this face"),
        "{}",
        r.stdout
    );
    // Meshes that are not there: an I/O error.
    let r = run(
        "fap-validate",
        &["--mesh", "fixtures/mesh", "fixtures/face/grid.fdp"],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stdout);
}

#[test]
fn every_bad_fdp_and_wrl_fixture_is_rejected_at_its_position() {
    let dir = crate::util::root().join("fixtures/bad");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("fixtures/bad") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "fdp" || e == "wrl") {
            assert_rejected_at_expected_position(&path, &[]);
            n += 1;
        }
    }
    assert!(n >= 35, "{n}");
}

#[test]
fn the_song_head_validates_against_its_meshes() {
    let Some(dir) = third_party("") else { return };
    let song = dir.join("crystal-ttvs/Song");
    let fdp = song.join("song.fdp").display().to_string();
    let r = run(
        "fap-validate",
        &[
            "--mesh",
            song.to_str().expect("utf8"),
            &fdp,
            song.join("song.WRL").to_str().expect("utf8"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(
        r.stdout.contains(
            "53 feature points, 76 influences, checked against 10 meshes (6379 vertices)"
        ),
        "{}",
        r.stdout
    );
    assert!(
        r.stdout
            .contains("10 meshes, 6379 vertices, 11996 triangles"),
        "{}",
        r.stdout
    );
}

#[test]
fn json_and_live_streams_are_validated_as_what_they_are() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = |name: &str| dir.path().join(name).to_str().expect("utf-8").to_owned();
    let json = path("ok.json");
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_001.fap", "--to", "json", "-o", &json],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run("fap-validate", &[&json], None);
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(
        r.stdout.contains("valid (JSON stream at 25 fps, 10 frames"),
        "{}",
        r.stdout
    );
    let bad = path("bad.json");
    std::fs::write(
        &bad,
        "{\"header\":{\"version\":\"2.1\",\"name\":\"e\",\"fps\":25,\"frames\":1},\n\"frames\":[{\"frame\":0,\"faps\":{\"2\":1}}]}\n",
    )
    .expect("write");
    let r = run("fap-validate", &[&bad], None);
    assert_eq!(r.code, 1);
    assert!(r.stdout.contains("bad.json:2:"), "{}", r.stdout);
    assert!(
        r.stdout.contains("`2` is not a low-level FAP number"),
        "{}",
        r.stdout
    );
    let truncated = path("cut.json");
    std::fs::write(&truncated, "{\"header\":\n").expect("write");
    let r = run("fap-validate", &[&truncated], None);
    assert!(
        r.stdout.contains("cut.json:2:1: error: EOF"),
        "{}",
        r.stdout
    );
    // A live stream, as fap-gen --stream writes it, and a broken line in one.
    let live = run(
        "fap-gen",
        &["--stream", "--stream-trace"],
        Some("你好。\n".as_bytes()),
    );
    let r = run("fap-validate", &["-"], Some(live.stdout.as_bytes()));
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(
        r.stdout.contains("valid (live jsonl stream, "),
        "{}",
        r.stdout
    );
    let broken = format!("{}{{\"frame\":9,\"faps\":{{\"3\":\"x\"}}}}\n", live.stdout);
    let r = run("fap-validate", &["-"], Some(broken.as_bytes()));
    assert_eq!(r.code, 1);
    let line = live.stdout.lines().count() + 1;
    assert!(
        r.stdout.contains(&format!("<stdin>:{line}:1: error:")),
        "{}",
        r.stdout
    );
}
