//! `fap-gen --align`: the face timed by a recording it did not make. The recordings are
//! made here with known onsets: eSpeak NG syllables in other voices, speeds and pitches,
//! laid out with gaps and pauses of this test's choosing, then pitch-shifted, noised,
//! reverberated and converted by sox and ffmpeg. Crystal TTVS's Putonghua demo (a real
//! recording with its own syllable times) is aligned as well when ../shared is present.
//!
//! The accuracy table printed here (`cargo test -p fap-tools --test cli align -- --nocapture`)
//! is the one in docs/audio.md.

use std::path::{Path, PathBuf};
use std::process::Command;

use fap_tools::speech::track;

use crate::util::{have, run};

/// The sentence: b, p and m initials, stops, and two pauses.
const TEXT: &str = "ba4 ba5 mai3 le5 yi4 ben3 xin1 shu1, ma1 ma5 pao3 bu4 hui2 jia1, peng2 you5 men5 dou1 hen3 gao1 xing4.";

/// Another sentence, for the recording that does not match.
const OTHER: &str = "ta1 zuo2 tian1 qu4 le5 shang4 hai3, jin1 tian1 zao3 shang4 hui2 lai2 le5.";

/// A voice of eSpeak NG's Mandarin pinyin reader.
#[derive(Clone, Copy)]
struct Voice {
    variant: &'static str,
    speed: u32,
    pitch: u32,
}

/// Where a syllable is in a made recording, seconds.
#[derive(Clone, Debug)]
struct Truth {
    syllable: String,
    onset: f64,
    /// Where the lips are closed: the silence before a b or p burst, an m's murmur.
    closure: Option<(f64, f64)>,
}

/// A deterministic stream of numbers in 0..1.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn say(dir: &Path, text: &str, v: Voice) -> (Vec<i16>, u32) {
    let wav = dir.join("clip.wav");
    let status = Command::new("espeak-ng")
        .args(["-v", &format!("cmn-latn-pinyin+{}", v.variant)])
        .args(["-s", &v.speed.to_string(), "-p", &v.pitch.to_string(), "-w"])
        .arg(&wav)
        .arg(text)
        .status()
        .expect("espeak-ng runs");
    assert!(status.success());
    let mut r = hound::WavReader::open(&wav).expect("a WAV");
    let rate = r.spec().sample_rate;
    let samples = r.samples::<i16>().map(|s| s.expect("sample")).collect();
    (samples, rate)
}

fn write_wav(path: &Path, rate: u32, samples: &[i16]) {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).expect("create");
    for &s in samples {
        w.write_sample(s).expect("write");
    }
    w.finalize().expect("finalize");
}

/// The syllables of a pinyin text, each with whether a pause follows it.
fn syllables(text: &str) -> Vec<(String, bool)> {
    text.split_whitespace()
        .map(|w| {
            let pause = w.ends_with([',', '.']);
            (w.trim_end_matches([',', '.']).to_owned(), pause)
        })
        .collect()
}

/// Says `text` a syllable at a time in `voice`, with gaps, closures before stops and pauses
/// at punctuation of lengths drawn from `seed`; returns the WAV and where each syllable is.
fn record(dir: &Path, name: &str, text: &str, voice: Voice, seed: u64) -> (PathBuf, Vec<Truth>) {
    record_pausing(dir, name, text, voice, seed, (0.3, 0.55))
}

