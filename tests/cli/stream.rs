//! `fap-gen --stream`: through a real pipe, with pauses in the input.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use fap_format::fap::Frame;
use fap_format::fap::live::{Item, LiveReader};

use crate::util::{bin, root, run};

/// A running `fap-gen --stream`: its stdin, and its stdout lines as they arrive.
struct Live {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    lines: mpsc::Receiver<(String, Instant)>,
    got: Vec<(String, Instant)>,
}

impl Live {
    fn start(args: &[&str]) -> Live {
        let mut child = Command::new(bin("fap-gen"))
            .arg("--stream")
            .args(args)
            .current_dir(root())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("fap-gen starts");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send((line, Instant::now())).is_err() {
                    break;
                }
            }
        });
        let stdin = child.stdin.take();
        Live {
            child,
            stdin,
            lines,
            got: Vec::new(),
        }
    }

    fn write(&mut self, text: &str) -> Instant {
        let stdin = self.stdin.as_mut().expect("open stdin");
        stdin.write_all(text.as_bytes()).expect("write");
        stdin.flush().expect("flush");
        Instant::now()
    }

    fn frames_so_far(&self) -> usize {
        self.got
            .iter()
            .filter(|(l, _)| l.starts_with("{\"frame\""))
            .count()
    }

    /// Waits until `n` frames have come (at most `limit`); returns whether they did.
    fn wait_frames(&mut self, n: usize, limit: Duration) -> bool {
        let end = Instant::now() + limit;
        while self.frames_so_far() < n {
            let left = end.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(l) => self.got.push(l),
                Err(_) => return false,
            }
        }
        true
    }

    /// Closes stdin and collects the rest; returns the exit status and stderr.
    fn finish(mut self) -> (i32, String, Vec<(String, Instant)>) {
        drop(self.stdin.take());
        let out = self.child.wait_with_output().expect("fap-gen ends");
        while let Ok(l) = self.lines.recv_timeout(Duration::from_secs(5)) {
            self.got.push(l);
        }
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).into_owned(),
            self.got,
        )
    }
}

fn parse_frames(lines: &[(String, Instant)]) -> Vec<Frame> {
    let text: String = lines.iter().map(|(l, _)| format!("{l}\n")).collect();
    LiveReader::new(text.as_bytes())
        .filter_map(|i| match i.expect("a live line") {
            Item::Frame(f) => Some(f),
            Item::Event(_) => None,
        })
        .collect()
}

fn batch_frames(text: &str) -> Vec<Frame> {
    let r = run("fap-gen", &["--format", "json", "--text", text], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    fap_format::fap::json::from_reader(r.stdout.as_bytes())
        .expect("json")
        .frames
}

const FIRST: &str = "今天天气很好。";
const SECOND: &str = "我们去公园吧。";

#[test]
fn frames_come_as_the_text_does_and_equal_batch_generation() {
    check_live_against_batch(&[]);
    // A lead of the model's lookahead (1.84 s) or more cuts nothing: exactly batch.
    check_live_against_batch(&["--lead", "2"]);
}

/// Feeds two sentences with a pause between through a pipe, in real time with `extra`
/// flags; checks what came when, and the frames against batch generation.
fn check_live_against_batch(extra: &[&str]) {
    let exact = !extra.is_empty();
    let first_alone = batch_frames(FIRST).len();
    let mut args = vec!["--realtime", "--stream-trace"];
    args.extend_from_slice(extra);
    let mut live = Live::start(&args);
    live.write(&format!("{FIRST}\n"));
    // The first sentence's frames, and some rest after them, come before the second
    // sentence is written.
    assert!(
        live.wait_frames(first_alone + 10, Duration::from_secs(20)),
        "only {} frames of the first sentence's {first_alone} came",
        live.frames_so_far()
    );
    let second_written = live.write(&format!("{SECOND}\n"));
    let (code, stderr, lines) = live.finish();
    assert_eq!(code, 0, "{stderr}");
    let before = lines
        .iter()
        .filter(|(l, at)| l.starts_with("{\"frame\"") && *at < second_written)
        .count();
    assert!(
        before > first_alone,
        "{before} frames before the second line"
    );

    // The frames are numbered from 0 without a gap.
    let frames = parse_frames(&lines);
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f.number as usize, k);
    }

    // The rests, and the onsets of the two sentences, from the trace lines.
    let mut pieces: Vec<String> = Vec::new();
    let mut onsets: Vec<f64> = Vec::new();
    let mut in_sentence = false;
    for (l, _) in &lines {
        let Ok(v) = serde_json::from_str::<serde_json::Value>(l) else {
            continue;
        };
        match v["event"].as_str() {
            Some("rest") => {
                let seconds = v["to"].as_f64().expect("to") - v["from"].as_f64().expect("from");
                pieces.push(format!("<break time=\"{seconds}s\"/>"));
                in_sentence = false;
            }
            Some("viseme") if !in_sentence => {
                in_sentence = true;
                onsets.push(v["t_on"].as_f64().expect("t_on"));
                pieces.push([FIRST, SECOND][onsets.len() - 1].to_owned());
            }
            _ => {}
        }
    }
    assert_eq!(
        onsets.len(),
        2,
        "two sentences with a rest between: {pieces:?}"
    );
    let batch = batch_frames(&pieces.concat());
    assert_eq!(frames.len(), batch.len(), "{pieces:?}");
    // Equal, but where the text's anticipation before its onset was cut because the
    // frames there were out before the text came (docs/streaming.md).
    let lookahead = fap_blend::Generator::new(
        fap_blend::model::Model::builtin(),
        fap_blend::GenOptions::default(),
    )
    .expect("generator")
    .lookahead_s();
    for (a, b) in frames.iter().zip(&batch) {
        let t = f64::from(a.number) / 25.0;
        let near = !exact && onsets.iter().any(|&o| t > o - lookahead - 0.2 && t < o);
        assert!(
            a == b || near,
            "{extra:?}: frame {} at {t} s differs",
            a.number
        );
    }
}

