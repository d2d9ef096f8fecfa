//! `fap-serve` and the web player: what the server answers, and (in Debian's Chromium, driven
//! by playwright-core) the page playing a baked GLB and following a live session.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use crate::util::{bin, ci, root, run};

/// True if node, the web folder's npm packages and Chromium are all here; under CI their
/// absence is a failure (`.ci/run` installs them).
pub fn have_browser_tools() -> bool {
    let node = Command::new("node").arg("--version").output().is_ok();
    let packages = root().join("web/node_modules/playwright-core").is_dir()
        && root().join("web/node_modules/three").is_dir();
    let chromium =
        Path::new(&std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into()))
            .exists();
    let all = node && packages && chromium;
    if !all {
        assert!(
            !ci(),
            "the browser test needs node, `npm ci` in web/ and Chromium (Debian package chromium) under CI"
        );
        eprintln!(
            "note: skipping the browser test (node: {node}, web/node_modules: {packages}, chromium: {chromium})"
        );
    }
    all
}

/// A running `fap-serve`, stopped when dropped.
pub struct Serve {
    child: Child,
    /// Its live input, when started with `--live`.
    pub stdin: Option<ChildStdin>,
    /// `http://127.0.0.1:PORT/`.
    pub url: String,
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `fap-serve ARGS --addr 127.0.0.1:0` and waits for the address it prints.
pub fn serve(args: &[&str]) -> Serve {
    let mut child = Command::new(bin("fap-serve"))
        .args(args)
        .args(["--addr", "127.0.0.1:0"])
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("fap-serve starts");
    let stdin = child.stdin.take();
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("fap-serve prints its address");
    assert!(
        first.starts_with("http://127.0.0.1:"),
        "fap-serve printed {first:?}"
    );
    Serve {
        child,
        stdin,
        url: first.trim().to_owned(),
    }
}

/// A raw HTTP/1.0 request to `url`'s host: the status code and the body.
fn request(url: &str, method: &str, path: &str) -> (u16, Vec<u8>) {
    let host = url.trim_start_matches("http://").trim_end_matches('/');
    let mut stream = TcpStream::connect(host).expect("connect");
    write!(stream, "{method} {path} HTTP/1.0\r\nHost: {host}\r\n\r\n").expect("send");
    let mut reply = Vec::new();
    stream.read_to_end(&mut reply).expect("read");
    let head_end = reply
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a complete reply");
    let head = String::from_utf8_lossy(&reply[..head_end]).into_owned();
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status code");
    (status, reply[head_end + 4..].to_vec())
}

/// A player's folder for tests that need no browser: the page and a stand-in for three.js
/// (which `npm ci` installs), so that they run in a clone without the npm packages.
fn stub_web(dir: &Path) -> PathBuf {
    let web = dir.join("web");
    std::fs::create_dir_all(web.join("node_modules/three/build")).expect("mkdir");
    std::fs::copy(root().join("web/index.html"), web.join("index.html")).expect("copy");
    std::fs::write(
        web.join("node_modules/three/build/three.module.js"),
        b"export const REVISION = 'stub';\n",
    )
    .expect("write");
    web
}

/// A raw HTTP/1.0 request with `headers` (each "Name: value").
fn request_with(url: &str, path: &str, headers: &[&str]) -> u16 {
    let host = url.trim_start_matches("http://").trim_end_matches('/');
    let mut stream = TcpStream::connect(host).expect("connect");
    let extra: String = headers.iter().map(|h| format!("{h}\r\n")).collect();
    write!(stream, "GET {path} HTTP/1.1\r\nHost: {host}\r\n{extra}\r\n").expect("send");
    let mut head = String::new();
    BufReader::new(stream).read_line(&mut head).expect("read");
    head.split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .expect("a status code")
}

#[test]
fn serves_the_player_its_files_and_nothing_else() {
    let dir = tempfile::tempdir().expect("tempdir");
    let web = stub_web(dir.path());
    let glb = dir.path().join("my avatar.glb");
    std::fs::write(&glb, b"glTF-not-really").expect("write");
    // A link inside the folder that leads out of it.
    #[cfg(unix)]
    std::os::unix::fs::symlink(root().join("crates"), web.join("leak")).expect("symlink");
    let glb_arg = glb.to_str().expect("utf-8");
    let server = serve(&[glb_arg, "--web", web.to_str().expect("utf-8")]);

    let (status, body) = request(&server.url, "GET", "/");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&body).contains("player.js"));
    let (status, body) = request(
        &server.url,
        "GET",
        "/node_modules/three/build/three.module.js",
    );
    assert_eq!(status, 200, "three.js");
    assert!(String::from_utf8_lossy(&body).contains("REVISION"));

    let (status, body) = request(&server.url, "GET", "/media.json");
    assert_eq!(status, 200);
    let media: serde_json::Value = serde_json::from_slice(&body).expect("json");
    assert_eq!(media["glb"], "media/my_avatar.glb");
    assert_eq!(media["audio"], serde_json::Value::Null);
    assert_eq!(media["live"], false);
    let (status, body) = request(&server.url, "GET", "/media/my_avatar.glb");
    assert_eq!(
        (status, body.as_slice()),
        (200, b"glTF-not-really".as_slice())
    );

    for outside in [
        "/../Cargo.toml",
        "/web/../Cargo.toml",
        "/.gitignore",
        "/%2e%2e/Cargo.toml",
        "/nope.js",
        "/leak/fap-face/Cargo.toml",
    ] {
        assert_eq!(request(&server.url, "GET", outside).0, 404, "{outside}");
    }
    assert_eq!(request(&server.url, "POST", "/").0, 405);
    // No live session was asked for.
    assert_eq!(request(&server.url, "GET", "/live").0, 400);
}

