//! fap-view end to end: the eight Xface samples on the built-in face (when
//! ../shared/third_party is present), generated streams in every output kind, plots,
//! the face export, and the snapshots in fixtures/snapshots.

use std::path::Path;

use crate::poses::obj_vertices;
use crate::util::{fnv1a64, rel, root, run, third_party};

fn decode(png: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(png).expect("png"),
    ));
    let mut reader = dec.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png data");
    let ch = info.color_type.samples();
    let px = buf[..info.buffer_size()]
        .chunks(ch)
        .flat_map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

fn region_diff(a: &[u8], b: &[u8], w: u32, x0: u32, x1: u32, y0: u32, y1: u32) -> usize {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let i = ((y * w + x) * 3) as usize;
            if a[i..i + 3] != b[i..i + 3] {
                n += 1;
            }
        }
    }
    n
}

/// The exit status of `fap-view ARGS`.
fn view_code(args: &[&str]) -> i32 {
    run("fap-view", args, None).code
}

fn render(stream: &str, frame: usize, out: &Path) -> (u32, u32, Vec<u8>) {
    let r = run(
        "fap-view",
        &[
            stream,
            "-o",
            out.to_str().expect("utf-8"),
            "--frame",
            &frame.to_string(),
            "--size",
            "128x128",
            "--background",
            "000000",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{stream} {frame}: {}", r.stderr);
    decode(out)
}

/// Index of the frame where `f` is largest (or smallest with `min`).
fn extreme(frames: &[fap_format::fap::Frame], faps: &[u8], min: bool) -> usize {
    let score = |fr: &fap_format::fap::Frame| -> f32 {
        faps.iter()
            .map(|&n| fr.value_or_zero(fap_format::FapId::new(n).expect("fap")))
            .sum()
    };
    let mut best = 0;
    for (i, fr) in frames.iter().enumerate() {
        let (s, b) = (score(fr), score(&frames[best]));
        if (min && s < b) || (!min && s > b) {
            best = i;
        }
    }
    best
}

#[test]
fn the_xface_samples_render_on_the_built_in_face() {
    let Some(tp) = third_party("") else { return };
    let dir = tempfile::tempdir().expect("temp");
    let mut samples: Vec<_> = std::fs::read_dir(tp.join("xface/faps"))
        .expect("samples")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "fap"))
        .collect();
    samples.sort();
    assert_eq!(samples.len(), 8);
    for s in &samples {
        let name = s.to_str().expect("utf-8");
        let stream = fap_format::fap::Stream::open(s).expect("sample reads");
        let jaw = [3u8, 5];
        let brows = [31u8, 32, 33, 34, 35, 36];
        let (a, b) = (
            extreme(&stream.frames, &jaw, true),
            extreme(&stream.frames, &jaw, false),
        );
        let (w, h, closed) = render(name, a, &dir.path().join("a.png"));
        let (_, _, open) = render(name, b, &dir.path().join("b.png"));
        // The face is inside the frame: the border is background, the centre is not.
        for x in 0..w {
            let top = (x * 3) as usize;
            assert_eq!(&closed[top..top + 3], &[0, 0, 0], "{name}: top row");
        }
        for (which, img) in [("closed", &closed), ("open", &open)] {
            let lit = img.chunks(3).filter(|p| *p != [0, 0, 0]).count();
            assert!(
                lit as u32 > w * h / 4,
                "{name} ({which}): the face fills too little ({lit})"
            );
        }
        let jaw_range = stream.frames[b].value_or_zero(fap_format::FapId::OPEN_JAW)
            - stream.frames[a].value_or_zero(fap_format::FapId::OPEN_JAW);
        if jaw_range > 100.0 {
            assert!(
                region_diff(&closed, &open, w, 44, 84, 70, 104) > 20,
                "{name}: the mouth does not change"
            );
        }
        let (lo, hi) = (
            extreme(&stream.frames, &brows, true),
            extreme(&stream.frames, &brows, false),
        );
        let brow_range: f32 = brows
            .iter()
            .map(|&n| {
                let f = fap_format::FapId::new(n).expect("fap");
                stream.frames[hi].value_or_zero(f) - stream.frames[lo].value_or_zero(f)
            })
            .sum();
        if brow_range > 300.0 {
            let (_, _, x) = render(name, lo, &dir.path().join("lo.png"));
            let (_, _, y) = render(name, hi, &dir.path().join("hi.png"));
            assert!(
                region_diff(&x, &y, w, 28, 100, 18, 50) > 10,
                "{name}: the brows do not move"
            );
        }
    }
}

