//! `fap-gen --audio`: speech from eSpeak NG in sync with the face, and the talking-head MP4
//! pipeline of the README. The onsets and closures are found in the WAV's samples by this
//! test's own analysis, not taken from what the program reports.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::util::{bin, ci, run};

/// The sentence: b, p and m initials before open vowels.
const BPM: &str = "爸爸买面包，妈妈怕跑步。";

/// True if eSpeak NG is on PATH; under CI its absence is a failure.
fn have_espeak() -> bool {
    let found = Command::new("espeak-ng").arg("--version").output().is_ok();
    if !found {
        assert!(
            !ci(),
            "espeak-ng (Debian package espeak-ng) is missing under CI"
        );
        eprintln!("note: espeak-ng is not installed; skipping the audio test");
    }
    found
}

struct Wav {
    rate: f64,
    samples: Vec<f64>,
}

fn read_wav(path: &Path) -> Wav {
    let mut r = hound::WavReader::open(path).expect("a WAV");
    let spec = r.spec();
    assert_eq!(
        (spec.channels, spec.bits_per_sample, spec.sample_format),
        (1, 16, hound::SampleFormat::Int),
        "16-bit PCM mono"
    );
    let samples = r
        .samples::<i16>()
        .map(|s| f64::from(s.expect("sample")) / 32768.0)
        .collect();
    Wav {
        rate: f64::from(spec.sample_rate),
        samples,
    }
}

/// RMS in 5 ms windows.
const WIN_S: f64 = 0.005;

fn envelope(w: &Wav) -> Vec<f64> {
    let n = (w.rate * WIN_S).round() as usize;
    w.samples
        .chunks(n)
        .map(|c| (c.iter().map(|s| s * s).sum::<f64>() / c.len() as f64).sqrt())
        .collect()
}

/// Times where the energy rises by 20 dB or more within 50 ms from a window that is
/// nearly silent relative to what follows, merged within 30 ms.
fn onsets(env: &[f64]) -> Vec<f64> {
    let peak = env.iter().copied().fold(0.0, f64::max);
    let mut out: Vec<f64> = Vec::new();
    for i in 1..env.len() {
        let ahead = env[i..(i + 10).min(env.len())]
            .iter()
            .copied()
            .fold(0.0, f64::max);
        if ahead >= 0.02 * peak && env[i - 1] < 0.1 * ahead && env[i] > env[i - 1] {
            let t = i as f64 * WIN_S;
            if out.last().is_none_or(|&l| t - l > 0.03) {
                out.push(t);
            }
        }
    }
    out
}

struct Generated {
    wav: Wav,
    trace: serde_json::Value,
    fap: fap_format::fap::Stream,
}