/// [`record`] with pauses at punctuation from `pauses.0` to `pauses.1` seconds.
fn record_pausing(
    dir: &Path,
    name: &str,
    text: &str,
    voice: Voice,
    seed: u64,
    pauses: (f64, f64),
) -> (PathBuf, Vec<Truth>) {
    let mut rng = Lcg(seed);
    let mut out: Vec<i16> = Vec::new();
    let mut truth = Vec::new();
    let mut rate = 22_050;
    let secs = |n: usize, rate: u32| n as f64 / f64::from(rate);
    let silence = |out: &mut Vec<i16>, s: f64, rate: u32| {
        out.extend(std::iter::repeat_n(0i16, (s * f64::from(rate)) as usize));
    };
    let mut first = true;
    let mut prev_end = 0.0;
    for (syl, pause) in syllables(text) {
        let (clip, r) = say(dir, &syl, voice);
        rate = r;
        if first {
            silence(&mut out, 0.25 + 0.1 * rng.next(), rate);
            first = false;
        }
        let stop = ["b", "p", "d", "t", "g", "k", "j", "q", "z", "c"]
            .iter()
            .any(|i| syl.starts_with(i));
        silence(&mut out, 0.05 * rng.next(), rate);
        if stop {
            silence(&mut out, 0.05 + 0.04 * rng.next(), rate);
        }
        let e = track::measure(&clip, rate).expect("eSpeak NG said it");
        let onset = secs(out.len(), rate);
        let part = &clip[e.onset..e.offset];
        let fade = (0.005 * f64::from(rate)) as usize;
        for (k, &s) in part.iter().enumerate() {
            let edge = k.min(part.len() - 1 - k);
            let g = if edge < fade {
                edge as f64 / fade as f64
            } else {
                1.0
            };
            out.push((f64::from(s) * g) as i16);
        }
        let release = onset + secs(e.release - e.onset, rate);
        let end = secs(out.len(), rate);
        let closure = if syl.starts_with('b') || syl.starts_with('p') {
            Some((prev_end, onset))
        } else if syl.starts_with('m') {
            Some((onset, release))
        } else {
            None
        };
        truth.push(Truth {
            syllable: syl,
            onset,
            closure,
        });
        prev_end = end;
        if pause {
            silence(
                &mut out,
                pauses.0 + (pauses.1 - pauses.0) * rng.next(),
                rate,
            );
        }
    }
    silence(&mut out, 0.4, rate);
    let path = dir.join(format!("{name}.wav"));
    write_wav(&path, rate, &out);
    (path, truth)
}

/// Runs sox with `args` (input and output included), repeatably (`-R`: the same noise and
/// dither on every run).
fn sox(args: &[&str]) {
    let s = Command::new("sox")
        .arg("-R")
        .args(args)
        .status()
        .expect("sox runs");
    assert!(s.success(), "sox {args:?}");
}

/// What an alignment gave: onsets, the b/p/m visemes' times, the confidence.
struct Found {
    onsets: Vec<(String, f64)>,
    /// For each b/p/m syllable of the trace: (syllable, t_c of its "b" viseme).
    lips: Vec<(String, f64)>,
    confidence: f64,
}

fn align(dir: &Path, text: &str, wav: &Path) -> Result<Found, (i32, String)> {
    let tsv = dir.join("found.tsv");
    let trace = dir.join("trace.json");
    let fap = dir.join("found.fap");
    let _ = std::fs::remove_file(&fap);
    let r = run(
        "fap-gen",
        &[
            "--pinyin",
            "--text",
            text,
            "--align",
            wav.to_str().expect("utf-8"),
            "--timing-out",
            tsv.to_str().expect("utf-8"),
            "--trace",
            trace.to_str().expect("utf-8"),
            "-o",
            fap.to_str().expect("utf-8"),
        ],
        None,
    );
    if r.code != 0 {
        assert!(!fap.exists(), "a refused alignment writes no stream");
        return Err((r.code, r.stderr));
    }
    let onsets = std::fs::read_to_string(&tsv)
        .expect("tsv")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            (c[2].to_owned(), c[0].parse().expect("start"))
        })
        .collect();
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&trace).expect("trace")).expect("json");
    let lips = t["segments"]
        .as_array()
        .expect("segments")
        .iter()
        .filter(|s| s["kind"] == "viseme" && s["label"] == "b")
        .map(|s| {
            (
                s["syllable"].as_str().expect("syllable").to_owned(),
                s["t_c"].as_f64().expect("t_c"),
            )
        })
        .collect();
    let confidence = r
        .stderr
        .split("confidence ")
        .nth(1)
        .and_then(|s| s.split(';').next())
        .and_then(|s| s.parse().ok())
        .expect("the summary gives the confidence");
    Ok(Found {
        onsets,
        lips,
        confidence,
    })
}