/// `fap-gen --text 你好` written to `g.fap` in `dir`.
fn generated_stream(dir: &Path) -> std::path::PathBuf {
    let fap = dir.join("g.fap");
    let r = run(
        "fap-gen",
        &["--text", "你好", "-q", "-o", fap.to_str().expect("utf-8")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    fap
}

#[test]
fn a_generated_stream_in_every_output_kind() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = generated_stream(dir.path());
    let frames = fap_format::fap::Stream::open(&fap)
        .expect("reads")
        .frames
        .len();
    let f = fap.to_str().expect("utf-8");
    let out = |n: &str| dir.path().join(n);
    let go = |o: &Path, extra: &[&str]| {
        let mut args = vec![f, "-o", o.to_str().expect("utf-8"), "--size", "64x64"];
        args.extend_from_slice(extra);
        let r = run("fap-view", &args, None);
        assert_eq!(r.code, 0, "{}: {}", o.display(), r.stderr);
    };
    go(
        &out("one.png"),
        &["--frame", "5", "--overlay", "points,zones,counter"],
    );
    assert_eq!(decode(&out("one.png")).0, 64);
    go(
        &out("sheet.png"),
        &["--sheet", "3x2", "--view", "three-quarter"],
    );
    // Three 64-pixel cells a row.
    assert_eq!(decode(&out("sheet.png")).0, 192);
    go(&out("a.gif"), &[]);
    let gif_bytes = std::fs::read(out("a.gif")).expect("gif");
    assert!(gif_bytes.starts_with(b"GIF89a"));
    go(&out("a.apng"), &["--view", "orbit"]);
    let apng = std::fs::read(out("a.apng")).expect("apng");
    let actl = apng
        .windows(4)
        .position(|w| w == b"acTL")
        .expect("animated");
    let n = u32::from_be_bytes(apng[actl + 4..actl + 8].try_into().expect("4 bytes"));
    assert_eq!(n as usize, frames);
    go(&out("a.y4m"), &["--view", "side"]);
    let y4m = std::fs::read(out("a.y4m")).expect("y4m");
    assert!(y4m.starts_with(b"YUV4MPEG2 W64 H64 F25:1"));
    assert_eq!(y4m.windows(6).filter(|w| w == b"FRAME\n").count(), frames);
    go(&out("pngs"), &["--frames", "0..4"]);
    assert_eq!(std::fs::read_dir(out("pngs")).expect("dir").count(), 5);
    let r = run(
        "fap-view",
        &[
            f,
            "-o",
            out("plot.png").to_str().expect("utf-8"),
            "--plot",
            "3,4,5,19",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mp4 = out("a.mp4");
    let r = run(
        "fap-view",
        &[f, "-o", mp4.to_str().expect("utf-8"), "--size", "64x64"],
        None,
    );
    if fap_tools::encode::have_ffmpeg() {
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(std::fs::metadata(&mp4).expect("mp4").len() > 100);
    } else {
        assert_eq!(r.code, 2);
        assert!(r.stderr.contains("needs ffmpeg"), "{}", r.stderr);
        assert!(!mp4.exists());
    }
    // Usage errors.
    let x = |name: &str| out(name).to_str().expect("utf-8").to_owned();
    assert_eq!(view_code(&[f, "-o", &x("x.bmp")]), 2);
    assert_eq!(view_code(&[f, "-o", &x("x.gif"), "--sheet", "2x2"]), 2);
    assert_eq!(view_code(&[f, "-o", &x("x.png"), "--frame", "99999"]), 1);
}

#[test]
fn the_export_validates_and_the_snapshots_hold() {
    let dir = tempfile::tempdir().expect("temp");
    let face = dir.path().join("face");
    let r = run(
        "fap-view",
        &["--export-face", face.to_str().expect("utf-8")],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v = run(
        "fap-validate",
        &[
            face.join("builtin.fdp").to_str().expect("utf-8"),
            "--mesh",
            face.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(v.code, 0, "{}", v.stdout);
    // The files are the ones fap-face's own test pins, byte for byte.
    let pinned =
        std::fs::read_to_string(root().join("fixtures/snapshots/builtin_export.txt")).expect("pin");
    for line in pinned.lines() {
        let mut fields = line.split(' ');
        let (name, size, hash) = (fields.next(), fields.next(), fields.next());
        let (Some(name), Some(size), Some(hash)) = (name, size, hash) else {
            panic!("a line of builtin_export.txt: {line}");
        };
        let bytes = std::fs::read(face.join(name)).expect("an exported file");
        let fnv = fnv1a64(&bytes);
        assert_eq!(
            (bytes.len().to_string(), format!("{fnv:016x}")),
            (size.to_owned(), hash.to_owned()),
            "{name}"
        );
    }
    // One snapshot per view, 96x96, of the neutral face: the renders still match.
    let neutral = root().join("fixtures/fap/xface_001.fap");
    for view in ["front", "side", "three-quarter"] {
        let snap = root().join(format!("fixtures/snapshots/builtin_{view}.png"));
        let out = dir.path().join(format!("{view}.png"));
        let r = run(
            "fap-view",
            &[
                &rel(&neutral),
                "-o",
                out.to_str().expect("utf-8"),
                "--frame",
                "0",
                "--no-fill",
                "--size",
                "96x96",
                "--view",
                view,
            ],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
            std::fs::copy(&out, &snap).expect("update the snapshot");
        }
        let (_, _, a) = decode(&out);
        let (_, _, b) = decode(&snap);
        let off = a
            .chunks(3)
            .zip(b.chunks(3))
            .filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > 8))
            .count();
        assert!(
            off < 96 * 96 / 100,
            "{view}: {off} pixels differ from {}",
            rel(&snap)
        );
    }
}

#[test]
fn overlays_falloff_and_faces_change_the_picture() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("g.fap");
    let r = run(
        "fap-gen",
        &[
            "--text",
            "大",
            "-q",
            "--no-blink",
            "-o",
            fap.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 0);
    let stream = fap_format::fap::Stream::open(&fap).expect("reads");
    let open = extreme(&stream.frames, &[3], false);
    let f = fap.to_str().expect("utf-8");
    let pic = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let n = open.to_string();
        let mut args = vec![
            f,
            "-o",
            out.to_str().expect("utf-8"),
            "--frame",
            &n,
            "--size",
            "128x128",
        ];
        args.extend_from_slice(extra);
        let r = run("fap-view", &args, None);
        assert_eq!(r.code, 0, "{extra:?}: {}", r.stderr);
        decode(&out).2
    };
    let plain = pic("plain.png", &[]);
    for overlay in ["points", "zones", "counter"] {
        let o = pic(&format!("{overlay}.png"), &["--overlay", overlay]);
        assert!(
            region_diff(&plain, &o, 128, 0, 128, 0, 128) > 20,
            "--overlay {overlay} draws nothing"
        );
    }
    let xface = pic("xface.png", &["--xface-falloff"]);
    assert!(
        region_diff(&plain, &xface, 128, 40, 88, 66, 104) > 0,
        "--xface-falloff changes the lips"
    );
    let nofill = pic("nofill.png", &["--no-fill"]);
    assert_eq!(nofill.len(), plain.len());
    if let Some(tp) = third_party("") {
        let song = tp.join("crystal-ttvs/Song/song.fdp");
        let s = pic("song.png", &["--face", song.to_str().expect("utf-8")]);
        assert!(
            region_diff(&plain, &s, 128, 0, 128, 0, 128) > 1000,
            "the Song head is another face"
        );
        let lit = s.chunks(3).filter(|p| *p != [0x28, 0x2c, 0x34]).count();
        assert!(lit > 128 * 128 / 5, "the Song head is drawn ({lit})");
    }
}

#[test]
fn output_paths_that_cannot_be_honoured_are_refused_untouched() {
    let dir = tempfile::tempdir().expect("temp");
    let f = root().join("fixtures/fap/xface_001.fap");
    let f = f.to_str().expect("utf-8");
    let full = dir.path().join("full");
    std::fs::create_dir(&full).expect("mkdir");
    std::fs::write(full.join("keep.txt"), "mine").expect("write");
    let r = run(
        "fap-view",
        &[
            f,
            "-o",
            full.to_str().expect("utf-8"),
            "--frames",
            "0..2",
            "--size",
            "32x32",
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("not an empty folder"), "{}", r.stderr);
    assert_eq!(std::fs::read_dir(&full).expect("dir").count(), 1);
    assert_eq!(view_code(&[f, "-o", "-"]), 2);
    let sheet = dir.path().join("s.png");
    let sheet = sheet.to_str().expect("utf-8");
    assert_eq!(view_code(&[f, "-o", sheet, "--sheet", "30x1"]), 2);
    let too_big = [f, "-o", sheet, "--sheet", "20x20", "--size", "1000x1000"];
    assert_eq!(view_code(&too_big), 2);
    // Nothing but the folder made above is left in the temporary folder.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(left, ["full"], "{left:?}");
}

/// A mono 16-bit WAV of `seconds` of a quiet tone.
fn wav(path: &Path, seconds: f32) {
    let rate = 8000u32;
    let n = (rate as f32 * seconds) as u32;
    let mut b = Vec::new();
    b.extend_from_slice(b"RIFF");
    b.extend_from_slice(&(36 + n * 2).to_le_bytes());
    b.extend_from_slice(b"WAVEfmt ");
    b.extend_from_slice(&16u32.to_le_bytes());
    b.extend_from_slice(&1u16.to_le_bytes());
    b.extend_from_slice(&1u16.to_le_bytes());
    b.extend_from_slice(&rate.to_le_bytes());
    b.extend_from_slice(&(rate * 2).to_le_bytes());
    b.extend_from_slice(&2u16.to_le_bytes());
    b.extend_from_slice(&16u16.to_le_bytes());
    b.extend_from_slice(b"data");
    b.extend_from_slice(&(n * 2).to_le_bytes());
    for i in 0..n {
        let s = ((i as f32 * 0.3).sin() * 2000.0) as i16;
        b.extend_from_slice(&s.to_le_bytes());
    }
    std::fs::write(path, b).expect("write wav");
}

/// Durations ffprobe reads from `mp4`: (the file's, the video's, the audio's), seconds.
fn probed(mp4: &Path) -> (f64, f64, f64) {
    let out = std::process::Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_entries",
            "format=duration:stream=codec_type,duration",
            "-of",
            "default=nw=1",
        ])
        .arg(mp4)
        .output()
        .expect("ffprobe runs");
    let text = String::from_utf8_lossy(&out.stdout);
    // Lines come as codec_type=…, duration=… for each stream, then the format's duration.
    let (mut kind, mut video, mut audio, mut file) = ("", None, None, None);
    for l in text.lines() {
        if let Some(k) = l.strip_prefix("codec_type=") {
            kind = if k == "video" { "video" } else { "audio" };
        } else if let Some(v) = l.strip_prefix("duration=") {
            let v: f64 = v.parse().unwrap_or_else(|_| panic!("{text}"));
            match (kind, video, audio) {
                ("video", None, _) => video = Some(v),
                ("audio", _, None) => audio = Some(v),
                _ => file = Some(v),
            }
            kind = "";
        }
    }
    match (file, video, audio) {
        (Some(f), Some(v), Some(a)) => (f, v, a),
        _ => panic!("ffprobe: {text}"),
    }
}

/// The number before ` s` after `after` in `text`.
fn seconds_after(text: &str, after: &str) -> f64 {
    let rest = text
        .split(after)
        .nth(1)
        .unwrap_or_else(|| panic!("{after:?} in {text}"));
    rest.split(" s")
        .next()
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("{text}"))
}

/// The MP4 length warning says what ffmpeg wrote: ffprobe's durations of MP4s whose sound is
/// shorter and longer than their video.
#[test]
fn the_mp4_length_warning_is_what_ffprobe_measures() {
    if !fap_tools::encode::have_ffmpeg() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "ffmpeg (Debian package ffmpeg) is missing under CI"
        );
        eprintln!("note: ffmpeg is not installed; skipping the MP4 length check");
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("g.fap");
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好，今天天气很好。",
            "-q",
            "-o",
            fap.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let frame_s = 1.0 / 25.0;
    const AAC_FRAME_S: f64 = 1024.0 / 8000.0;
    for audio_s in [0.5f32, 1.0, 2.0, 5.0] {
        let w = dir.path().join(format!("a{audio_s}.wav"));
        wav(&w, audio_s);
        let mp4 = dir.path().join(format!("a{audio_s}.mp4"));
        let r = run(
            "fap-view",
            &[
                fap.to_str().expect("utf-8"),
                "-o",
                mp4.to_str().expect("utf-8"),
                "--size",
                "32x32",
                "--audio",
                w.to_str().expect("utf-8"),
            ],
            None,
        );
        assert_eq!(r.code, 0, "{audio_s} s: {}", r.stderr);
        let said_audio = seconds_after(&r.stderr, "lasts ");
        let said_video = seconds_after(&r.stderr, "and the video ");
        let (file, video, audio) = probed(&mp4);
        let near = |a: f64, b: f64, within: f64| (a - b).abs() <= within;
        assert!(near(said_audio, f64::from(audio_s), 0.01), "{}", r.stderr);
        // Every frame is kept: the file and its video last as long as the stream.
        assert!(
            near(video, said_video, frame_s),
            "{audio_s} s: video {video}: {}",
            r.stderr
        );
        assert!(
            near(file, said_video, frame_s),
            "{audio_s} s: file {file}: {}",
            r.stderr
        );
        if said_audio > said_video {
            let cut = seconds_after(&r.stderr, "the audio's last ");
            assert!(
                r.stderr.contains("the MP4 lasts as long as the video"),
                "{}",
                r.stderr
            );
            // ffprobe's audio ends with the video (to an AAC frame: 128 ms at 8 kHz).
            assert!(
                near(audio, video, AAC_FRAME_S),
                "{audio_s} s: audio {audio}, video {video}"
            );
            assert!(
                near(cut, said_audio - audio, AAC_FRAME_S),
                "{audio_s} s: {}",
                r.stderr
            );
        } else {
            let silent = seconds_after(&r.stderr, "and its last ");
            assert!(
                r.stderr.contains("the MP4 keeps all of the video"),
                "{}",
                r.stderr
            );
            assert!(
                near(audio, said_audio, AAC_FRAME_S),
                "{audio_s} s: audio {audio}"
            );
            assert!(
                near(silent, file - audio, AAC_FRAME_S),
                "{audio_s} s: {}",
                r.stderr
            );
        }
    }
}