#[test]
fn a_live_session_that_ended_turns_new_pages_away() {
    let dir = tempfile::tempdir().expect("tempdir");
    let web = stub_web(dir.path());
    let mut server = serve(&["--live", "--web", web.to_str().expect("utf-8")]);
    let upgrade = [
        "Connection: Upgrade",
        "Upgrade: websocket",
        "Sec-WebSocket-Version: 13",
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
    ];
    assert_eq!(request_with(&server.url, "/live", &upgrade), 101);
    // The live input ends: the server says so to new pages (it goes on serving files).
    drop(server.stdin.take());
    let mut status = 0;
    for _ in 0..200 {
        status = request_with(&server.url, "/live", &upgrade);
        if status == 410 {
            break;
        }
        std::thread::yield_now();
    }
    assert_eq!(status, 410);
    assert_eq!(request(&server.url, "GET", "/").0, 200);
}

#[test]
fn refuses_a_folder_without_the_player_and_unreadable_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    let empty = dir.path().to_str().expect("utf-8");
    let r = run(
        "fap-serve",
        &["--web", empty, "--addr", "127.0.0.1:0"],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("has no index.html"), "{}", r.stderr);

    let web = stub_web(dir.path());
    let web = web.to_str().expect("utf-8");
    let missing = dir.path().join("missing.glb");
    // A folder is not a file either.
    for bad in [missing.to_str().expect("utf-8"), empty] {
        let r = run(
            "fap-serve",
            &[bad, "--web", web, "--addr", "127.0.0.1:0"],
            None,
        );
        assert_eq!(r.code, 2, "{}", r.stderr);
        assert!(r.stderr.contains("cannot read"), "{}", r.stderr);
    }
    assert!(
        run(
            "fap-serve",
            &[missing.to_str().expect("utf-8"), "--addr", "127.0.0.1:0"],
            None
        )
        .stderr
        .contains("missing.glb")
    );
}

