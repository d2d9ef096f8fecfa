//! All four programs over the malformed fixtures: no panic (exit 101 never happens; the
//! runner checks), the documented exit code, a message naming the file, and nothing
//! written to the output path.

use crate::util::{fixtures_ext, rel, run};

#[test]
fn every_program_rejects_every_bad_fixture_cleanly() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    let o = out.to_str().expect("utf-8");
    let mut n = 0;
    let mut check = |prog: &str, args: &[&str], file: &str| {
        let r = run(prog, args, None);
        assert_eq!(r.code, 1, "{prog} {args:?}: {}{}", r.stdout, r.stderr);
        assert!(
            r.stderr.contains(file) || r.stdout.contains(file),
            "{prog} {args:?} does not name {file}: {}{}",
            r.stdout,
            r.stderr
        );
        assert!(
            std::fs::read_dir(dir.path()).expect("dir").next().is_none(),
            "{prog} {args:?} left output behind"
        );
        n += 1;
    };
    for f in fixtures_ext("bad", "fap") {
        let p = rel(&f);
        check("fap-validate", &[&p], &p);
        check("fap-convert", &[&p, "-o", &format!("{o}.fap")], &p);
        check("fap-view", &[&p, "-o", &format!("{o}.png")], &p);
    }
    for f in fixtures_ext("bad", "fdp") {
        let p = rel(&f);
        // fap-convert rewrites an .fdp losslessly whatever it says (only fap-validate
        // judges its content), so the face-definition fixtures go to fap-validate.
        check("fap-validate", &[&p], &p);
    }
    for f in fixtures_ext("bad", "wrl") {
        let p = rel(&f);
        check("fap-validate", &[&p], &p);
    }
    for f in fixtures_ext("bad-text", "ssml") {
        let p = rel(&f);
        check(
            "fap-gen",
            &[
                &p,
                "-o",
                &format!("{o}.fap"),
                "--trace",
                &format!("{o}.json"),
            ],
            &p,
        );
    }
    assert!(n > 150, "{n}");
}