/// A WAV whose data chunk claims 4 GB but holds 1 s is refused (exit 1, nothing written),
/// not taken for a sound of 97,391 s.
#[test]
fn a_wav_that_claims_more_samples_than_it_holds_is_refused() {
    if !fap_tools::encode::have_ffmpeg() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "ffmpeg (Debian package ffmpeg) is missing under CI"
        );
        eprintln!("note: ffmpeg is not installed; skipping the WAV length check");
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let w = dir.path().join("big.wav");
    wav(&w, 1.0);
    let mut bytes = std::fs::read(&w).expect("read");
    bytes[40..44].copy_from_slice(&0xFFFF_FF00u32.to_le_bytes());
    std::fs::write(&w, &bytes).expect("write");
    let mp4 = dir.path().join("x.mp4");
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "-o",
            mp4.to_str().expect("utf-8"),
            "--audio",
            w.to_str().expect("utf-8"),
            "--size",
            "16x16",
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("the WAV's data chunk claims 4294967040 bytes of samples"),
        "{}",
        r.stderr
    );
    assert!(!mp4.exists());
}

#[test]
fn mp4_with_audio_and_without_ffmpeg() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("g.fap");
    assert_eq!(
        run(
            "fap-gen",
            &["--text", "你好", "-q", "-o", fap.to_str().expect("utf-8")],
            None
        )
        .code,
        0
    );
    let mp4 = dir.path().join("a.mp4");
    let (f, m) = (fap.to_str().expect("utf-8"), mp4.to_str().expect("utf-8"));
    // Without ffmpeg on the PATH: a clear message, exit 2, nothing written.
    let empty = tempfile::tempdir().expect("temp");
    let out = std::process::Command::new(crate::util::bin("fap-view"))
        .args([f, "-o", m, "--size", "64x64"])
        .env("PATH", empty.path())
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs ffmpeg"));
    assert!(!mp4.exists());
    if !fap_tools::encode::have_ffmpeg() {
        eprintln!("note: ffmpeg is not installed; skipping the MP4 encode with audio");
        return;
    }
    let w = dir.path().join("a.wav");
    wav(&w, 1.5);
    let r = run(
        "fap-view",
        &[
            f,
            "-o",
            m,
            "--size",
            "64x64",
            "--audio",
            w.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    // 1.5 s of audio for a stream of about 1.3 s: said, and what is cut.
    assert!(
        r.stderr.contains("warning:") && r.stderr.contains("the audio's last"),
        "{}",
        r.stderr
    );
    // Not a WAV: invalid content, checked before anything is rendered.
    let r = run(
        "fap-view",
        &[f, "-o", m, "--size", "64x64", "--audio", f],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("not a WAV file"), "{}", r.stderr);
    let r = run(
        "fap-view",
        &[f, "-o", m, "--size", "64x64", "--audio", "/nonexistent.wav"],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    let probe = std::process::Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_entries",
            "stream=codec_type",
            "-of",
            "csv=p=0",
            m,
        ])
        .output()
        .expect("ffprobe runs");
    let kinds = String::from_utf8_lossy(&probe.stdout);
    assert!(
        kinds.contains("video") && kinds.contains("audio"),
        "{kinds}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".fap-partial"))
        .collect();
    assert!(left.is_empty());
}

#[test]
fn a_progress_bar_on_terminals_and_silence_when_piped() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("g.fap");
    assert_eq!(
        run(
            "fap-gen",
            &[
                "--text",
                "你好世界",
                "-q",
                "-o",
                fap.to_str().expect("utf-8")
            ],
            None
        )
        .code,
        0
    );
    let gif = dir.path().join("a.gif");
    let cmd = format!(
        "{} {} -o {} --size 48x48",
        crate::util::bin("fap-view").display(),
        fap.display(),
        gif.display()
    );
    let piped = run(
        "fap-view",
        &[
            fap.to_str().expect("utf-8"),
            "-o",
            gif.to_str().expect("utf-8"),
            "--size",
            "48x48",
        ],
        None,
    );
    assert_eq!(piped.code, 0);
    assert!(piped.stderr.is_empty(), "piped: {}", piped.stderr);
    // `script` (util-linux) gives the program a terminal.
    let Ok(tty) = std::process::Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .output()
    else {
        eprintln!("note: `script` is not installed; skipping the terminal case");
        return;
    };
    assert!(tty.status.success());
    let shown = String::from_utf8_lossy(&tty.stdout);
    assert!(
        shown.contains("frames"),
        "no progress bar on a terminal: {shown:?}"
    );
}