fn generate(dir: &Path, text: &str, fps: &str) -> Generated {
    let fap = dir.join("s.fap");
    let wav = dir.join("s.wav");
    let trace = dir.join("s.json");
    let r = run(
        "fap-gen",
        &[
            "--text",
            text,
            "--fps",
            fps,
            "-o",
            &fap.display().to_string(),
            "--audio",
            &wav.display().to_string(),
            "--trace",
            &trace.display().to_string(),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    Generated {
        wav: read_wav(&wav),
        trace: serde_json::from_slice(&std::fs::read(&trace).expect("trace")).expect("json"),
        fap: fap_format::fap::read(&std::fs::read(&fap).expect("fap")[..]).expect("a stream"),
    }
}

/// (syllable, start, end) from the trace.
fn syllables(trace: &serde_json::Value) -> Vec<(String, f64, f64)> {
    trace["syllables"]
        .as_array()
        .expect("syllables")
        .iter()
        .map(|s| {
            (
                s["syllable"].as_str().expect("name").to_owned(),
                s["start"].as_f64().expect("start"),
                s["end"].as_f64().expect("end"),
            )
        })
        .collect()
}

/// The inner-lip gap (model convention: FAP 3 − FAP 4 − FAP 5) at every frame.
fn lip_gap(stream: &fap_format::fap::Stream) -> Vec<f64> {
    let v = |f: &fap_format::fap::Frame, n: u8| {
        f64::from(f.value_or_zero(fap_format::FapId::new(n).expect("fap")))
    };
    stream
        .frames
        .iter()
        .map(|f| v(f, 3) - v(f, 4) - v(f, 5))
        .collect()
}

#[test]
fn every_syllable_starts_at_an_energy_onset_of_the_audio() {
    if !have_espeak() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let g = generate(dir.path(), BPM, "25");
    let found = onsets(&envelope(&g.wav));
    let syl = syllables(&g.trace);
    // 爸爸买面包，妈妈怕跑步。: two phrases of five syllables.
    assert_eq!(syl.len(), 10);
    for (name, start, _) in &syl {
        let nearest = found
            .iter()
            .map(|t| (t - start).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest <= 0.04,
            "{name} starts at {start:.3} s, {nearest:.3} s from the nearest onset; onsets {found:?}"
        );
    }
    // The pause at the comma is silence in the audio and in the face.
    let (_, _, end5) = &syl[4];
    let (_, start6, _) = &syl[5];
    assert!(start6 - end5 > 0.15, "a pause between {end5} and {start6}");
    let env = envelope(&g.wav);
    let peak = env.iter().copied().fold(0.0, f64::max);
    let quiet = |a: f64, b: f64| {
        env[(a / WIN_S).ceil() as usize..(b / WIN_S).floor() as usize]
            .iter()
            .all(|&e| e < 0.01 * peak)
    };
    assert!(quiet(end5 + 0.01, start6 - 0.07), "the comma is silent");
}

#[test]
fn bpm_closures_fall_in_the_quiet_before_the_release() {
    if !have_espeak() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    // 100 frames a second, so that a frame's position says where the closure is.
    let g = generate(dir.path(), BPM, "100");
    let env = envelope(&g.wav);
    let gap = lip_gap(&g.fap);
    let fps = 100.0;
    let mut checked = 0;
    for (name, start, end) in syllables(&g.trace) {
        if !["b", "p", "m"].iter().any(|i| name.starts_with(i)) {
            continue;
        }
        // The release: where the syllable's energy first reaches half its loudest.
        let w = |t: f64| ((t / WIN_S) as usize).min(env.len() - 1);
        let loudest = env[w(start)..w(end)].iter().copied().fold(0.0, f64::max);
        let release = (w(start)..w(end))
            .find(|&i| env[i] >= 0.5 * loudest)
            .map(|i| i as f64 * WIN_S)
            .expect("a release");
        // The closure: the most closed frame from 150 ms before the sound to its release.
        let from = ((start - 0.15) * fps).ceil().max(0.0) as usize;
        let to = (release * fps).floor() as usize;
        let (frame, closed) = (from..=to)
            .map(|f| (f, gap[f]))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("frames");
        let t = frame as f64 / fps;
        assert!(
            closed <= 0.0,
            "{name}: the lips do not close (gap {closed} at {t:.2} s)"
        );
        // At the closure the audio is quiet: a stop's silence, or a nasal's murmur
        // (at least 9 dB under the vowel), and the release is still to come.
        let here = env[w(t)];
        assert!(
            here < 0.35 * loudest && t < release,
            "{name}: closed at {t:.3} s, energy {:.3} of the loudest, release at {release:.3} s",
            here / loudest
        );
        checked += 1;
    }
    assert_eq!(checked, 10, "every syllable of the sentence");
}

#[test]
fn the_wav_lasts_as_long_as_the_stream() {
    if !have_espeak() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let g = generate(dir.path(), "你好，我们走吧。", "25");
    let wav_s = g.wav.samples.len() as f64 / g.wav.rate;
    let video_s = g.fap.frames.len() as f64 / 25.0;
    assert!(
        (wav_s - video_s).abs() <= 1.0 / 25.0,
        "{wav_s} s of audio, {video_s} s of video"
    );
    let peak = g.wav.samples.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    assert!(
        peak > 0.3 && peak < 0.99,
        "normalised without clipping: peak {peak}"
    );
    // No clicks: no sample-to-sample step bigger than speech makes at this level.
    let step = g
        .wav
        .samples
        .windows(2)
        .map(|p| (p[1] - p[0]).abs())
        .fold(0.0, f64::max);
    assert!(step < 0.5, "a step of {step}");
}

/// A stand-in for espeak-ng: a script that runs `body` (with `$out` the -w file).
fn fake_espeak(dir: &Path, body: &str) -> PathBuf {
    let path = dir.join("espeak-ng");
    let script = format!(
        "#!/bin/sh\nout=\nwhile [ $# -gt 0 ]; do case \"$1\" in -w) out=$2; shift 2;; *) shift;; esac; done\n{body}\n"
    );
    std::fs::write(&path, script).expect("write");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    }
    path
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn missing_or_failing_espeak_is_an_io_error_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).expect("mkdir");
    let fap = out.join("s.fap").display().to_string();
    let wav = out.join("s.wav").display().to_string();
    // Not on PATH.
    let empty = tempfile::tempdir().expect("temp");
    let o = Command::new(bin("fap-gen"))
        .args(["--text", "你好", "-o", &fap, "--audio", &wav])
        .env("PATH", empty.path())
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("apt-get install espeak-ng"), "{err}");
    // Not where --espeak says.
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "-o",
            &fap,
            "--audio",
            &wav,
            "--espeak",
            "/nonexistent/espeak-ng",
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("/nonexistent/espeak-ng"), "{}", r.stderr);
    // Failing: its message is passed on.
    let fake = fake_espeak(dir.path(), "echo 'no voice cmn-latn-pinyin' >&2; exit 1");
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "-o",
            &fap,
            "--audio",
            &wav,
            "--espeak",
            &fake.display().to_string(),
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("no voice cmn-latn-pinyin"),
        "{}",
        r.stderr
    );
    // An unwritable WAV path.
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "-o",
            &fap,
            "--audio",
            "/nonexistent/dir/s.wav",
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(names_in(&out).is_empty(), "{:?}", names_in(&out));
}