/// The `q`-quantile (nearest rank) of `v`.
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// Scores `found` against `truth`: (median ms, 90th percentile ms, max ms, closures
/// inside, closures).
fn score(truth: &[Truth], found: &Found) -> (f64, f64, f64, usize, usize) {
    assert_eq!(truth.len(), found.onsets.len());
    let errors: Vec<f64> = truth
        .iter()
        .zip(&found.onsets)
        .map(|(t, (s, f))| {
            assert_eq!(&t.syllable, s);
            (f - t.onset).abs() * 1000.0
        })
        .collect();
    let mut inside = 0;
    let mut closures = 0;
    let mut lips = found.lips.iter();
    for (t, (_, f)) in truth.iter().zip(&found.onsets) {
        let mut note = String::new();
        if let Some((c0, c1)) = t.closure {
            closures += 1;
            // The trace lists the b visemes in order; the next one of this syllable is its own.
            let lip = lips.by_ref().find(|(s, _)| s == &t.syllable).map(|l| l.1);
            if lip.is_some_and(|t_c| (c0 - 1e-3..=c1 + 1e-3).contains(&t_c)) {
                inside += 1;
            } else {
                note = format!(" closure {c0:.3}..{c1:.3}, lips closed at {lip:?}");
            }
        }
        if (f - t.onset).abs() > 0.08 || !note.is_empty() {
            eprintln!(
                "  {}: true onset {:.3}, found {f:.3}{note}",
                t.syllable, t.onset
            );
        }
    }
    (
        quantile(&errors, 0.5),
        quantile(&errors, 0.9),
        quantile(&errors, 1.0),
        inside,
        closures,
    )
}