#[test]
fn the_song_head_at_a_neutral_and_an_expressive_frame_front_and_side() {
    let Some(tp) = third_party("") else { return };
    let dir = tempfile::tempdir().expect("temp");
    let song = tp.join("crystal-ttvs/Song/song.fdp");
    let emotions = tp.join("crystal-ttvs/Expression/7_basic_emotion.fap");
    // Frames of that file: anger, disgust, fear, sadness, surprise, joy, neutral.
    let pic = |frame: &str, view: &str| {
        let out = dir.path().join(format!("{frame}_{view}.png"));
        let r = run(
            "fap-view",
            &[
                emotions.to_str().expect("utf-8"),
                "--face",
                song.to_str().expect("utf-8"),
                "-o",
                out.to_str().expect("utf-8"),
                "--frame",
                frame,
                "--view",
                view,
                "--size",
                "128x128",
                "--background",
                "000000",
            ],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        decode(&out).2
    };
    for view in ["front", "side"] {
        let neutral = pic("6", view);
        let surprise = pic("4", view);
        for img in [&neutral, &surprise] {
            let lit = img.chunks(3).filter(|p| *p != [0, 0, 0]).count();
            assert!(lit > 128 * 128 / 6, "{view}: the head is drawn ({lit})");
        }
        assert!(
            region_diff(&neutral, &surprise, 128, 0, 128, 0, 128) > 50,
            "{view}: surprise changes the face"
        );
    }
}

#[test]
fn a_frame_exports_as_obj_with_its_materials_and_textures() {
    let dir = tempfile::tempdir().expect("temp");
    let stream = dir.path().join("jaw.fap");
    // Frame 0 at rest, frame 1 with the jaw open and the brows raised.
    let mask = |faps: &[usize]| {
        (1..=68)
            .map(|n| if faps.contains(&n) { "1" } else { "0" })
            .collect::<Vec<_>>()
            .join(" ")
    };
    std::fs::write(
        &stream,
        format!(
            "2.1 jaw 25 2\n{}\n0\n{}\n1 600 300 300\n",
            mask(&[]),
            mask(&[3, 31, 32])
        ),
    )
    .expect("write");
    let mut faces: Vec<Vec<String>> = vec![Vec::new()];
    if let Some(tp) = third_party("") {
        let song = tp.join("crystal-ttvs/Song/song.fdp");
        faces.push(vec!["--face".into(), song.to_str().expect("utf-8").into()]);
    }
    for face in faces {
        let mut poses = Vec::new();
        for n in ["0", "1"] {
            let out = dir.path().join(format!("pose{n}.obj"));
            let mut args = vec![
                stream.to_str().expect("utf-8"),
                "--frame",
                n,
                "-o",
                out.to_str().expect("utf-8"),
            ];
            args.extend(face.iter().map(String::as_str));
            let r = run("fap-view", &args, None);
            assert_eq!(r.code, 0, "{}", r.stderr);
            let mtl = std::fs::read_to_string(dir.path().join(format!("pose{n}.mtl")))
                .expect("the .mtl beside the .obj");
            for line in mtl.lines().filter_map(|l| l.strip_prefix("map_Kd ")) {
                assert!(line.ends_with(".png"), "{line}");
                assert!(dir.path().join(line).is_file(), "{line} is written");
            }
            let v = run("fap-validate", &[out.to_str().expect("utf-8")], None);
            assert_eq!(v.code, 0, "{}", v.stdout);
            poses.push(obj_vertices(&out));
        }
        assert_eq!(poses[0].len(), poses[1].len());
        let moved = poses[0]
            .iter()
            .zip(&poses[1])
            .filter(|(a, b)| (a[1] - b[1]).abs() > 1e-3)
            .count();
        assert!(moved > 50, "{face:?}: only {moved} vertices moved");
        // Only the pose is exported: pictures' flags are refused.
        let out = dir.path().join("bad.obj");
        let r = run(
            "fap-view",
            &[
                stream.to_str().expect("utf-8"),
                "-o",
                out.to_str().expect("utf-8"),
                "--size",
                "64x64",
            ],
            None,
        );
        assert_eq!(r.code, 2, "{}", r.stderr);
        assert!(!out.exists());
    }
}

#[test]
fn deform_xface_plays_the_weights_as_xface_does() {
    let Some(tp) = third_party("") else { return };
    let song = tp.join("crystal-ttvs/Song/song.fdp");
    let stream = tp.join("crystal-ttvs/Fap/7_basic_emotion.fap");
    let dir = tempfile::tempdir().expect("temp");
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            stream.to_str().expect("utf-8"),
            "--face",
            song.to_str().expect("utf-8"),
            "--frame",
            "4",
            "--size",
            "128x128",
            "-o",
            out.to_str().expect("utf-8"),
        ];
        args.extend_from_slice(extra);
        let r = run("fap-view", &args, None);
        assert_eq!(r.code, 0, "{}", r.stderr);
        decode(&out).2
    };
    let standard = render("standard.png", &[]);
    let xface = render("xface.png", &["--deform", "xface"]);
    let both = render("both.png", &["--deform", "xface", "--xface-falloff"]);
    assert_ne!(standard, xface, "the two modes move Song differently");
    assert_eq!(
        xface, both,
        "--deform xface is Xface's player, raised cosine included"
    );
}

