//! `fap-view`'s window, under a virtual X display (Debian's `xvfb`), with screenshots
//! (`xwd`, from `x11-apps`) and key presses (`xdotool`). Skipped with a note when those
//! programs are missing, except under CI (`CI=true`), where that is a failure.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::{bin, root, run};

/// How long an event is waited for before the test fails: long, because a wait ends as soon
/// as the event comes, and a machine busy with other builds can be slow.
const PATIENCE: Duration = Duration::from_secs(60);

/// A whole stream from the fixtures.
const FIXTURE: &str = "fixtures/fap/xface_001.fap";

/// A virtual X display, ended when dropped.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    /// Stops the server with SIGTERM, so that it removes its lock file and socket before the
    /// next server is given its display number; SIGKILL if it has not gone in 5 s.
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status();
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn have(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Starts Xvfb on a free display, or says why not.
fn xvfb() -> Option<Xvfb> {
    let missing: Vec<&str> = ["Xvfb", "xdotool", "xwd"]
        .into_iter()
        .filter(|p| !have(p))
        .collect();
    if !missing.is_empty() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true but {missing:?} are missing (.ci/run installs xvfb, xdotool, x11-apps)"
        );
        eprintln!(
            "note: window tests skipped: {missing:?} not found (Debian: xvfb xdotool x11-apps)"
        );
        return None;
    }
    // Xvfb picks a free display and writes its number on standard output once it is ready.
    // The tests start servers side by side; one that exits without a number (a display
    // taken between its check and its claim) is replaced by another. `-noreset`: an X server
    // resets when its last client goes, and a client that connects during the reset can be
    // refused, while a test's clients come and go (xdotool, one viewer after another).
    let mut failures = Vec::new();
    for _ in 0..5 {
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-noreset",
                "-screen",
                "0",
                "800x600x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts");
        let mut line = String::new();
        let _ = BufReader::new(child.stdout.take().expect("stdout")).read_line(&mut line);
        let number = line.trim();
        if !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit()) {
            let display = format!(":{number}");
            // A client of its own connects before any test's viewer does.
            wait_for(
                &format!("Xvfb {display} to take a connection"),
                PATIENCE,
                || display_answers(&display).ok(),
            );
            return Some(Xvfb { child, display });
        }
        let _ = child.kill();
        failures.push(format!("{:?} then {:?}", line, child.wait()));
    }
    panic!("Xvfb named no display in 5 starts: {failures:?}");
}

