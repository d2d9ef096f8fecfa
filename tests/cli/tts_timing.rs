//! `fap-gen --timing` with the timings TTS services give (ElevenLabs, Azure, edge-tts,
//! SRT, WebVTT), told apart by their content.

use crate::util::run;

/// The syllables and times of a `--timing-out` TSV.
fn timed(tsv: &str) -> Vec<(String, String, String)> {
    tsv.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            (c[0].to_owned(), c[1].to_owned(), c[2].to_owned())
        })
        .collect()
}

#[test]
fn every_service_format_is_detected_and_times_the_face() {
    let dir = tempfile::tempdir().expect("temp");
    for (file, third_start) in [
        ("elevenlabs.json", "0.5800"),
        ("azure.jsonl", "0.5800"),
        ("edge-tts.jsonl", "0.5800"),
        ("words.srt", "0.5800"),
        ("words.vtt", "0.5800"),
    ] {
        let out = dir.path().join("t.tsv");
        let fap = dir.path().join("t.fap");
        let r = run(
            "fap-gen",
            &[
                "--text",
                "今天天气很好。",
                "--timing",
                &format!("fixtures/timing/{file}"),
                "--timing-out",
                out.to_str().expect("utf-8"),
                "-o",
                fap.to_str().expect("utf-8"),
            ],
            None,
        );
        assert_eq!(r.code, 0, "{file}: {}", r.stderr);
        let t = timed(&std::fs::read_to_string(&out).expect("tsv"));
        let syllables: Vec<&str> = t.iter().map(|(_, _, s)| s.as_str()).collect();
        assert_eq!(
            syllables,
            ["jin1", "tian1", "tian1", "qi4", "hen3", "hao3"],
            "{file}"
        );
        assert_eq!(t[0].0, "0.1200", "{file}");
        assert_eq!(t[2].0, third_start, "{file}");
        assert_eq!(t[5].1, "1.6200", "{file}");
        let v = run("fap-validate", &[fap.to_str().expect("utf-8")], None);
        assert_eq!(v.code, 0, "{file}: {}", v.stderr);
    }
}

#[test]
fn a_wrong_count_against_the_text_is_refused() {
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "--timing",
            "fixtures/timing/words.srt",
            "-o",
            "/dev/null",
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("has 2 syllables but"), "{}", r.stderr);
}

#[test]
fn malformed_service_timings_name_line_and_column() {
    let dir = tempfile::tempdir().expect("temp");
    for (name, body, at) in [
        (
            "bad.json",
            "{\"alignment\": {\"characters\": [\"你\"],\n  \"character_start_times_seconds\": [0.1,],\n  \"character_end_times_seconds\": [0.2]}}\n",
            ":2:",
        ),
        (
            "bad.jsonl",
            "{\"AudioOffset\": 1000000, \"Text\": \"你\"}\n{\"AudioOffset\": -5, \"Text\": \"好\"}\n",
            ":2:1:",
        ),
        (
            "bad-edge.jsonl",
            "{\"type\": \"WordBoundary\", \"offset\": 1000000, \"text\": \"你\"}\n",
            ":1:1:",
        ),
        (
            "bad.srt",
            "1\n00:00:00,100 --> 00:00:00,3x0\n你\n",
            ":2:18:",
        ),
        ("bad.vtt", "WEBVTT\n\n00:00.100 -> 00:00.300\n你\n", ":3:1:"),
        ("unknown.json", "{\"words\": []}\n", ":1:1:"),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, body).expect("write");
        let out = dir.path().join("out.fap");
        let r = run(
            "fap-gen",
            &[
                "--timing",
                p.to_str().expect("utf-8"),
                "-o",
                out.to_str().expect("utf-8"),
            ],
            None,
        );
        assert_eq!(r.code, 1, "{name}: {}", r.stderr);
        assert!(
            r.stderr.contains(&format!("{name}{at}")),
            "{name}: expected {at}: {}",
            r.stderr
        );
        assert!(!out.exists(), "{name}: nothing is written");
    }
}

#[test]
fn an_explicit_timing_format_overrides_detection() {
    // Subtitles named .tsv still read as subtitles, and --timing-format srt forces SRT.
    let dir = tempfile::tempdir().expect("temp");
    let p = dir.path().join("words.tsv");
    std::fs::copy("fixtures/timing/words.srt", &p)
        .or_else(|_| std::fs::copy(crate::util::root().join("fixtures/timing/words.srt"), &p))
        .expect("copy");
    let r = run(
        "fap-gen",
        &["--timing", p.to_str().expect("utf-8"), "-o", "/dev/null"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run(
        "fap-gen",
        &[
            "--timing",
            "fixtures/timing/words.vtt",
            "--timing-format",
            "srt",
            "-o",
            "/dev/null",
        ],
        None,
    );
    assert_eq!(r.code, 1, "a VTT header is no SRT cue number: {}", r.stderr);
    assert!(r.stderr.contains("words.vtt:1:1:"), "{}", r.stderr);
}
