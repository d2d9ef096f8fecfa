//! Programs say what they did: no success reported for output that is wrong or went
//! nowhere, no message that says something else happened, no option that silently does
//! nothing, and a live recording that keeps what came before a broken last line.

use std::path::Path;
use std::process::{Command, Stdio};

use fap_format::FapId;
use fap_format::fap::Frame;

use crate::util::{bin, root, run};

/// Runs `program args` through `sh` with `redirect` (such as `>&-`); exit code and stderr.
fn run_sh(program: &str, args: &[&str], redirect: &str) -> (i32, String) {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("exec \"$0\" \"$@\" {redirect}"))
        .arg(bin(program))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .expect("sh runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_closed_standard_output_or_input_is_an_io_error() {
    for (program, args) in [
        ("fap-convert", vec!["fixtures/fap/xface_001.fap"]),
        ("fap-gen", vec!["--text", "你好"]),
        ("fap-gen", vec!["--print-model"]),
        ("fap-validate", vec!["fixtures/fap/xface_001.fap"]),
    ] {
        let (code, err) = run_sh(program, &args, ">&-");
        assert_eq!(code, 2, "{program} {args:?}: {err}");
        assert!(err.contains("standard output"), "{program}: {err}");
    }
    let (code, err) = run_sh("fap-gen", &["-"], "<&-");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("Bad file descriptor"), "{err}");
    let (code, err) = run_sh("fap-gen", &["--stream"], "<&-");
    assert_eq!(code, 2, "{err}");
    // A closed pipe stays success.
    let (code, err) = run_sh("fap-convert", &["fixtures/fap/xface_001.fap"], "| true");
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_cut_off_last_line_keeps_the_live_recording_before_it() {
    let made = run("fap-gen", &["--stream"], Some("你好。\n".as_bytes()));
    assert_eq!(made.code, 0, "{}", made.stderr);
    let lines = made.stdout.lines().count();
    assert!(lines > 5);
    // A producer that died in the middle of its last line.
    let mut cut = made.stdout.clone();
    cut.truncate(cut.trim_end().len() - 20);
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("rec.y4m");
    let r = run(
        "fap-view",
        &["-", "--live", &out.display().to_string(), "--size", "64x64"],
        Some(cut.as_bytes()),
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains(&format!("<stdin>:{lines}:")),
        "the line is named: {}",
        r.stderr
    );
    let y4m = std::fs::read(&out).expect("the recording is kept");
    let frames = y4m.windows(6).filter(|w| w == b"FRAME\n").count();
    assert_eq!(frames, lines - 1, "every frame before the cut one");
    assert!(
        r.stderr.contains(&format!("the {} frames", lines - 1)),
        "{}",
        r.stderr
    );
}

#[test]
fn frame_numbers_that_jump_are_said() {
    // A live recording whose numbers jump and run backwards.
    let text = "{\"frame\":0,\"t\":0.0,\"faps\":{\"3\":1}}\n{\"frame\":1,\"t\":0.04,\"faps\":{\"3\":2}}\n{\"frame\":9,\"t\":0.36,\"faps\":{\"3\":3}}\n{\"frame\":4,\"t\":0.16,\"faps\":{\"3\":4}}\n";
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("rec.y4m").display().to_string();
    let r = run(
        "fap-view",
        &["-", "--live", &out, "--size", "32x32"],
        Some(text.as_bytes()),
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("jump or run backwards 2 time(s) (the first from 1 to 9)"),
        "{}",
        r.stderr
    );
    // A whole stream with a gap and frames out of order.
    let fap = dir.path().join("gappy.json");
    std::fs::write(
        &fap,
        "{\"header\":{\"version\":\"2.1\",\"name\":\"g\",\"fps\":25,\"frames\":3},\"frames\":[\n{\"frame\":5,\"faps\":{\"3\":1}},\n{\"frame\":0,\"faps\":{\"3\":2}},\n{\"frame\":1,\"faps\":{\"3\":3}}]}",
    )
    .expect("write");
    let png = dir.path().join("p.png").display().to_string();
    let r = run(
        "fap-view",
        &[&fap.display().to_string(), "--plot", "3", "-o", &png],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("not in order of number"), "{}", r.stderr);
    assert!(
        r.stderr.contains("3 frames missing, the first from 1 to 5"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_gap_too_long_to_fill_is_said() {
    let dir = tempfile::tempdir().expect("temp");
    let json = dir.path().join("g.json");
    std::fs::write(
        &json,
        "{\"header\":{\"version\":\"2.1\",\"name\":\"g\",\"fps\":25,\"frames\":2},\"frames\":[\n{\"frame\":0,\"faps\":{\"3\":1}},\n{\"frame\":200000,\"faps\":{\"3\":2}}]}",
    )
    .expect("write");
    let j = json.display().to_string();
    let r = run("fap-convert", &[&j], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "1 gaps between frame numbers were longer than 100000 frames and were closed up"
        ),
        "{}",
        r.stderr
    );
    // The same through standard input (the whole-input path).
    let bytes = std::fs::read(&json).expect("read");
    let r = run("fap-convert", &["-"], Some(&bytes));
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("were closed up"), "{}", r.stderr);
}

#[test]
fn frames_past_the_end_are_refused_as_fap_view_does() {
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_001.fap", "--frames", "200..300"],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "--frames 200..300 chooses no frame: the stream's frames are numbered 0 to 9"
        ),
        "{}",
        r.stderr
    );
    assert!(r.stdout.is_empty());
    let bytes = std::fs::read(root().join("fixtures/fap/xface_001.fap")).expect("read");
    let r = run("fap-convert", &["-", "--frames", "200..300"], Some(&bytes));
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("chooses no frame"), "{}", r.stderr);
}