#[test]
fn a_closed_pipe_is_not_an_error() {
    // Reading only the first bytes of the output closes the pipe early.
    use std::io::Read as _;
    use std::process::{Command, Stdio};
    for (prog, args) in [
        (
            "fap-gen",
            vec![
                "--text",
                "好久没有见到的老朋友又碰上了真是太高兴了好久没有见到的老朋友又碰上了真是太高兴了",
                "-q",
            ],
        ),
        (
            "fap-convert",
            vec!["fixtures/fap/xface_001.fap", "--to", "json"],
        ),
    ] {
        let mut child = Command::new(crate::util::bin(prog))
            .args(&args)
            .current_dir(crate::util::root())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starts");
        let mut first = [0u8; 16];
        let mut stdout = child.stdout.take().expect("stdout");
        let _ = stdout.read(&mut first);
        drop(stdout);
        let out = child.wait_with_output().expect("ends");
        assert_eq!(
            out.status.code(),
            Some(0),
            "{prog}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// Sends SIGINT, SIGTERM or SIGHUP to a running program once its temporary output exists;
/// it must exit 128 + the signal and leave nothing behind.
#[test]
fn an_interrupt_removes_what_was_being_written() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let work = tempfile::tempdir().expect("temp");
    let fap = work.path().join("long.fap");
    let text = "好久没有见到的老朋友又碰上了，真是太高兴了。".repeat(20);
    let r = run(
        "fap-gen",
        &["--text", &text, "-q", "-o", fap.to_str().expect("utf-8")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    for (out_name, signal, status) in [
        ("anim.gif", "INT", 130),
        ("frames", "INT", 130),
        ("term.gif", "TERM", 143),
        ("hup.y4m", "HUP", 129),
    ] {
        let outdir = tempfile::tempdir().expect("temp");
        let out = outdir.path().join(out_name);
        let mut child = Command::new(crate::util::bin("fap-view"))
            .args([
                fap.to_str().expect("utf-8"),
                "-o",
                out.to_str().expect("utf-8"),
                "--size",
                "256x256",
                "-q",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starts");
        // Wait until the temporary output exists (rendering has begun).
        let deadline = Instant::now() + Duration::from_secs(60);
        while std::fs::read_dir(outdir.path())
            .expect("dir")
            .next()
            .is_none()
        {
            assert!(Instant::now() < deadline, "no temporary output appeared");
            assert!(
                child.try_wait().expect("wait").is_none(),
                "{out_name}: finished before the interrupt"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(200));
        let kill = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(kill.success());
        let done = child.wait_with_output().expect("ends");
        assert_eq!(
            done.status.code(),
            Some(status),
            "{out_name}: {}",
            String::from_utf8_lossy(&done.stderr)
        );
        let left: Vec<_> = std::fs::read_dir(outdir.path()).expect("dir").collect();
        assert!(left.is_empty(), "{out_name}: {left:?} left behind");
    }
}

/// Options that used to be skipped silently or said the wrong thing.
#[test]
fn options_either_work_or_say_why_not() {
    let dir = tempfile::tempdir().expect("temp");
    let d = |n: &str| dir.path().join(n).display().to_string();
    // A frame rate near zero: resampling and animating refuse it, clearly.
    let mask = "0 0 1".to_owned() + &" 0".repeat(65);
    let slow = format!("2.1 slow 0.000004 2\n{mask}\n0 10\n{mask}\n1 20\n");
    std::fs::write(d("slow.fap"), slow).expect("write");
    let r = run("fap-convert", &[&d("slow.fap"), "--fps", "25"], None);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("--fps 25: 2 frames at 0.000004 fps would become more than 10000000 frames")
            && r.stdout.is_empty(),
        "{}",
        r.stderr
    );
    for out in ["a.gif", "a.y4m", "a.apng"] {
        let r = run(
            "fap-view",
            &[&d("slow.fap"), "-o", &d(out), "--size", "16x16"],
            None,
        );
        assert_eq!(r.code, 1, "{out}: {}", r.stderr);
        assert!(r.stderr.contains("frame rate 0.000004"), "{}", r.stderr);
        assert!(!dir.path().join(out).exists());
    }
    // --plot draws a PNG, each FAP once however often it is named.
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--plot",
            "3,4",
            "-o",
            &d("p.gif"),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains(".png"), "{}", r.stderr);
    let many = vec!["3"; 60_000].join(",");
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--plot",
            &many,
            "-o",
            &d("p.png"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let once = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--plot",
            "3",
            "-o",
            &d("q.png"),
        ],
        None,
    );
    assert_eq!(once.code, 0);
    assert_eq!(
        std::fs::read(d("p.png")).expect("p"),
        std::fs::read(d("q.png")).expect("q")
    );
    // --sheet names its own limit.
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--sheet",
            "0x3",
            "-o",
            &d("s.png"),
        ],
        None,
    );
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("1 to 20 columns"), "{}", r.stderr);
    // A sheet too big to hold is refused before anything is drawn.
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--sheet",
            "20x20",
            "--size",
            "819x819",
            "-o",
            &d("s.png"),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("more than one sheet holds"),
        "{}",
        r.stderr
    );
    // A face too small to scale by is refused, not skipped.
    let fdp =
        std::fs::read_to_string(crate::util::root().join("fixtures/face/grid.fdp")).expect("fdp");
    let tiny = regex_free_replace(&fdp, "ES0=\"", "1e-45");
    std::fs::write(d("tiny.fdp"), tiny).expect("write");
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_001.fap",
            "--scale-from",
            "fixtures/face/grid.fdp",
            "--scale-to",
            &d("tiny.fdp"),
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("ES0"), "{}", r.stderr);
    // Bytes that are not text are placed by line and column.
    std::fs::write(d("bad.txt"), b"\xe4\xbd\xa0\xe5\xa5\xbd\n\xe4\xb8\x96\xff").expect("write");
    let r = run("fap-gen", &[&d("bad.txt")], None);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("bad.txt:2:2: the input is not valid"),
        "{}",
        r.stderr
    );
    std::fs::write(d("bad.tsv"), b"0.1 0.2 ni3\n\xff").expect("write");
    let r = run("fap-gen", &["--timing", &d("bad.tsv")], None);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("bad.tsv:2:1: the timing file is not UTF-8"),
        "{}",
        r.stderr
    );
    // A UTF-16 face definition is named as such, not misread.
    let mut u16 = vec![0xFF, 0xFE];
    for unit in fdp.encode_utf16() {
        u16.extend(unit.to_le_bytes());
    }
    std::fs::write(d("u16.fdp"), u16).expect("write");
    let r = run("fap-validate", &[&d("u16.fdp")], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stdout
            .contains("u16.fdp:1:1: error: the file is UTF-16LE"),
        "{}",
        r.stdout
    );
    let r = run("fap-convert", &[&d("u16.fdp")], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("the file is UTF-16LE"), "{}", r.stderr);
    // A missing face file is an I/O error everywhere.
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--face",
            &d("none.fdp"),
            "-o",
            &d("f.png"),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
}

/// `text` with the value of the attribute that starts right after `attr` set to `value`.
fn regex_free_replace(text: &str, attr: &str, value: &str) -> String {
    let start = text.find(attr).expect("attribute") + attr.len();
    let end = start + text[start..].find('"').expect("closing quote");
    format!("{}{value}{}", &text[..start], &text[end..])
}