#[test]
fn aligned_onsets_meet_the_goals_on_every_recording() {
    if !have("espeak-ng", "espeak-ng") {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let d = dir.path();
    let voices = [
        (
            "eSpeak NG f2, 150 wpm",
            Voice {
                variant: "f2",
                speed: 150,
                pitch: 50,
            },
            1,
        ),
        (
            "eSpeak NG m3, 210 wpm",
            Voice {
                variant: "m3",
                speed: 210,
                pitch: 40,
            },
            2,
        ),
        (
            "eSpeak NG f4, 130 wpm, pitch 80",
            Voice {
                variant: "f4",
                speed: 130,
                pitch: 80,
            },
            3,
        ),
    ];
    let mut cases: Vec<(String, PathBuf, Vec<Truth>)> = Vec::new();
    for (k, (name, v, seed)) in voices.iter().enumerate() {
        let (wav, truth) = record(d, &format!("voice{k}"), TEXT, *v, *seed);
        cases.push(((*name).to_owned(), wav, truth));
    }
    if have("sox", "sox") {
        let base = cases[0].1.clone();
        let truth = cases[0].2.clone();
        let p = |n: &str| d.join(n);
        let b = base.to_str().expect("utf-8");
        let pitch = p("pitch.wav");
        sox(&[b, pitch.to_str().expect("utf-8"), "pitch", "-400"]);
        cases.push((
            "f2, pitch shifted down 4 semitones (sox pitch -400)".into(),
            pitch,
            truth.clone(),
        ));
        let reverb = p("reverb.wav");
        sox(&[
            b,
            reverb.to_str().expect("utf-8"),
            "reverb",
            "50",
            "50",
            "100",
        ]);
        cases.push((
            "f2, reverb (sox reverb 50 50 100)".into(),
            reverb,
            truth.clone(),
        ));
        let seconds: f64 = hound::WavReader::open(&base)
            .map(|r| f64::from(r.duration()) / f64::from(r.spec().sample_rate))
            .expect("wav");
        let noise = p("noise.wav");
        sox(&[
            "-n",
            "-r",
            "22050",
            "-b",
            "16",
            "-c",
            "1",
            noise.to_str().expect("utf-8"),
            "synth",
            &format!("{seconds}"),
            "whitenoise",
            "vol",
            "0.05",
        ]);
        let noisy = p("noisy.wav");
        sox(&[
            "-m",
            b,
            noise.to_str().expect("utf-8"),
            noisy.to_str().expect("utf-8"),
        ]);
        cases.push((
            "f2, white noise (SNR about 15 dB)".into(),
            noisy,
            truth.clone(),
        ));
        let m3 = cases[1].1.to_str().expect("utf-8").to_owned();
        let stereo = p("stereo.wav");
        sox(&[
            &m3,
            "-r",
            "44100",
            "-c",
            "2",
            "-b",
            "24",
            stereo.to_str().expect("utf-8"),
        ]);
        cases.push((
            "m3 as 44.1 kHz stereo 24-bit".into(),
            stereo,
            cases[1].2.clone(),
        ));
        let float = p("float.wav");
        sox(&[
            &m3,
            "-r",
            "16000",
            "-e",
            "floating-point",
            "-b",
            "32",
            float.to_str().expect("utf-8"),
        ]);
        cases.push((
            "m3 as 16 kHz 32-bit float".into(),
            float,
            cases[1].2.clone(),
        ));
    }
    if have("ffmpeg", "ffmpeg") {
        let flac = d.join("voice.flac");
        let s = Command::new("ffmpeg")
            .args(["-v", "error", "-y", "-i"])
            .arg(&cases[2].1)
            .arg(&flac)
            .status()
            .expect("ffmpeg runs");
        assert!(s.success());
        cases.push((
            "f4 as FLAC (through ffmpeg)".into(),
            flac,
            cases[2].2.clone(),
        ));
    }
    println!(
        "| recording | syllables | median | 90th pct | worst | b/p/m closed inside the true closure | confidence |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    for (name, wav, truth) in &cases {
        let found = align(d, TEXT, wav).unwrap_or_else(|(c, e)| panic!("{name}: exit {c}: {e}"));
        let (median, p90, worst, inside, closures) = score(truth, &found);
        println!(
            "| {name} | {} | {median:.0} ms | {p90:.0} ms | {worst:.0} ms | {inside} of {closures} | {:.2} |",
            truth.len(),
            found.confidence
        );
        assert!(median <= 40.0, "{name}: median {median} ms");
        assert!(p90 <= 80.0, "{name}: 90th percentile {p90} ms");
        assert!(
            inside == closures,
            "{name}: b/p/m closures {inside} of {closures}"
        );
        assert!(found.confidence >= 0.5, "{name}");
    }
}

#[test]
fn a_repeated_phrase_is_aligned_to_its_own_repetition() {
    if !have("espeak-ng", "espeak-ng") {
        return;
    }
    // The same phrase 16 times over (about 50 s: long enough for the multiscale search's
    // coarse levels), with pauses from 0.1 s to 1.6 s where eSpeak NG's reference has one
    // length: a path that slipped would give a repetition's syllables to the next one.
    const PHRASE: &str = "ma1 ma5 pao3 bu4 hui2 jia1,";
    const TIMES: usize = 16;
    let text = vec![PHRASE; TIMES].join(" ");
    let dir = tempfile::tempdir().expect("temp");
    let d = dir.path();
    let v = Voice {
        variant: "m3",
        speed: 170,
        pitch: 45,
    };
    let (wav, truth) = record_pausing(d, "repeated", &text, v, 11, (0.1, 1.6));
    let found = align(d, &text, &wav).unwrap_or_else(|(c, e)| panic!("exit {c}: {e}"));
    let per = truth.len() / TIMES;
    let (median, p90, worst, inside, closures) = score(&truth, &found);
    println!(
        "repeated phrase ({TIMES} times, {} syllables): median {median:.0} ms, 90th pct {p90:.0} ms, worst {worst:.0} ms, closures {inside} of {closures}",
        truth.len()
    );
    for (k, (t, (s, f))) in truth.iter().zip(&found.onsets).enumerate() {
        let rep = k / per;
        let from = truth[rep * per].onset - 0.1;
        let to = truth
            .get((rep + 1) * per)
            .map_or(f64::INFINITY, |n| n.onset);
        assert!(
            (from..to).contains(f),
            "{s} of repetition {rep} found at {f:.3}, outside its repetition {from:.3}..{to:.3} (true onset {:.3})",
            t.onset
        );
    }
    assert!(median <= 40.0 && p90 <= 80.0, "{median} {p90}");
    assert_eq!(inside, closures);
}

/// Crystal TTVS's syllable file: (syllable, start) with the pauses before each.
fn crystal_truth(text: &str) -> Vec<Truth> {
    let mut t = 0.0;
    let mut out = Vec::new();
    for l in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let c: Vec<&str> = l.split_whitespace().collect();
        let start = t + c[1].parse::<f64>().expect("pause");
        t = start + c[2].parse::<f64>().expect("duration");
        out.push(Truth {
            syllable: format!("{}{}", c[0], c[4]),
            onset: start,
            closure: None,
        });
    }
    out
}