#[test]
fn options_that_cannot_act_are_refused() {
    for args in [
        vec!["fixtures/fap/xface_001.fap", "--fps", "1e-300"],
        vec![
            "fixtures/fap/xface_001.fap",
            "--to",
            "fba",
            "--intra-every",
            "0",
        ],
    ] {
        let r = run("fap-convert", &args, None);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stdout.is_empty(), "{args:?}");
    }
    for flag in ["--realtime", "--stream-trace"] {
        let r = run("fap-gen", &["--text", "你好", flag], None);
        assert_eq!(r.code, 2, "{flag}: {}", r.stderr);
        assert!(r.stderr.contains("--stream"), "{flag}: {}", r.stderr);
    }
}

/// One rule for frame rates (`fap_format::FrameRate`): every program given, reading or
/// inferring a rate outside 0.001 to 1000 frames a second refuses it with the same words.
#[test]
fn every_program_refuses_the_same_frame_rates_the_same_way() {
    let said = "the frame rate 1e-300 is not from 0.001 to 1000 frames a second";
    for (program, args) in [
        (
            "fap-convert",
            vec!["fixtures/fap/xface_001.fap", "--fps", "1e-300"],
        ),
        ("fap-gen", vec!["--text", "你好", "--fps", "1e-300"]),
        ("fap-gen", vec!["--stream", "--fps", "1e-300"]),
    ] {
        let r = run(program, &args, None);
        assert_eq!(r.code, 2, "{program} {args:?}: {}", r.stderr);
        assert!(r.stderr.contains(said), "{program} {args:?}: {}", r.stderr);
        assert!(r.stdout.is_empty(), "{program} {args:?}");
    }
    // A stream at that rate is read (a .fap header holds any positive rate), but not played.
    let dir = tempfile::tempdir().expect("temp");
    let mask = "0 0 1".to_owned() + &" 0".repeat(65);
    let slow = dir.path().join("slow.fap");
    std::fs::write(
        &slow,
        format!("2.1 slow 1e-300 2\n{mask}\n0 10\n{mask}\n1 20\n"),
    )
    .expect("write");
    let gif = dir.path().join("a.gif");
    let r = run(
        "fap-view",
        &[
            slow.to_str().expect("utf-8"),
            "-o",
            gif.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains(said), "{}", r.stderr);
    assert!(!gif.exists());
    // Both bounds are in, for the generator as for the converter; words are refused too.
    for fps in ["0.001", "1000"] {
        let r = run(
            "fap-gen",
            &["--text", "你", "--fps", fps, "-o", "/dev/null"],
            None,
        );
        assert_eq!(r.code, 0, "{fps}: {}", r.stderr);
        let r = run(
            "fap-convert",
            &[
                "fixtures/fap/xface_001.fap",
                "--fps",
                fps,
                "-o",
                "/dev/null",
            ],
            None,
        );
        assert_eq!(r.code, 0, "{fps}: {}", r.stderr);
    }
    let r = run("fap-gen", &["--text", "你", "--fps", "fast"], None);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("`fast` is not a number (a frame rate is a number from 0.001 to 1000"),
        "{}",
        r.stderr
    );
}

#[test]
fn quiet_hides_the_summary_not_the_warnings() {
    let r = run("fap-gen", &["--text", "你好hello", "-q"], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("warning: `hello` is not Chinese"),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("syllables,"), "no summary: {}", r.stderr);
}

#[test]
fn a_fallback_to_gb18030_is_said() {
    let dir = tempfile::tempdir().expect("temp");
    let text = dir.path().join("t.txt");
    let mut bytes = "你好\n".as_bytes().to_vec();
    bytes.extend([0xB0, 0xA1]);
    std::fs::write(&text, bytes).expect("write");
    let r = run("fap-gen", &[&text.display().to_string(), "-q"], None);
    assert!(
        r.stderr.contains("t.txt:2:1: warning: the text is not UTF-8 from here on (byte 7), so all of it was read as GB18030"),
        "{}",
        r.stderr
    );
}