/// The root window as RGB pixels (an XWD dump, 32 bits a pixel, as Xvfb at depth 24 gives).
fn screenshot(display: &str) -> (u32, u32, Vec<[u8; 3]>) {
    let out = Command::new("xwd")
        .args(["-root", "-silent", "-display", display])
        .output()
        .expect("xwd runs");
    assert!(
        out.status.success(),
        "xwd: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let d = out.stdout;
    let word = |k: usize| u32::from_be_bytes([d[4 * k], d[4 * k + 1], d[4 * k + 2], d[4 * k + 3]]);
    let (header, width, height) = (word(0) as usize, word(4), word(5));
    let (lsb_first, bits, line, colours) =
        (word(7) == 0, word(11), word(12) as usize, word(19) as usize);
    assert_eq!(bits, 32, "XWD bits per pixel");
    let start = header + colours * 12;
    let mut pixels = Vec::with_capacity((width * height) as usize);
    for y in 0..height as usize {
        for x in 0..width as usize {
            let p = &d[start + y * line + 4 * x..start + y * line + 4 * x + 4];
            let v = if lsb_first {
                u32::from_le_bytes([p[0], p[1], p[2], p[3]])
            } else {
                u32::from_be_bytes([p[0], p[1], p[2], p[3]])
            };
            pixels.push([(v >> 16) as u8, (v >> 8) as u8, v as u8]);
        }
    }
    (width, height, pixels)
}

/// Pixels that are neither the empty screen (black) nor fap-view's background.
fn face_pixels(shot: &[[u8; 3]]) -> usize {
    shot.iter()
        .filter(|p| **p != [0, 0, 0] && **p != [0x28, 0x2c, 0x34])
        .count()
}

/// Polls `probe` every 50 ms until it gives a value; panics naming `what` after `limit`.
fn wait_for<T>(what: &str, limit: Duration, mut probe: impl FnMut() -> Option<T>) -> T {
    let start = Instant::now();
    loop {
        if let Some(found) = probe() {
            return found;
        }
        assert!(start.elapsed() < limit, "waited {limit:?} for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Polls `done` every 50 ms until it holds (true) or `limit` passes (false), so the
/// caller can report what it saw last.
fn wait_for_or_timeout(limit: Duration, mut done: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    loop {
        if done() {
            return true;
        }
        if start.elapsed() >= limit {
            return false;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The frame number in a window title such as `fap-view: talk.fap - frame 12/300 - 0.48 s`
/// or `fap-view: <stdin> (live) - frame 12 - 0.48 s`.
fn frame_of(title: &str) -> Option<u32> {
    let after = title.split(" - frame ").nth(1)?;
    let digits = after
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(after.len());
    after[..digits].parse().ok()
}

/// Whether a client can connect to `display` now: xdotool's answer (the screen's size), or
/// what it said when it could not.
fn display_answers(display: &str) -> Result<String, String> {
    let out = Command::new("xdotool")
        .arg("getdisplaygeometry")
        .env("DISPLAY", display)
        .output()
        .expect("xdotool runs");
    let said = |b: &[u8]| String::from_utf8_lossy(b).trim().to_owned();
    if out.status.success() {
        Ok(said(&out.stdout))
    } else {
        Err(format!("{}: {}", out.status, said(&out.stderr)))
    }
}

fn xdotool(display: &str, args: &[&str]) -> String {
    let out = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .output()
        .expect("xdotool runs");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A stream generated from `text` into `dir/name`.
fn generated(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    let r = run(
        "fap-gen",
        &[
            "--text",
            text,
            "-o",
            path.to_str().expect("utf-8 path"),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    path
}

/// Starts fap-view with `args` on the virtual display (Wayland out of the way).
fn viewer(x: &Xvfb, args: &[&std::ffi::OsStr], stdin: Stdio) -> Child {
    Command::new(bin("fap-view"))
        .args(args)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(root())
        .stdin(stdin)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fap-view starts")
}

/// Waits until a fap-view window is mapped and shows a frame number in its title;
/// returns its id.
fn wait_window(display: &str, viewer: &mut Child) -> String {
    wait_for("a mapped fap-view window", PATIENCE, || {
        if let Ok(Some(status)) = viewer.try_wait() {
            let mut said = String::new();
            if let Some(mut err) = viewer.stderr.take() {
                let _ = std::io::Read::read_to_string(&mut err, &mut said);
            }
            panic!(
                "fap-view ended before its window opened: {status}: {said} \
                 (another client on {display} now: {:?})",
                display_answers(display)
            );
        }
        let ids = xdotool(display, &["search", "--onlyvisible", "--name", "fap-view"]);
        let id = ids.lines().next()?.to_owned();
        frame_of(&xdotool(display, &["getwindowname", &id]))?;
        Some(id)
    })
}

/// Gives the window the keyboard focus and waits until X reports it focused.
fn focus(display: &str, id: &str) {
    wait_for("the window to take the focus", PATIENCE, || {
        xdotool(display, &["windowfocus", id]);
        (xdotool(display, &["getwindowfocus"]).trim() == id).then_some(())
    });
}

/// Sends `q` to the window and waits for fap-view to end; returns its exit code.
fn quit(display: &str, id: &str, viewer: &mut Child) -> i32 {
    focus(display, id);
    xdotool(display, &["key", "q"]);
    wait_for("fap-view to quit on q", PATIENCE, || {
        let status = viewer.try_wait().expect("wait")?;
        Some(status.code().unwrap_or(-1))
    })
}

/// A screenshot once the window shows the face, and one once the picture has moved
/// (each waited for, up to PATIENCE): the face pixels of both and how many pixels changed.
fn two_moments(display: &str) -> (usize, usize, usize) {
    let limit = PATIENCE;
    let first = wait_for("the face to be drawn", limit, || {
        let (_, _, shot) = screenshot(display);
        (face_pixels(&shot) > 20_000).then_some(shot)
    });
    let (second, changed) = wait_for("the picture to move", limit, || {
        let (_, _, shot) = screenshot(display);
        let changed = first.iter().zip(&shot).filter(|(a, b)| a != b).count();
        (changed > 200).then_some((shot, changed))
    });
    (face_pixels(&first), face_pixels(&second), changed)
}

#[test]
fn a_stream_plays_in_a_window_and_q_quits() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().expect("temp dir");
    let stream = generated(
        dir.path(),
        "talk.fap",
        "<expression type=\"surprise\">好久没有见到你了，真是太高兴了，我们一起去吃饭吧。</expression>",
    );
    let mut viewer = viewer(&x, &[stream.as_os_str()], Stdio::null());
    let id = wait_window(&x.display, &mut viewer);
    let (face1, face2, changed) = two_moments(&x.display);
    let title = xdotool(&x.display, &["getwindowname", &id]);
    assert!(title.contains("talk.fap - frame "), "title {title:?}");
    assert!(
        face1 > 20_000 && face2 > 20_000,
        "the face is drawn: {face1}, {face2} pixels"
    );
    assert!(changed > 200, "the picture moves: {changed} pixels changed");

    // Keys: space pauses, → steps, Home restarts, l loops. Each key's effect is waited
    // for (up to PATIENCE: the machine may be busy), then checked.
    let key = |k: &str, done: &dyn Fn(&str) -> bool| {
        focus(&x.display, &id);
        xdotool(&x.display, &["key", k]);
        wait_for(&format!("the effect of key {k}"), PATIENCE, || {
            let title = xdotool(&x.display, &["getwindowname", &id]);
            done(&title).then_some(title)
        })
    };
    let frame_of = |title: &str| frame_of(title).expect("a frame number in the title");
    let paused = key("space", &|t| t.contains("paused"));
    assert!(paused.contains("paused"), "{paused:?}");
    // Stillness is the absence of an event: watch the title for 300 ms.
    std::thread::sleep(Duration::from_millis(300));
    let still = xdotool(&x.display, &["getwindowname", &id]);
    assert_eq!(frame_of(&still), frame_of(&paused), "paused means still");
    let at = frame_of(&paused);
    let stepped = key("Right", &|t| frame_of(t) == at + 1);
    assert_eq!(frame_of(&stepped), at + 1, "{stepped:?}");
    let back = key("Left", &|t| frame_of(t) == at);
    assert_eq!(frame_of(&back), at, "{back:?}");
    let home = key("Home", &|t| frame_of(t) == 0);
    assert_eq!(frame_of(&home), 0, "{home:?}");
    assert!(key("l", &|t| t.contains("loop")).contains("loop"));
    // A smaller window is drawn at its new size.
    xdotool(&x.display, &["windowsize", &id, "200", "200"]);
    let mut small = 0;
    let redrawn = wait_for_or_timeout(PATIENCE, || {
        small = face_pixels(&screenshot(&x.display).2);
        small < face1 / 2 && small > 2_000
    });
    assert!(redrawn, "{small} face pixels at 200x200, {face1} before");
    assert_eq!(quit(&x.display, &id, &mut viewer), 0);
}

#[test]
fn a_live_stream_shows_as_it_arrives() {
    let Some(x) = xvfb() else { return };
    let mut generator = Command::new(bin("fap-gen"))
        .args(["--stream", "--realtime"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("fap-gen starts");
    let gen_out = generator.stdout.take().expect("stdout");
    let mut viewer = viewer(&x, &["-".as_ref()], Stdio::from(gen_out));
    let mut text = generator.stdin.take().expect("stdin");
    text.write_all("好久没有见到你了，真是太高兴了，我们一起去公园散步吧。\n".as_bytes())
        .expect("write");
    text.flush().expect("flush");
    let id = wait_window(&x.display, &mut viewer);
    let (face1, _, changed) = two_moments(&x.display);
    assert!(face1 > 20_000, "the face is drawn: {face1} pixels");
    assert!(changed > 200, "the picture moves: {changed} pixels changed");
    let title = xdotool(&x.display, &["getwindowname", &id]);
    assert!(title.contains("(live) - frame "), "title {title:?}");
    assert_eq!(quit(&x.display, &id, &mut viewer), 0);
    drop(text);
    let _ = generator.kill();
    let _ = generator.wait();
}

#[test]
fn without_a_display_the_viewer_says_so() {
    let stream = FIXTURE;
    assert!(root().join(stream).exists());
    let out = Command::new(bin("fap-view"))
        .arg(stream)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(root())
        .output()
        .expect("fap-view runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("no display") && stderr.contains("-o OUT"),
        "{stderr}"
    );
}

#[test]
fn a_live_stream_is_recorded_as_it_comes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let y4m = dir.path().join("live.y4m");
    let text = "你好。\n<expression type=\"joy\">\n今天天气很好。\n</expression>\n";
    // Records `live` (a stream's lines) into live.y4m; returns its header and frame count.
    let record = |live: &str| {
        let r = run(
            "fap-view",
            &[
                "-",
                "--live",
                y4m.to_str().expect("utf-8"),
                "--size",
                "64x64",
            ],
            Some(live.as_bytes()),
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        let bytes = std::fs::read(&y4m).expect("y4m");
        let end = bytes.iter().position(|&b| b == b'\n').expect("header");
        let header = String::from_utf8_lossy(&bytes[..end]).into_owned();
        (header, bytes.windows(6).filter(|w| w == b"FRAME\n").count())
    };
    let stream = run("fap-gen", &["--stream"], Some(text.as_bytes()));
    assert_eq!(stream.code, 0, "{}", stream.stderr);
    let frames = stream.stdout.lines().count();
    let (header, recorded) = record(&stream.stdout);
    assert!(header.contains("W64 H64 F25:1"), "{header}");
    assert_eq!(recorded, frames);
    // The xface-frames form too (two lines a frame), and the wrong uses are refused.
    let xf = run(
        "fap-gen",
        &["--stream", "--format", "xface-frames"],
        Some(text.as_bytes()),
    );
    let (header, recorded) = record(&xf.stdout);
    assert!(header.contains("F25:1"), "{header}");
    assert_eq!(recorded, xf.stdout.lines().count() / 2);
    assert_eq!(recorded, frames);
    for (args, input, message) in [
        (
            vec!["-", "-o", "x.png"],
            stream.stdout.as_bytes(),
            "record it with --live",
        ),
        (
            vec!["-", "--live", "x.apng"],
            stream.stdout.as_bytes(),
            ".y4m, .mp4, .gif or a folder",
        ),
        (vec![FIXTURE, "--live", "x.y4m"], &b""[..], "whole stream"),
        (
            vec!["-", "--live", "x.y4m"],
            &b"{\"frame\":0,\"faps\":{\"1\":2}}\n"[..],
            "<stdin>:1:1",
        ),
    ] {
        let r = run("fap-view", &args, Some(input));
        assert_ne!(r.code, 0, "{args:?}");
        assert!(r.stderr.contains(message), "{args:?}: {}", r.stderr);
    }
}

#[test]
fn with_audio_the_window_plays_it_or_warns_and_plays_silent() {
    let Some(x) = xvfb() else { return };
    let dir = tempfile::tempdir().expect("temp dir");
    let stream = dir.path().join("a.fap");
    let wav = dir.path().join("a.wav");
    // A silent WAV of 3 s, 8 kHz mono, written by hand (44-byte header).
    let samples = 3 * 8000u32;
    let mut bytes = Vec::new();
    bytes.extend_from_slice(b"RIFF");
    bytes.extend_from_slice(&(36 + 2 * samples).to_le_bytes());
    bytes.extend_from_slice(b"WAVEfmt ");
    bytes.extend_from_slice(&16u32.to_le_bytes());
    bytes.extend_from_slice(&1u16.to_le_bytes());
    bytes.extend_from_slice(&1u16.to_le_bytes());
    bytes.extend_from_slice(&8000u32.to_le_bytes());
    bytes.extend_from_slice(&16000u32.to_le_bytes());
    bytes.extend_from_slice(&2u16.to_le_bytes());
    bytes.extend_from_slice(&16u16.to_le_bytes());
    bytes.extend_from_slice(b"data");
    bytes.extend_from_slice(&(2 * samples).to_le_bytes());
    bytes.resize(bytes.len() + 2 * samples as usize, 0);
    std::fs::write(&wav, bytes).expect("wav");
    generated(dir.path(), "a.fap", "你好，今天天气很好，我们去公园吧。");
    let mut viewer = viewer(
        &x,
        &[
            stream.as_os_str(),
            "--audio".as_ref(),
            wav.as_os_str(),
            "--loop".as_ref(),
        ],
        Stdio::null(),
    );
    let id = wait_window(&x.display, &mut viewer);
    // --loop starts with loop on, and the stream plays (with its audio, or silent).
    let mut title = String::new();
    let playing = wait_for_or_timeout(PATIENCE, || {
        title = xdotool(&x.display, &["getwindowname", &id]);
        title.contains(" - loop") && frame_of(&title).is_some_and(|f| f > 0)
    });
    assert!(playing, "title {title:?}");
    assert_eq!(quit(&x.display, &id, &mut viewer), 0);
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut viewer.stderr.take().expect("stderr"), &mut stderr)
        .expect("stderr");
    // Without an audio device (CI), a warning and silence; with one, nothing to say.
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.contains("lasts")).collect();
    assert!(
        lines.is_empty() || lines.iter().all(|l| l.contains("playing silent")),
        "{stderr}"
    );
}

#[test]
fn a_live_window_says_when_frame_numbers_jump_or_run_backwards() {
    let Some(x) = xvfb() else { return };
    // Frames 0 to 3, a jump ahead to 20, then back to 10: shown as they come, then said, in
    // the words a recording uses.
    let mut lines = String::new();
    for n in [0u32, 1, 2, 3, 20, 21, 10, 11] {
        lines += &format!(
            "{{\"frame\":{n},\"t\":{},\"faps\":{{\"3\":{}}}}}\n",
            f64::from(n) / 25.0,
            n * 10
        );
    }
    let mut viewer = viewer(&x, &["-".as_ref()], Stdio::piped());
    let mut input = viewer.stdin.take().expect("stdin");
    input.write_all(lines.as_bytes()).expect("write");
    drop(input);
    let id = wait_window(&x.display, &mut viewer);
    wait_for("the stream to end", PATIENCE, || {
        xdotool(&x.display, &["getwindowname", &id])
            .contains(" - ended")
            .then_some(())
    });
    assert_eq!(quit(&x.display, &id, &mut viewer), 0);
    let mut said = String::new();
    let mut err = viewer.stderr.take().expect("stderr");
    std::io::Read::read_to_string(&mut err, &mut said).expect("stderr");
    assert!(
        said.contains(
            "<stdin>: warning: the frame numbers jump or run backwards 2 time(s) (the first from 3 to 20); the frames were shown one after the other"
        ),
        "{said}"
    );
    // A recording of the same lines says it in the same words.
    let dir = tempfile::tempdir().expect("temp");
    let y4m = dir.path().join("live.y4m");
    let r = run(
        "fap-view",
        &[
            "-",
            "--live",
            y4m.to_str().expect("utf-8"),
            "--size",
            "32x32",
        ],
        Some(lines.as_bytes()),
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "<stdin>: warning: the frame numbers jump or run backwards 2 time(s) (the first from 3 to 20); the frames were recorded one after the other"
        ),
        "{}",
        r.stderr
    );
}
