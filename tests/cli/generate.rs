//! fap-gen end to end.

use crate::util::{fixtures_ext, rel, root, run, third_party};

#[test]
fn the_paper_sentences_give_streams_fap_validate_accepts() {
    let dir = tempfile::tempdir().expect("temp");
    for f in fixtures_ext("paper", "ssml") {
        let out = dir.path().join("out.fap");
        let trace = dir.path().join("trace.json");
        let p = rel(&f);
        let r = run(
            "fap-gen",
            &[
                &p,
                "-o",
                out.to_str().expect("utf-8"),
                "--trace",
                trace.to_str().expect("utf-8"),
            ],
            None,
        );
        assert_eq!(r.code, 0, "{p}: {}", r.stderr);
        assert!(r.stderr.contains(" syllables, "), "{}", r.stderr);
        let v = run(
            "fap-validate",
            &[out.to_str().expect("utf-8"), "--strict"],
            None,
        );
        assert_eq!(v.code, 0, "{p}: {}", v.stdout);
        let t: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&trace).expect("trace")).expect("json");
        assert_eq!(t["fps"], 25.0);
        assert_eq!(t["mode"], "layered");
        assert!(t["segments"].as_array().is_some_and(|s| s.len() > 4));
        assert!(
            t["segments"][1]["fap"]["3"]["theta_minus"].is_number(),
            "{}",
            t["segments"][1]
        );
    }
}

#[test]
fn stdout_text_pinyin_formats_and_encodings() {
    let a = run("fap-gen", &["--text", "你好", "-q"], None);
    assert_eq!(a.code, 0, "{}", a.stderr);
    assert!(a.stdout.starts_with("2.1 fap-gen 25 "), "{}", a.stdout);
    assert!(a.stderr.is_empty());
    let b = run("fap-gen", &["--text", "ni3 hao3", "--pinyin", "-q"], None);
    assert_eq!(a.stdout, b.stdout, "hanzi and pinyin give the same stream");
    let c = run(
        "fap-gen",
        &["-", "-q", "--format", "json"],
        Some("你好".as_bytes()),
    );
    assert_eq!(c.code, 0);
    assert!(c.stdout.trim_start().starts_with('{'));
    let (gb, _, _) = encoding_rs::GB18030.encode("你好");
    let d = run("fap-gen", &["-", "-q"], Some(&gb));
    assert_eq!(d.stdout, a.stdout, "GB18030 input is detected");
    let long =
        "好久没有见到的老朋友又碰上了，真是太高兴了。听到一个老朋友生病过世了，真是太伤心了。";
    let e1 = run("fap-gen", &["--text", long, "-q", "--seed", "1"], None);
    let e2 = run("fap-gen", &["--text", long, "-q", "--seed", "2"], None);
    assert_ne!(e1.stdout, e2.stdout, "the seed changes the blinks");
    let f = run(
        "fap-gen",
        &["--text", "你好", "-q", "--mode", "layered", "--no-blink"],
        None,
    );
    assert_eq!(f.code, 0);
    let m = run("fap-gen", &["--print-model"], None);
    assert!(m.stdout.contains("[viseme.b]"));
}