#[test]
fn crystal_ttvs_putonghua_demo_meets_the_goals() {
    let Some(tp) = crate::util::third_party("crystal-ttvs/Demo") else {
        return;
    };
    if !have("espeak-ng", "espeak-ng") {
        return;
    }
    let demo = tp;
    let truth =
        crystal_truth(&std::fs::read_to_string(demo.join("demoPutonghua.txt")).expect("txt"));
    let text: Vec<&str> = truth.iter().map(|t| t.syllable.as_str()).collect();
    let dir = tempfile::tempdir().expect("temp");
    let found = align(dir.path(), &text.join(" "), &demo.join("demoPutonghua.wav"))
        .unwrap_or_else(|(c, e)| panic!("exit {c}: {e}"));
    let (median, p90, worst, _, _) = score(&truth, &found);
    println!(
        "| Crystal TTVS demoPutonghua.wav (a recording, 16 kHz) | {} | {median:.0} ms | {p90:.0} ms | {worst:.0} ms | (no b/p/m) | {:.2} |",
        truth.len(),
        found.confidence
    );
    assert!(median <= 40.0 && p90 <= 80.0, "{median} {p90}");
    // The wrong text for it is refused.
    let (code, e) = align(dir.path(), TEXT, &demo.join("demoPutonghua.wav"))
        .err()
        .expect("refused");
    assert_eq!(code, 1, "{e}");
}