#[test]
fn standard_output_takes_the_forms_that_can_stream() {
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "-o",
            "-",
            "--to",
            "y4m",
            "--size",
            "32x32",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout_bytes.starts_with(b"YUV4MPEG2 W32 H32 F25:1"));
    let frames = r
        .stdout_bytes
        .windows(6)
        .filter(|w| w == b"FRAME\n")
        .count();
    // xface_001.fap's header declares 10 frames (`2.1 jaw_open_close 25 10`).
    assert_eq!(frames, 10);
    let r = run(
        "fap-view",
        &[
            "fixtures/fap/xface_001.fap",
            "--frame",
            "2",
            "-o",
            "-",
            "--to",
            "png",
            "--size",
            "32x32",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout_bytes.starts_with(b"\x89PNG"));
    for (args, message) in [
        (&["-o", "-"][..], "--to png, gif, apng or y4m"),
        (&["-o", "-", "--to", "mp4"][..], "an MP4 needs a file"),
        (&["-o", "x.png", "--to", "gif"][..], "names another form"),
        (&["--to", "gif"][..], "give -o too"),
    ] {
        let mut all = vec!["fixtures/fap/xface_001.fap"];
        all.extend_from_slice(args);
        let r = run("fap-view", &all, None);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(message), "{args:?}: {}", r.stderr);
        assert!(r.stdout.is_empty());
    }
}

