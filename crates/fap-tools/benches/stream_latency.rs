//! Latency of `fap-gen --stream` through a pipe: from a line's write to the first frame
//! read on the other side, median and 99th percentile over 200 lines (a percentile
//! measurement, so not a criterion bench; run with `cargo bench --bench stream_latency`).
//!
//! Without `--realtime` a line releases, at once, every frame it makes final: the frames
//! of the text before it up to the model's lookahead. Each line is about 2.5 s of speech,
//! longer than the lookahead, so every line releases frames; the next line is written
//! once the output has been quiet for 30 ms.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const LINES: usize = 200;
const SENTENCES: [&str; 4] = [
    "今天天气很好，我们去公园散步吧。",
    "<expression type=\"joy\">好久没有见到你了，真高兴。</expression>",
    "请问去火车站应该怎么走？",
    "<expression type=\"surprise\">真的吗？我不敢相信！</expression>",
];

fn main() {
    // `cargo bench` passes `--bench`; a filter that does not name this bench skips it.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    if !args.is_empty() && !args.iter().any(|a| "stream_latency".contains(a.as_str())) {
        return;
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_fap-gen"))
        .args(["--stream", "--quiet"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("fap-gen starts");
    let mut stdin = child.stdin.take().expect("stdin");
    let stdout = child.stdout.take().expect("stdout");
    let (tx, rx) = mpsc::channel::<Instant>();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if line.starts_with("{\"frame\"") && tx.send(Instant::now()).is_err() {
                break;
            }
        }
    });
    let quiet = Duration::from_millis(30);
    let mut latencies = Vec::with_capacity(LINES);
    for k in 0..LINES + 2 {
        // Let the previous line's frames drain.
        while rx.recv_timeout(quiet).is_ok() {}
        let line = format!("{}\n", SENTENCES[k % SENTENCES.len()]);
        let written = Instant::now();
        stdin.write_all(line.as_bytes()).expect("write");
        stdin.flush().expect("flush");
        if k < 2 {
            continue; // the first lines fill the lookahead
        }
        let first = rx
            .recv_timeout(Duration::from_secs(5))
            .expect("a frame after each line");
        latencies.push(first.saturating_duration_since(written));
    }
    drop(stdin);
    while rx.recv_timeout(Duration::from_secs(2)).is_ok() {}
    let _ = child.wait();
    let _ = reader.join();
    latencies.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let at = |q: f64| latencies[((latencies.len() - 1) as f64 * q).round() as usize];
    println!(
        "stream_latency: {} lines, line written -> first frame read: median {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        latencies.len(),
        ms(at(0.5)),
        ms(at(0.99)),
        ms(latencies[latencies.len() - 1])
    );
}