#[test]
fn a_recording_that_does_not_match_the_text_is_refused() {
    if !have("espeak-ng", "espeak-ng") {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let d = dir.path();
    let v = Voice {
        variant: "f2",
        speed: 160,
        pitch: 50,
    };
    let (wav, _) = record(d, "text", TEXT, v, 7);
    let (other, _) = record(d, "other", OTHER, v, 8);
    let first_phrase = "ba4 ba5 mai3 le5";
    let (short, _) = record(d, "short", first_phrase, v, 9);
    let long_text = format!("{TEXT} {TEXT} {TEXT}");
    let (long, _) = record(d, "long", &long_text, v, 10);
    let silent = d.join("silent.wav");
    write_wav(&silent, 16_000, &vec![0i16; 48_000]);
    let noise = d.join("noise.wav");
    let mut rng = Lcg(3);
    let samples: Vec<i16> = (0..64_000)
        .map(|_| ((rng.next() - 0.5) * 12_000.0) as i16)
        .collect();
    write_wav(&noise, 16_000, &samples);
    for (what, text, audio, says) in [
        (
            "the wrong sentence",
            TEXT,
            &other,
            "does not sound like the text",
        ),
        (
            "the wrong sentence, other way round",
            OTHER,
            &wav,
            "does not sound like the text",
        ),
        ("silence", TEXT, &silent, "has no speech"),
        ("white noise", TEXT, &noise, "does not sound like the text"),
        (
            "far fewer syllables than the text",
            TEXT,
            &short,
            "does not sound like the text",
        ),
        (
            "far more syllables than the text",
            first_phrase,
            &long,
            "does not sound like the text",
        ),
    ] {
        let (code, e) = align(d, text, audio)
            .err()
            .unwrap_or_else(|| panic!("{what}: accepted"));
        assert_eq!(code, 1, "{what}: {e}");
        assert!(e.contains(says), "{what}: {e}");
    }
    // The same recording is accepted for its own text, and a low enough threshold takes
    // anything (a caller's choice).
    assert!(align(d, TEXT, &wav).is_ok());
    let r = run(
        "fap-gen",
        &[
            "--pinyin",
            "--text",
            TEXT,
            "--align",
            other.to_str().expect("utf-8"),
            "--min-confidence",
            "0",
            "-o",
            "/dev/null",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn align_flags_and_missing_programs_are_reported() {
    let dir = tempfile::tempdir().expect("temp");
    let d = dir.path();
    let wav = d.join("x.wav");
    write_wav(&wav, 16_000, &[0i16; 1600]);
    let w = wav.to_str().expect("utf-8");
    for (args, says) in [
        (vec!["--align", w, "-o", "/dev/null"], "give a text file"),
        (
            vec!["--text", "你好", "--align", w, "--min-confidence", "2"],
            "--min-confidence 2",
        ),
        (
            vec![
                "--text",
                "你好",
                "--align",
                w,
                "--timing",
                "fixtures/timing/words.srt",
            ],
            "cannot be used with",
        ),
        (vec!["--text", "你好", "--espeak", "/bin/true"], "--audio"),
    ] {
        let r = run("fap-gen", &args, None);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
    }
    // A missing recording is an I/O error; a recording that is no WAV needs ffmpeg, and
    // without it the message names the package.
    let r = run(
        "fap-gen",
        &[
            "--text",
            "你好",
            "--align",
            "/nonexistent.wav",
            "-o",
            "/dev/null",
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    let flac = d.join("speech.flac");
    std::fs::write(&flac, b"fLaC not really").expect("write");
    let bin_dir = d.join("bin");
    std::fs::create_dir(&bin_dir).expect("mkdir");
    let espeak = Command::new("sh")
        .args(["-c", "command -v espeak-ng"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .filter(|p| !p.is_empty());
    let mut cmd = Command::new(crate::util::bin("fap-gen"));
    cmd.args(["--text", "你好", "--align"])
        .arg(&flac)
        .args(["-o", "/dev/null"]);
    cmd.env("PATH", &bin_dir);
    if let Some(e) = &espeak {
        cmd.args(["--espeak", e]);
    }
    let out = cmd.output().expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    if espeak.is_some() {
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("apt-get install ffmpeg"), "{stderr}");
    }
}

#[test]
fn marks_are_where_they_fall_in_the_recording() {
    if !have("espeak-ng", "espeak-ng") {
        return;
    }
    let dir = tempfile::tempdir().expect("temp");
    let d = dir.path();
    let v = Voice {
        variant: "f2",
        speed: 150,
        pitch: 50,
    };
    // The recording's speech starts before 0.3 s (the duration model's lead), and pauses
    // from 0.5 s to 0.6 s after the comma.
    let (wav, truth) = record_pausing(d, "marked", "ni3 hao3, shi4 jie4.", v, 3, (0.5, 0.6));
    assert!(truth[0].onset < 0.3, "{truth:?}");
    let text = "<speak><mark name=\"start\"/>ni3 hao3, <mark name=\"pause\"/>shi4 jie4.</speak>";
    align(d, text, &wav).unwrap_or_else(|(c, e)| panic!("exit {c}: {e}"));
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("trace.json")).expect("trace"))
            .expect("json");
    let at = |name: &str| -> f64 {
        t["marks"]
            .as_array()
            .expect("marks")
            .iter()
            .find(|m| m["name"] == name)
            .and_then(|m| m["t"].as_f64())
            .unwrap_or_else(|| panic!("no mark {name}: {t}"))
    };
    let syl = |k: usize, end: &str| t["syllables"][k][end].as_f64().expect("syllable");
    assert!(at("start") <= syl(0, "start"), "{}", t["marks"]);
    // In the pause: after hao3 has ended, not at its end, and by shi4's start.
    assert!(
        at("pause") >= syl(1, "end") + 0.1 && at("pause") <= syl(2, "start") + 1e-6,
        "{} {}",
        t["marks"],
        t["syllables"]
    );
}