#[test]
fn without_real_time_the_stream_is_the_batch_stream() {
    let text = format!("{FIRST}\n<expression type=\"joy\">\n{SECOND}\n</expression>\n");
    let r = run("fap-gen", &["--stream"], Some(text.as_bytes()));
    assert_eq!(r.code, 0, "{}", r.stderr);
    let lines: Vec<(String, Instant)> = r
        .stdout
        .lines()
        .map(|l| (l.to_owned(), Instant::now()))
        .collect();
    assert_eq!(parse_frames(&lines), batch_frames(&text));
    // xface-frames carries the same values.
    let r = run(
        "fap-gen",
        &["--stream", "--format", "xface-frames"],
        Some(text.as_bytes()),
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let xf: Vec<Frame> = LiveReader::new(r.stdout.as_bytes())
        .map(|i| match i.expect("xface-frames") {
            Item::Frame(f) => f,
            Item::Event(_) => panic!("no events in xface-frames"),
        })
        .collect();
    assert_eq!(xf, batch_frames(&text));
}

#[test]
fn stream_input_errors_are_placed_and_skipped() {
    let r = run(
        "fap-gen",
        &["--stream"],
        Some("你好。\n\n<break time=\"x\"/>\n\u{ff}\n再见。\n".as_bytes()),
    );
    // Line 3 is reported with its position; the rest is generated; exit 1.
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("<stdin>:3:1: break time"), "{}", r.stderr);
    assert!(r.stdout.lines().count() > 30);
    // A line of 3 MB is skipped (without being held) and the lines after it keep their
    // numbers.
    let mut long = "你好。\n".as_bytes().to_vec();
    long.extend(std::iter::repeat_n(b'a', 3 << 20));
    long.extend_from_slice("\n再见。\n<break time=\"x\"/>\n".as_bytes());
    let r = run("fap-gen", &["--stream"], Some(&long));
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("<stdin>:2:1: a line longer than"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("<stdin>:4:1: break time"), "{}", r.stderr);
    // GB18030 lines read as their UTF-8 text does.
    let (gb, _, _) = encoding_rs::GB18030.encode("你好。\n今天天气很好。\n");
    let g = run("fap-gen", &["--stream", "--encoding", "gb18030"], Some(&gb));
    let u = run(
        "fap-gen",
        &["--stream"],
        Some("你好。\n今天天气很好。\n".as_bytes()),
    );
    assert_eq!(g.code, 0, "{}", g.stderr);
    assert_eq!(g.stdout, u.stdout);
    let mut bytes = "你好。\n".as_bytes().to_vec();
    bytes.extend_from_slice(b"\xff\xfe\n");
    let r = run("fap-gen", &["--stream"], Some(&bytes));
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("<stdin>:2:1: the line is not UTF-8"),
        "{}",
        r.stderr
    );
    for (args, message) in [
        (
            &["--stream", "--format", "fap"][..],
            "jsonl or xface-frames",
        ),
        (
            &["--format", "jsonl", "--text", "你好"][..],
            "need --stream",
        ),
        (
            &["--stream", "--format", "xface-frames", "--stream-trace"][..],
            "needs --format jsonl",
        ),
        (&["--stream", "--realtime", "--lead=-1"][..], "--lead -1"),
        (&["--stream", "x.txt"][..], "reads standard input"),
        (&["--stream", "--encoding", "utf-16le"][..], "UTF-16"),
    ] {
        let r = run("fap-gen", args, Some(b"ni3\n"));
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(message), "{args:?}: {}", r.stderr);
    }
}

/// Starts `fap-gen --stream --realtime` and reads its first frame line.
fn live_realtime() -> (
    std::process::Child,
    BufReader<std::process::ChildStdout>,
    String,
) {
    let mut child = Command::new(bin("fap-gen"))
        .args(["--stream", "--realtime"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fap-gen starts");
    let mut stdout = BufReader::new(child.stdout.take().expect("stdout"));
    let mut line = String::new();
    stdout.read_line(&mut line).expect("a first frame");
    (child, stdout, line)
}

/// Waits (at most 5 s) for `child` to end; returns its exit code and standard error.
fn ends_soon(child: &mut std::process::Child) -> (Option<i32>, String) {
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        assert!(start.elapsed() < Duration::from_secs(5), "still running");
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().expect("stderr"), &mut stderr)
        .expect("stderr");
    (status.code(), stderr)
}

#[test]
fn a_closed_output_ends_the_stream_at_once() {
    // `| head -1`: fap-gen ends with status 0 when its reader goes away, even while its
    // input stays open.
    let (mut child, stdout, line) = live_realtime();
    assert!(line.starts_with("{\"frame\":0"), "{line}");
    drop(stdout);
    let (code, stderr) = ends_soon(&mut child);
    assert_eq!(code, Some(0));
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn ctrl_c_ends_a_live_stream_at_once() {
    let (mut child, _stdout, _) = live_realtime();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let (code, stderr) = ends_soon(&mut child);
    assert_eq!(code, Some(130));
    assert_eq!(stderr.trim(), "interrupted");
}