/// Runs one of web/'s node scripts; its exit status and output.
pub fn node(script: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new("node")
        .arg(root().join(script))
        .args(args)
        .current_dir(root())
        .output()
        .expect("node runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `fap-view --export-face` of the built-in face, as a GLB in `dir`.
fn builtin_glb(dir: &Path) -> PathBuf {
    let glb = dir.join("builtin.glb");
    let r = run(
        "fap-view",
        &["--export-face", glb.to_str().expect("utf-8")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    glb
}

#[test]
fn page_follows_a_live_session() {
    if !have_browser_tools() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let glb = builtin_glb(dir.path());
    // A real session: fap-gen's own frame lines, up to the frame whose jaw is open widest
    // (so the page's last frame is that one).
    let session = run(
        "fap-gen",
        &["--stream", "--rig", "arkit"],
        Some("<expression type=\"joy\">你好啊</expression>\n".as_bytes()),
    );
    assert_eq!(session.code, 0, "{}", session.stderr);
    let frames: Vec<(&str, serde_json::Value)> = session
        .stdout
        .lines()
        .filter_map(|l| Some((l, serde_json::from_str::<serde_json::Value>(l).ok()?)))
        .filter(|(_, v)| v.get("frame").is_some())
        .collect();
    let jaw = |v: &serde_json::Value| v["arkit"]["weights"]["jawOpen"].as_f64().expect("jawOpen");
    let widest = (0..frames.len())
        .max_by(|&a, &b| jaw(&frames[a].1).total_cmp(&jaw(&frames[b].1)))
        .expect("frames");
    let last = &frames[widest].1["arkit"]["weights"];
    assert!(
        jaw(&frames[widest].1) > 0.2,
        "the session opens the jaw: {last}"
    );
    let expect = serde_json::json!({
        "jawOpen": last["jawOpen"],
        "mouthSmileLeft": last["mouthSmileLeft"],
        "mouthSmileRight": last["mouthSmileRight"],
        "cheekSquintLeft": last["cheekSquintLeft"],
    })
    .to_string();
    let mut server = serve(&[glb.to_str().expect("utf-8"), "--live"]);
    let url = format!("{}?bare=1", server.url);
    let mut check = Command::new("node")
        .arg(root().join("web/tests/live.mjs"))
        .args([url.as_str(), expect.as_str()])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("node runs");
    let mut out = BufReader::new(check.stdout.take().expect("stdout"));
    let mut line = String::new();
    out.read_line(&mut line).expect("the page connects");
    assert_eq!(line.trim(), "open", "the page did not connect");
    let stdin = server.stdin.as_mut().expect("live input");
    for (text, _) in &frames[..=widest] {
        writeln!(stdin, "{text}").expect("write a live line");
    }
    stdin.flush().expect("flush");
    let mut rest = String::new();
    out.read_to_string(&mut rest).expect("read");
    let status = check.wait().expect("node ends");
    let mut err = String::new();
    check
        .stderr
        .take()
        .expect("stderr")
        .read_to_string(&mut err)
        .expect("read");
    assert!(status.success(), "the page showed {rest}\n{err}");
}

/// An RGB image read from a PNG.
struct Rgb {
    width: usize,
    height: usize,
    pixels: Vec<[u8; 3]>,
}

fn read_png(path: &Path) -> Rgb {
    let decoder = png::Decoder::new(BufReader::new(std::fs::File::open(path).expect("open png")));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    let channels = info.color_type.samples();
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{}", path.display());
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| {
            if channels >= 3 {
                [p[0], p[1], p[2]]
            } else {
                [p[0]; 3]
            }
        })
        .collect();
    Rgb {
        width: info.width as usize,
        height: info.height as usize,
        pixels,
    }
}

fn luma(p: [u8; 3]) -> f64 {
    0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2])
}

/// The row of the lips in a front view of a face at rest: in the middle column, below the
/// image's middle, the pixel that is reddest against its green.
fn lip_row(image: &Rgb) -> usize {
    let cx = image.width / 2;
    (image.height / 2..image.height)
        .max_by_key(|&y| {
            let p = image.pixels[y * image.width + cx];
            i32::from(p[0]) - i32::from(p[1])
        })
        .expect("rows")
}

/// The mouth's opening seen in a front view, in pixels: in each of the five middle columns,
/// the longest run of pixels darker than half the face's median brightness (the inside of the
/// mouth, between the teeth or the lips) in the rows from 4 % of the height above the lips at
/// rest (`lips`) to 8 % below (not as far as the shadow under the chin); the median of the
/// five. Closed lips give 0.
fn mouth_opening(image: &Rgb, lips: usize) -> f64 {
    let background = image.pixels[0];
    let at = |x: usize, y: usize| image.pixels[y * image.width + x];
    let cx = image.width / 2;
    let mut face: Vec<f64> = (0..image.height)
        .map(|y| at(cx, y))
        .filter(|p| *p != background)
        .map(luma)
        .collect();
    assert!(!face.is_empty(), "no face in the middle column");
    face.sort_by(f64::total_cmp);
    let dark = face[face.len() / 2] * 0.5;
    let rows = lips.saturating_sub(image.height * 4 / 100)
        ..(lips + image.height * 8 / 100).min(image.height);
    let mut runs: Vec<f64> = (cx - 2..=cx + 2)
        .map(|x| {
            let (mut best, mut run) = (0, 0);
            for y in rows.clone() {
                let p = at(x, y);
                if p != background && luma(p) < dark {
                    run += 1;
                    best = best.max(run);
                } else {
                    run = 0;
                }
            }
            f64::from(best)
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    runs[2]
}

#[test]
fn page_shows_a_baked_frame_as_fap_view_renders_it() {
    if !have_browser_tools() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |name: &str| dir.path().join(name).to_str().expect("utf-8").to_owned();
    // "啊" ends on a wide-open jaw; frame 0 is the rest before the first syllable.
    let r = run(
        "fap-gen",
        &["--text", "妈妈你好啊", "-o", &p("s.fap")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run("fap-view", &[&p("s.fap"), "-o", &p("s.glb")], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let server = serve(&[&p("s.glb")]);
    let mut seen = Vec::new();
    // The lips' row, from fap-view's render of the rest frame (the first).
    let mut lips = None;
    for frame in [0_u32, 33] {
        let view = p(&format!("view{frame}.png"));
        let r = run(
            "fap-view",
            &[
                &p("s.fap"),
                "--frame",
                &frame.to_string(),
                "--size",
                "512x512",
                // At the page's own size, not anti-aliased: the measure counts the
                // pixels of the seam between the lips.
                "--supersample",
                "1",
                "-o",
                &view,
            ],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        let page = p(&format!("page{frame}.png"));
        let url = format!("{}?bare=1", server.url);
        let seek = format!("{}", f64::from(frame) / 25.0);
        let (code, out, err) = node(
            "web/tools/screenshot.mjs",
            &[&url, &page, "--size", "512x512", "--seek", &seek],
        );
        assert_eq!(code, 0, "{out}\n{err}");
        let state: serde_json::Value = serde_json::from_str(out.trim()).expect("the state");
        assert!((state["time"].as_f64().expect("time") - f64::from(frame) / 25.0).abs() < 1e-6);
        let (view, page) = (read_png(Path::new(&view)), read_png(Path::new(&page)));
        let lips = *lips.get_or_insert_with(|| lip_row(&view));
        seen.push((
            frame,
            mouth_opening(&view, lips),
            mouth_opening(&page, lips),
        ));
    }
    eprintln!(
        "frame, mouth opening in fap-view's render and in the page (pixels of 512): {seen:?}"
    );
    let (_, rest_view, rest_page) = seen[0];
    let (_, open_view, open_page) = seen[1];
    // The measure tells the two frames apart, in both renders (closed lips leave at most a
    // seam a few pixels thick)…
    assert!(rest_view <= 6.0 && rest_page <= 6.0, "{seen:?}");
    assert!(
        open_view >= 20.0 && open_view >= 3.0 * rest_view.max(1.0),
        "{seen:?}"
    );
    // …and the page opens the mouth as far as fap-view does: within 3 pixels or 10 %.
    for (page, view) in [(rest_page, rest_view), (open_page, open_view)] {
        assert!((page - view).abs() <= (0.1 * view).max(3.0), "{seen:?}");
    }
}

#[test]
fn page_plays_files_given_to_it_in_step_with_their_audio() {
    if !have_browser_tools() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |name: &str| dir.path().join(name).to_str().expect("utf-8").to_owned();
    let r = run(
        "fap-gen",
        &["--text", "妈妈你好啊", "-o", &p("s.fap")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    // A user's head that has an animation of its own (`idl`, five frames: fap-view's bake of
    // them, renamed in place), with the sentence baked onto it as `fap`: the page plays
    // `fap`, not the first.
    let r = run(
        "fap-view",
        &[&p("s.fap"), "--frames", "0..4", "-o", &p("own.glb")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut own = std::fs::read(p("own.glb")).expect("glb");
    let named = b"\"name\":\"fap\"";
    let at = own
        .windows(named.len())
        .position(|w| w == named)
        .expect("the bake's name");
    own[at..at + named.len()].copy_from_slice(b"\"name\":\"idl\"");
    std::fs::write(p("own.glb"), &own).expect("write");
    let r = run(
        "fap-view",
        &[&p("s.fap"), "--face", &p("own.glb"), "-o", &p("s.glb")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let frames = std::fs::read_to_string(p("s.fap"))
        .expect("fap")
        .lines()
        .next()
        .and_then(|h| h.split_whitespace().nth(3)?.parse::<u32>().ok())
        .expect("the header's frame count");
    let clip_s = f64::from(frames - 1) / 25.0;
    // Thirty seconds of a quiet tone (far longer than the animation, so that the audio still
    // plays when the test pauses it on a machine so loaded that a click takes seconds): any
    // sound the browser can play.
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 16_000,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    // And half a second of it, shorter than the animation (1.8 s).
    for (name, samples) in [("s.wav", 480_000), ("short.wav", 8_000)] {
        let mut wav = hound::WavWriter::create(p(name), spec).expect("wav");
        for i in 0..samples {
            let s = (f64::from(i) * 440.0 * std::f64::consts::TAU / 16_000.0).sin() * 3000.0;
            wav.write_sample(s as i16).expect("sample");
        }
        wav.finalize().expect("wav");
    }
    // Nothing given to the server: the files go in through the page's own file input.
    let server = serve(&[]);
    let (code, out, err) = node(
        "web/tests/player.mjs",
        &[
            &server.url,
            &p("s.glb"),
            &p("s.wav"),
            &p("short.wav"),
            &format!("{clip_s}"),
        ],
    );
    eprintln!("what the page showed: {out}");
    assert_eq!(code, 0, "{out}\n{err}");
}