#[test]
fn ssml_that_would_say_nothing_or_a_bad_character_is_refused() {
    for (text, expected) in [
        ("你&#0;好", "1:2: `&#0;` is not a character XML allows"),
        (
            "你&#99999999999;好",
            "1:2: `&#99999999999;` is not a character XML allows",
        ),
        (
            "<speak><phoneme ph=\"\">你好</phoneme></speak>",
            "`<phoneme>` needs `ph=",
        ),
    ] {
        let r = run("fap-gen", &["--text", text], None);
        assert_eq!(r.code, 1, "{text}: {}", r.stderr);
        assert!(r.stderr.contains(expected), "{text}: {}", r.stderr);
    }
}

#[test]
fn an_element_never_closed_in_a_stream_was_said_and_is_reported_so() {
    let r = run(
        "fap-gen",
        &["--stream"],
        Some("<expression type=\"joy\">你好\n".as_bytes()),
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("never closed (its text was said"),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("skipped"), "{}", r.stderr);
    assert!(r.stdout.lines().count() > 5, "the text was said");
}

#[test]
fn a_timing_file_may_start_with_a_byte_order_mark() {
    let dir = tempfile::tempdir().expect("temp");
    let tsv = dir.path().join("t.tsv");
    std::fs::write(&tsv, "\u{feff}0.1 0.3 ni3\n0.3 0.6 hao3\n").expect("write");
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "--timing",
            &tsv.display().to_string(),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    std::fs::write(&tsv, "\u{feff}x 0.3 ni3\n").expect("write");
    let r = run(
        "fap-gen",
        &["--text", "你", "--timing", &tsv.display().to_string()],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(!r.stderr.contains('\u{feff}'), "{:?}", r.stderr);
    assert!(
        r.stderr.contains("t.tsv:1:1: the start `x`"),
        "{}",
        r.stderr
    );
}

#[test]
fn random_bytes_given_to_live_are_invalid_content() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("rec.y4m").display().to_string();
    let noise: Vec<u8> = (0u32..4096)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    let r = run("fap-view", &["-", "--live", &out], Some(&noise));
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(!r.stderr.contains("is a whole stream"), "{}", r.stderr);
    assert!(!Path::new(&out).exists());
}

#[test]
fn an_fba_whose_rate_changes_gets_a_warning() {
    let frames: Vec<Frame> = (0..10)
        .map(|i| {
            let mut f = Frame::new(i);
            f.set(FapId::OPEN_JAW, i as f32 * 10.0).expect("low-level");
            f
        })
        .collect();
    let opts = fap_format::fba::EncodeOptions::default();
    let a = fap_format::fba::encode(&frames, 25.0, &opts).expect("encodes");
    let b = fap_format::fba::encode(&frames, 30.0, &opts).expect("encodes");
    // The first stream without its end code, then the second's planes.
    let mut bytes = a.bytes[..a.bytes.len() - 4].to_vec();
    bytes.extend_from_slice(&b.bytes[4..]);
    let dir = tempfile::tempdir().expect("temp");
    let path = dir.path().join("two.fba");
    std::fs::write(&path, bytes).expect("write");
    let r = run("fap-validate", &[&path.display().to_string()], None);
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(
        r.stdout
            .contains("the frame rate changes from 25 to 30 fps"),
        "{}",
        r.stdout
    );
    assert!(r.stdout.contains("1 warning"), "{}", r.stdout);
}

#[test]
fn live_diagnostics_come_out_in_input_order() {
    let mut input = Vec::new();
    for k in 0..20 {
        if k % 2 == 0 {
            input.extend_from_slice(format!("你好hello{k}\n").as_bytes());
        } else {
            input.extend_from_slice(b"\xff\xfe\n");
        }
    }
    let r = run("fap-gen", &["--stream"], Some(&input));
    assert_eq!(r.code, 1, "{}", r.stderr);
    let lines: Vec<u32> = r
        .stderr
        .lines()
        .filter_map(|l| l.strip_prefix("fap-gen: <stdin>:"))
        .filter_map(|l| l.split(':').next()?.parse().ok())
        .collect();
    // Every one of the 20 lines is reported: the ten that are not UTF-8 as such, and the
    // ten others with a warning for `hello`, which is not Chinese and is not read.
    assert_eq!(lines.len(), 20, "{}", r.stderr);
    assert!(
        lines.windows(2).all(|w| w[0] < w[1]),
        "{lines:?}\n{}",
        r.stderr
    );
}