#[test]
fn syllables_espeak_cannot_say_get_a_warning_and_a_fallback() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("s.fap").display().to_string();
    let wav = dir.path().join("s.wav");
    // An engine that says nothing: silence of the duration model's length stands in.
    let silent = dir.path().join("silent.wav");
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: 22050,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(&silent, spec).expect("create");
    for _ in 0..4410 {
        w.write_sample(0i16).expect("write");
    }
    w.finalize().expect("finalize");
    let fake = fake_espeak(dir.path(), &format!("cp {} \"$out\"", silent.display()));
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "-o",
            &fap,
            "--audio",
            &wav.display().to_string(),
            "--espeak",
            &fake.display().to_string(),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("1:1: warning: eSpeak NG gave no sound for `ni2`"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains("gave no sound for `hao3`"),
        "{}",
        r.stderr
    );
    let stream = fap_format::fap::read(&std::fs::read(&fap).expect("fap")[..]).expect("stream");
    assert!(
        lip_gap(&stream).iter().any(|&g| g > 100.0),
        "the face still speaks"
    );
    assert!(read_wav(&wav).samples.iter().all(|&s| s == 0.0));
    // A real engine and an erhua syllable, which eSpeak NG would read as two.
    if !have_espeak() {
        return;
    }
    let r = run(
        "fap-gen",
        &[
            "--pinyin",
            "--text",
            "huar1",
            "-o",
            &fap,
            "--audio",
            &wav.display().to_string(),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("warning: eSpeak NG reads the erhua syllable `huar1` as two syllables; it is said as `hua1`"), "{}", r.stderr);
}

#[cfg(unix)]
#[test]
fn interrupting_synthesis_leaves_nothing_behind() {
    let dir = tempfile::tempdir().expect("temp");
    let tmp = dir.path().join("tmp");
    let out = dir.path().join("out");
    std::fs::create_dir(&tmp).expect("mkdir");
    std::fs::create_dir(&out).expect("mkdir");
    let started = dir.path().join("started");
    let fake = fake_espeak(
        dir.path(),
        &format!("touch {}; sleep 20", started.display()),
    );
    let mut child = Command::new(bin("fap-gen"))
        .args(["--text", "你好", "-o"])
        .arg(out.join("s.fap"))
        .arg("--audio")
        .arg(out.join("s.wav"))
        .arg("--espeak")
        .arg(&fake)
        .env("TMPDIR", &tmp)
        .spawn()
        .expect("starts");
    let t0 = std::time::Instant::now();
    while !started.exists() && t0.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(started.exists(), "the engine was started");
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let status = child.wait().expect("ends");
    assert_eq!(status.code(), Some(130));
    assert!(names_in(&out).is_empty(), "{:?}", names_in(&out));
    assert!(
        names_in(&tmp).is_empty(),
        "temporary files left: {:?}",
        names_in(&tmp)
    );
}