#[test]
fn timing_files_drive_the_stream() {
    let dir = tempfile::tempdir().expect("temp");
    let tsv = dir.path().join("t.tsv");
    std::fs::write(&tsv, "0.50\t0.75\ter4\n0.75\t1.00\tba2\n").expect("write");
    let r = run(
        "fap-gen",
        &["--timing", tsv.to_str().expect("utf-8"), "-q"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    // With text, the counts must match.
    let bad = run(
        "fap-gen",
        &["--timing", tsv.to_str().expect("utf-8"), "--text", "你好吗"],
        None,
    );
    assert_eq!(bad.code, 1, "{}", bad.stderr);
    assert!(bad.stderr.contains("must match"), "{}", bad.stderr);
    if let Some(tp) = third_party("") {
        let demo = tp.join("crystal-ttvs/Demo/demoPutonghua.txt");
        let r = run(
            "fap-gen",
            &["--timing", demo.to_str().expect("utf-8")],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(r.stderr.contains("9 syllables"), "{}", r.stderr);
    }
}

#[test]
fn bad_text_is_rejected_at_its_line_and_column() {
    let mut n = 0;
    for ext in ["ssml", "tsv"] {
        for f in fixtures_ext("bad-text", ext) {
            let p = rel(&f);
            let expected = std::fs::read_to_string(f.with_extension("expected")).expect("expected");
            let args: Vec<&str> = if ext == "tsv" {
                vec!["--timing", &p]
            } else {
                vec![&p]
            };
            let r = run("fap-gen", &args, None);
            assert_eq!(r.code, 1, "{p}: {}", r.stderr);
            assert!(
                r.stderr
                    .starts_with(&format!("fap-gen: {p}:{}: ", expected.trim())),
                "{p}: {}",
                r.stderr
            );
            assert!(r.stdout.is_empty());
            n += 1;
        }
    }
    assert!(n >= 10);
    let r = run("fap-gen", &[], None);
    assert_eq!(r.code, 2);
    let r = run("fap-gen", &["no/such/file.ssml"], None);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("no/such/file.ssml"), "{}", r.stderr);
    let _ = root();
}

#[test]
fn model_encoding_timing_format_and_csv_flags_do_what_they_say() {
    let dir = tempfile::tempdir().expect("temp");
    let text = "爸爸妈妈";
    let plain = run("fap-gen", &["--text", text, "-q", "--no-blink"], None);
    assert_eq!(plain.code, 0, "{}", plain.stderr);
    // --model: a model whose b/p/m no longer closes the lips gives another stream.
    let model = run("fap-gen", &["--print-model"], None).stdout;
    let changed = model.replacen("4 = 120, 5 = 140", "4 = 0, 5 = 0", 1);
    assert_ne!(model, changed, "the edit applies");
    let m = dir.path().join("m.toml");
    std::fs::write(&m, &changed).expect("write");
    let r = run(
        "fap-gen",
        &[
            "--text",
            text,
            "-q",
            "--no-blink",
            "--model",
            m.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_ne!(r.stdout, plain.stdout);
    std::fs::write(&m, "version = 1\nleft_silence = [\n").expect("write");
    let bad = run(
        "fap-gen",
        &["--text", text, "--model", m.to_str().expect("utf-8")],
        None,
    );
    assert_eq!(bad.code, 1, "{}", bad.stderr);
    assert!(
        bad.stderr
            .starts_with(&format!("fap-gen: {}:2:", m.display())),
        "{}",
        bad.stderr
    );
    // --encoding: GB18030 bytes named explicitly, and refused as UTF-8.
    let (gb, _, _) = encoding_rs::GB18030.encode(text);
    let g = run(
        "fap-gen",
        &["-", "-q", "--no-blink", "--encoding", "gbk"],
        Some(&gb),
    );
    assert_eq!(g.stdout, plain.stdout);
    let u = run("fap-gen", &["-", "--encoding", "utf-8"], Some(&gb));
    assert_eq!(u.code, 1, "{}", u.stderr);
    // --timing-format tsv for a file whose extension says nothing.
    let t = dir.path().join("t.txt");
    std::fs::write(&t, "0.50\t0.75\ter4\n0.75\t1.00\tba2\n").expect("write");
    let as_crystal = run("fap-gen", &["--timing", t.to_str().expect("utf-8")], None);
    assert_eq!(as_crystal.code, 1, "read as a Crystal file it is not valid");
    let as_tsv = run(
        "fap-gen",
        &[
            "--timing",
            t.to_str().expect("utf-8"),
            "--timing-format",
            "tsv",
            "-q",
        ],
        None,
    );
    assert_eq!(as_tsv.code, 0, "{}", as_tsv.stderr);
    // --format csv: a header row, then one row per frame.
    let csv = run("fap-gen", &["--text", text, "-q", "--format", "csv"], None);
    let n = fap_format::fap::read(plain.stdout_bytes.as_slice())
        .expect("reads")
        .frames
        .len();
    assert_eq!(
        csv.stdout.lines().count(),
        n + 1,
        "{}",
        csv.stdout.lines().next().unwrap_or("")
    );
}

#[test]
fn a_model_whose_blinks_come_faster_than_one_blink_is_refused_at_its_place() {
    // Once the generator's blink schedule stood still at this interval (1e-300 s added to a
    // time of seconds changes nothing) and grew without end.
    let dir = tempfile::tempdir().expect("temp");
    let model = run("fap-gen", &["--print-model"], None).stdout;
    let tiny = model
        .replacen("interval_min_s = 2.0", "interval_min_s = 1e-300", 1)
        .replacen("interval_max_s = 5.0", "interval_max_s = 1e-300", 1);
    assert_ne!(model, tiny, "the edit applies");
    let line = tiny[..tiny.find("interval_min_s = 1e-300").expect("edited")]
        .matches('\n')
        .count()
        + 1;
    let m = dir.path().join("m.toml");
    std::fs::write(&m, &tiny).expect("write");
    let out = dir.path().join("out.fap");
    let r = run(
        "fap-gen",
        &[
            "--text",
            "爸爸妈妈",
            "--model",
            m.to_str().expect("utf-8"),
            "-o",
            out.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.starts_with(&format!(
            "fap-gen: {}:{line}:18: blink.interval_min_s: 1e-300 s is shorter than one blink",
            m.display()
        )),
        "{}",
        r.stderr
    );
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn one_file_named_twice_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().expect("temp");
    let text = dir.path().join("t.ssml");
    std::fs::write(&text, "你好").expect("write");
    let t = text.display().to_string();
    let x = dir.path().join("x.fap").display().to_string();
    let dotted = dir.path().join(".").join("x.fap").display().to_string();
    for (args, says) in [
        (
            vec![t.as_str(), "-o", &x, "--trace", &dotted],
            "-o and --trace",
        ),
        (vec![t.as_str(), "-o", &t], "the input and -o"),
        (
            vec![t.as_str(), "-o", &x, "--timing-out", &x],
            "-o and --timing-out",
        ),
        (vec![t.as_str(), "--trace", &t], "the input and --trace"),
    ] {
        let r = run("fap-gen", &args, None);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
        assert_eq!(
            std::fs::read_to_string(&text).expect("text"),
            "你好",
            "{args:?}"
        );
        assert!(!dir.path().join("x.fap").exists(), "{args:?}");
    }
}

#[test]
fn the_stream_is_the_same_for_any_number_of_frame_threads() {
    // Long enough for several batches of frames in flight at once, in every form.
    let long =
        "好久没有见到的老朋友又碰上了，真是太高兴了。<expression type=\"sadness\">听到一个老朋友生病过世了，真是太伤心了。</expression>"
            .repeat(30);
    for format in ["fap", "json", "csv"] {
        let outs: Vec<String> = ["1", "2", "3"]
            .iter()
            .map(|jobs| {
                let r = run(
                    "fap-gen",
                    &["-", "-q", "--format", format, "--jobs", jobs],
                    Some(long.as_bytes()),
                );
                assert_eq!(r.code, 0, "{format} --jobs {jobs}: {}", r.stderr);
                r.stdout
            })
            .collect();
        assert!(outs[0].len() > 100_000, "{format}: {} bytes", outs[0].len());
        assert!(outs.windows(2).all(|w| w[0] == w[1]), "{format}");
    }
    let zero = run("fap-gen", &["--text", "你好", "--jobs", "0"], None);
    assert_eq!(zero.code, 2, "{}", zero.stderr);
}