#[test]
fn frames_rendered_on_several_threads_are_the_same_frames_in_order() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut outputs = Vec::new();
    for jobs in ["1", "3"] {
        let out = dir.path().join(format!("j{jobs}.y4m"));
        let r = run(
            "fap-view",
            &[
                "fixtures/fap/xface_001.fap",
                "--size",
                "48x48",
                "--jobs",
                jobs,
                "-o",
                out.to_str().expect("utf-8"),
            ],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        outputs.push(std::fs::read(&out).expect("y4m"));
    }
    assert_eq!(outputs[0], outputs[1]);
    let r = run(
        "fap-view",
        &["fixtures/fap/xface_001.fap", "--jobs", "0", "-o", "x.y4m"],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
}

/// `--plot-dominance`: the paper's Fig. 6 from a stream and its trace; the dominance panel
/// draws every segment of FAP 3 in its own colour, and a trace that is not one, or not
/// from the stream's run, is refused with exit 1 and a position.
#[test]
fn plot_dominance_draws_fig6() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = |name: &str| dir.path().join(name).to_str().expect("utf-8").to_owned();
    let r = run(
        "fap-gen",
        &[
            "fixtures/paper/fig6.ssml",
            "-o",
            &d("fig6.fap"),
            "--trace",
            &d("fig6.json"),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run(
        "fap-view",
        &[
            &d("fig6.fap"),
            "--plot-dominance",
            &d("fig6.json"),
            "--plot",
            "3,4,5,33",
            "-o",
            &d("fig6.png"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (w, h, px) = decode(&dir.path().join("fig6.png"));
    assert_eq!((w, h), (900, 640));
    // Seven segments define FAP 3 in Fig. 6 (two silences, er, b, a, neutral, surprise):
    // each has its own colour in the upper panel, the four FAPs theirs in the lower one.
    let colours = |y0: u32, y1: u32| {
        let mut seen = std::collections::BTreeSet::new();
        for y in y0..y1 {
            for x in 0..w {
                let i = ((y * w + x) * 3) as usize;
                let c = [px[i], px[i + 1], px[i + 2]];
                let grey = c[0].abs_diff(c[1]) < 12 && c[1].abs_diff(c[2]) < 12;
                if !grey {
                    seen.insert(c);
                }
            }
        }
        seen.len()
    };
    assert!(colours(0, h / 2) >= 6, "{}", colours(0, h / 2));
    assert!(colours(h / 2, h) >= 4, "{}", colours(h / 2, h));

    // Not a trace: exit 1 with line and column.
    std::fs::write(d("bad.json"), "{\"fps\": 25.0,\n  \"mode\": 3}").expect("write");
    let r = run(
        "fap-view",
        &[
            &d("fig6.fap"),
            "--plot-dominance",
            &d("bad.json"),
            "-o",
            &d("x.png"),
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("bad.json:2:"), "{}", r.stderr);
    assert!(!dir.path().join("x.png").exists());
    // A trace of another frame rate belongs to another run.
    let json = std::fs::read_to_string(d("fig6.json")).expect("trace");
    let other = json.replacen("\"fps\": 25.0", "\"fps\": 30.0", 1);
    assert_ne!(json, other, "the trace names its rate as `\"fps\": 25.0`");
    std::fs::write(d("other.json"), other).expect("write");
    let r = run(
        "fap-view",
        &[
            &d("fig6.fap"),
            "--plot-dominance",
            &d("other.json"),
            "-o",
            &d("x.png"),
        ],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("30 fps"), "{}", r.stderr);
    // A missing trace is an I/O error.
    let r = run(
        "fap-view",
        &[
            &d("fig6.fap"),
            "--plot-dominance",
            &d("none.json"),
            "-o",
            &d("x.png"),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
}

/// A PNG picture is anti-aliased by default (rendered at twice its size and averaged
/// down): along the head's outline against the background it has pixels between the two,
/// which `--supersample 1` does not; elsewhere the two pictures agree closely. Factors
/// outside 1-4 are usage errors.
#[test]
fn pictures_are_anti_aliased_unless_asked_not_to_be() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = generated_stream(dir.path());
    let f = fap.to_str().expect("utf-8");
    let picture = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec![
            f,
            "-o",
            out.to_str().expect("utf-8"),
            "--frame",
            "10",
            "--size",
            "160x160",
            "--background",
            "000000",
        ];
        args.extend_from_slice(extra);
        let r = run("fap-view", &args, None);
        assert_eq!(r.code, 0, "{}", r.stderr);
        decode(&out)
    };
    let (w, h, smooth) = picture("smooth.png", &[]);
    let (_, _, sharp) = picture("sharp.png", &["--supersample", "1"]);
    let (_, _, four) = picture("four.png", &["--supersample", "4"]);
    // Pixels of the outline: next to the background (black) on one side and to a lit pixel on
    // the other, in the sharp picture; there the smooth one blends.
    let lum = |px: &[u8], i: usize| u32::from(px[i]) + u32::from(px[i + 1]) + u32::from(px[i + 2]);
    let (mut edge, mut blended, mut differ) = (0, 0, 0u64);
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let i = ((y * w + x) * 3) as usize;
            differ += u64::from(lum(&smooth, i).abs_diff(lum(&sharp, i)));
            let left = i - 3;
            if lum(&sharp, left) == 0 && lum(&sharp, i) > 150 {
                edge += 1;
                if lum(&smooth, left) > 0 && lum(&smooth, left) < lum(&sharp, i) {
                    blended += 1;
                }
            }
        }
    }
    assert!(edge > 20, "{edge} outline pixels");
    assert!(
        blended * 2 > edge,
        "{blended} of {edge} outline pixels blended"
    );
    // On average the pictures differ by little (the same face, only its edges softened).
    let mean = differ as f64 / f64::from((w - 2) * (h - 2)) / 3.0;
    assert!(mean < 6.0, "mean difference {mean}");
    assert_ne!(smooth, four, "4× differs from 2×");
    // Animations and frame folders render at their own size by default: a folder's frame
    // is the picture asked not to be anti-aliased.
    let folder = dir.path().join("frames");
    let r = run(
        "fap-view",
        &[
            f,
            "-o",
            folder.to_str().expect("utf-8"),
            "--frames",
            "10..11",
            "--size",
            "160x160",
            "--background",
            "000000",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut frames: Vec<_> = std::fs::read_dir(&folder)
        .expect("the folder")
        .map(|e| e.expect("an entry").path())
        .collect();
    frames.sort();
    let frame = &frames[0];
    assert_eq!(
        decode(frame).2,
        sharp,
        "a folder's frame is not anti-aliased"
    );
    for bad in ["0", "5", "x"] {
        let out = dir.path().join("bad.png");
        let code = view_code(&[f, "-o", out.to_str().expect("utf-8"), "--supersample", bad]);
        assert_eq!(code, 2, "--supersample {bad}");
        assert!(!out.exists());
    }
}