/// A VRML file of 1 KB whose DEF/USE reuse would expand to 10^9 shapes is refused while
/// it is parsed, before anything is expanded.
#[test]
fn def_use_bombs_are_refused_before_expanding() {
    let dir = tempfile::tempdir().expect("temp");
    let mut text = String::from(
        "#VRML V2.0 utf8\nDEF L0 Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2 -1] } }\n",
    );
    for level in 1..=9 {
        text.push_str(&format!("DEF L{level} Group {{ children ["));
        for _ in 0..10 {
            text.push_str(&format!(" USE L{}", level - 1));
        }
        text.push_str(" ] }\n");
    }
    assert!(text.len() < 1200, "{}", text.len());
    let path = dir.path().join("bomb.wrl");
    std::fs::write(&path, text).expect("write");
    let r = run("fap-validate", &[&path.display().to_string()], None);
    assert_eq!(r.code, 1, "{}{}", r.stdout, r.stderr);
    assert!(r.stdout.contains("DEF/USE reuse expanded"), "{}", r.stdout);
    // Reuse within the limit still works: L0, L1 (10 × L0) and L2 (100 × L0) are 111 shapes.
    let small: String = std::fs::read_to_string(&path)
        .expect("read")
        .lines()
        .take(4)
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&path, small).expect("write");
    let r = run("fap-validate", &[&path.display().to_string()], None);
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(r.stdout.contains("111 triangles"), "{}", r.stdout);
}

/// A missing or corrupt texture is drawn untextured with a warning, and fap-validate
/// --mesh reports it.
#[test]
fn missing_and_corrupt_textures_are_reported() {
    let dir = tempfile::tempdir().expect("temp");
    let face = crate::util::root().join("fixtures/face");
    for f in ["grid.fdp", "grid.wrl"] {
        std::fs::copy(face.join(f), dir.path().join(f)).expect("copy");
    }
    let fdp = dir.path().join("grid.fdp").display().to_string();
    let png = dir.path().join("g.png").display().to_string();
    let d = dir.path().display().to_string();
    for (case, skin) in [("missing", None), ("corrupt", Some(&b"not a bitmap"[..]))] {
        if let Some(bytes) = skin {
            std::fs::write(dir.path().join("skin.bmp"), bytes).expect("write");
        }
        let r = run(
            "fap-view",
            &[
                "fixtures/fap/xface_001.fap",
                "--face",
                &fdp,
                "-o",
                &png,
                "--size",
                "32x32",
            ],
            None,
        );
        assert_eq!(r.code, 0, "{case}: {}", r.stderr);
        assert!(
            r.stderr
                .contains("warning: drawn untextured: texture skin.bmp"),
            "{case}: {}",
            r.stderr
        );
        let v = run("fap-validate", &["--mesh", &d, &fdp], None);
        assert_eq!(v.code, 0, "{case}: {}", v.stdout);
        assert!(
            v.stdout.contains("warning: texture skin.bmp"),
            "{case}: {}",
            v.stdout
        );
    }
}

/// Meshes that used to be accepted: every case is an error with its line and column.
#[test]
fn invalid_meshes_are_refused_with_positions() {
    let dir = tempfile::tempdir().expect("temp");
    let head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let tri = "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 X] } coordIndex [0 1 2 -1] } }\n";
    let cases: Vec<(&str, String, &str)> = vec![
        ("two.obj", format!("{head}f 1 2\n"), "4:1:"),
        ("normals.obj", format!("{head}f 1//1 2//1 3//1\n"), "4:3:"),
        (
            "nan.obj",
            "v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            "1:5:",
        ),
        (
            "huge.obj",
            "v 0 0 1e39\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(),
            "1:7:",
        ),
        (
            "w.obj",
            "v 0 0 0\nv 1 0 0 1e-45\nv 0 1 0\nf 1 2 3\n".into(),
            "2:9:",
        ),
        ("junk.obj", "v 0 0 0\n\u{1}\u{7f}ELF\n".into(), "2:1:"),
        (
            "inf.wrl",
            format!("#VRML V2.0 utf8\n{}", tri.replace('X', "1e309")),
            "2:79:",
        ),
        (
            "huge.wrl",
            format!("#VRML V2.0 utf8\n{}", tri.replace('X', "-1e39")),
            "2:79:",
        ),
    ];
    for (name, text, at) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("write");
        let r = run("fap-validate", &[&path.display().to_string()], None);
        assert_eq!(r.code, 1, "{name}: {}", r.stdout);
        assert!(
            r.stdout.contains(&format!("{name}:{at} error")),
            "{name}: {}",
            r.stdout
        );
    }
}