#[test]
fn readme_pipeline_makes_an_mp4_with_sound_of_one_length() {
    if !have_espeak() {
        return;
    }
    if !fap_tools::encode::have_ffmpeg() {
        assert!(!ci(), "ffmpeg is missing under CI");
        eprintln!("note: ffmpeg is not installed; skipping the MP4 pipeline");
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let d = |n: &str| dir.path().join(n).display().to_string();
    let r = run(
        "fap-gen",
        &[
            "fixtures/paper/joy.ssml",
            "-o",
            &d("joy.fap"),
            "--audio",
            &d("joy.wav"),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut faces: Vec<Vec<String>> = vec![vec![]];
    if let Some(tp) = crate::util::third_party("") {
        let song = tp.join("crystal-ttvs/Song/song.fdp");
        faces.push(vec!["--face".into(), song.display().to_string()]);
    }
    for face in faces {
        let mut args = vec![
            d("joy.fap"),
            "--audio".into(),
            d("joy.wav"),
            "-o".into(),
            d("joy.mp4"),
            "--size".into(),
            "96x96".into(),
        ];
        args.extend(face.iter().cloned());
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let r = run("fap-view", &args, None);
        assert_eq!(r.code, 0, "{face:?}: {}", r.stderr);
        assert!(!r.stderr.contains("warning"), "{face:?}: {}", r.stderr);
        let probe = Command::new("ffprobe")
            .args([
                "-v",
                "error",
                "-show_entries",
                "stream=codec_type,duration",
                "-of",
                "csv=p=0",
            ])
            .arg(d("joy.mp4"))
            .output()
            .expect("ffprobe runs");
        let text = String::from_utf8_lossy(&probe.stdout);
        let streams: Vec<(&str, f64)> = text
            .lines()
            .filter_map(|l| l.split_once(','))
            .map(|(k, v)| (k, v.trim().parse::<f64>().expect("duration")))
            .collect();
        let kinds: Vec<&str> = streams.iter().map(|s| s.0).collect();
        assert_eq!(kinds, ["video", "audio"], "{text}");
        assert!(
            (streams[0].1 - streams[1].1).abs() <= 1.0 / 25.0,
            "{face:?}: {text}"
        );
    }
}

#[test]
fn prosody_rate_speeds_up_audio_and_face_alike() {
    if !have_espeak() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let slow_dir = tempfile::tempdir().expect("temp");
    let slow = generate(slow_dir.path(), "<speak>我们走吧，好不好？</speak>", "25");
    let fast = generate(
        dir.path(),
        "<speak><prosody rate=\"2\">我们走吧，好不好？</prosody></speak>",
        "25",
    );
    let spoken = |g: &Generated| -> f64 { syllables(&g.trace).iter().map(|s| s.2 - s.1).sum() };
    let ratio = spoken(&slow) / spoken(&fast);
    assert!(ratio > 1.5 && ratio < 2.5, "syllables {ratio}× shorter");
    let (s, f) = (
        slow.wav.samples.len() as f64 / slow.wav.rate,
        fast.wav.samples.len() as f64 / fast.wav.rate,
    );
    assert!(f < 0.75 * s, "{f} s fast, {s} s slow");
    assert!((f - fast.fap.frames.len() as f64 / 25.0).abs() <= 0.04);
}

#[test]
fn timing_out_feeds_timing_back_exactly() {
    if !have_espeak() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let d = |n: &str| dir.path().join(n).display().to_string();
    let r = run(
        "fap-gen",
        &[
            "--text",
            BPM,
            "-o",
            &d("a.fap"),
            "--audio",
            &d("a.wav"),
            "--timing-out",
            &d("a.tsv"),
            "--trace",
            &d("a.json"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let tsv = std::fs::read_to_string(d("a.tsv")).expect("tsv");
    assert!(tsv.starts_with("# start_s\tend_s\tsyllable"), "{tsv}");
    // The header line and one line for each of BPM's ten syllables.
    assert_eq!(tsv.lines().count(), 11, "{tsv}");
    let r = run(
        "fap-gen",
        &[
            "--text",
            BPM,
            "--timing",
            &d("a.tsv"),
            "-o",
            &d("b.fap"),
            "--trace",
            &d("b.json"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(d(p)).expect("trace")).expect("json")
    };
    let (a, b) = (syllables(&read("a.json")), syllables(&read("b.json")));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.0, y.0);
        assert!(
            (x.1 - y.1).abs() < 1e-4 && (x.2 - y.2).abs() < 1e-4,
            "{x:?} {y:?}"
        );
    }
}

#[test]
fn a_mark_is_where_it_falls_in_the_audio() {
    if !have_espeak() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let g = generate(
        dir.path(),
        "<speak><mark name=\"start\"/>你好<break time=\"800ms\"/><mark name=\"pause\"/>世界\
         <break time=\"1s\"/><mark name=\"end\"/></speak>",
        "25",
    );
    let syl = syllables(&g.trace);
    assert_eq!(syl.len(), 4, "{syl:?}");
    let marks: Vec<(String, f64)> = g.trace["marks"]
        .as_array()
        .expect("marks")
        .iter()
        .map(|m| {
            (
                m["name"].as_str().expect("name").to_owned(),
                m["t"].as_f64().expect("t"),
            )
        })
        .collect();
    let names: Vec<&str> = marks.iter().map(|m| m.0.as_str()).collect();
    assert_eq!(names, ["start", "pause", "end"]);
    // The first mark is before the first syllable sounds; the second after the pause, not
    // at the end of the syllable before it.
    assert!(marks[0].1 <= syl[0].1, "{marks:?} {syl:?}");
    assert!(
        marks[1].1 >= syl[1].2 + 0.75 && marks[1].1 <= syl[2].1 + 1e-6,
        "{marks:?} {syl:?}"
    );
    // The last one after the break at the end, which the stream (its frames of 1/25 s
    // each) and the WAV reach.
    let end = marks[2].1;
    assert!(end >= syl[3].2 + 0.95, "{marks:?} {syl:?}");
    let stream_s = g.fap.frames.len() as f64 / 25.0;
    let wav_s = g.wav.samples.len() as f64 / g.wav.rate;
    assert!(stream_s >= end && wav_s >= end, "{end} {stream_s} {wav_s}");
}
