//! The rig forms: `fap-gen --format` and `fap-convert --to` for ARKit (Live Link Face CSV,
//! arkit-json), TalkingHead, Rhubarb and VRM, Live Link Face recordings read back, and the
//! rig weights of live lines.

use crate::util::run;

fn temp() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

fn json(bytes: &[u8]) -> serde_json::Value {
    serde_json::from_slice(bytes).expect("valid JSON")
}

#[test]
fn every_rig_form_is_written_from_a_generated_sentence() {
    let dir = temp();
    let out = |ext: &str| dir.path().join(format!("joy.{ext}"));
    // The sentence's frames, counted in its own `.fap`: every rig form has one entry each.
    let fap = out("fap");
    let r = run(
        "fap-gen",
        &[
            "fixtures/paper/joy.ssml",
            "-o",
            &fap.to_string_lossy(),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let joy_frames = fap_format::fap::Stream::open(&fap)
        .expect("the .fap reads back")
        .frames
        .len();
    assert_eq!(joy_frames, 127);
    for (format, ext) in [
        ("arkit-csv", "csv"),
        ("arkit-json", "arkit.json"),
        ("talkinghead-json", "th.json"),
        ("rhubarb-json", "rhubarb.json"),
        ("vrm-json", "vrm.json"),
    ] {
        let path = out(ext);
        let r = run(
            "fap-gen",
            &[
                "fixtures/paper/joy.ssml",
                "--format",
                format,
                "-o",
                &path.to_string_lossy(),
                "-q",
            ],
            None,
        );
        assert_eq!(r.code, 0, "{format}: {}", r.stderr);
        let bytes = std::fs::read(&path).expect("written");
        match format {
            "arkit-csv" => {
                let text = String::from_utf8(bytes).expect("text");
                let mut lines = text.lines();
                let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
                // Live Link Face's columns: the timecode, the shape count, the 52 ARKit
                // shapes and 9 head and eye turns (52 + 9 = 61 shapes).
                assert_eq!(header.len(), 63);
                assert_eq!(
                    &header[..3],
                    ["Timecode", "BlendShapeCount", "EyeBlinkLeft"]
                );
                assert_eq!(header[62], "RightEyeRoll");
                let rows: Vec<&str> = lines.collect();
                assert_eq!(rows.len(), 127, "one row per frame");
                assert_eq!(rows.len(), joy_frames);
                // Frame 1 is at 1/25 s = 0.04 s; Live Link Face's timecode counts 60 frames a
                // second, so that is its frame 2.4.
                assert!(rows[1].starts_with("00:00:00:02.400,61,"), "{}", rows[1]);
            }
            "arkit-json" => {
                let doc = json(&bytes);
                assert_eq!(doc["shapes"].as_array().map(Vec::len), Some(52));
                let frames = doc["frames"].as_array().expect("frames");
                assert_eq!(frames.len(), 127);
                assert_eq!(frames.len(), joy_frames);
                let smile = frames
                    .iter()
                    .map(|f| f["weights"]["mouthSmileLeft"].as_f64().unwrap_or(0.0))
                    .fold(0.0, f64::max);
                assert!(smile > 0.9, "a joy sentence smiles: {smile}");
            }
            "talkinghead-json" => {
                let doc = json(&bytes);
                for key in [
                    "visemes",
                    "vtimes",
                    "vdurations",
                    "words",
                    "wtimes",
                    "wdurations",
                ] {
                    assert!(doc[key].is_array(), "{key}");
                }
                assert_eq!(doc["words"].as_array().map(Vec::len), Some(20));
                assert_eq!(
                    doc["visemes"].as_array().map(Vec::len),
                    doc["vtimes"].as_array().map(Vec::len)
                );
            }
            "rhubarb-json" => {
                let doc = json(&bytes);
                let cues = doc["mouthCues"].as_array().expect("cues");
                assert_eq!(cues[0]["start"], 0.0);
                for pair in cues.windows(2) {
                    assert_eq!(pair[0]["end"], pair[1]["start"], "contiguous");
                }
                assert_eq!(
                    cues.last().map(|c| c["end"].clone()),
                    Some(doc["metadata"]["duration"].clone())
                );
            }
            _ => {
                let doc = json(&bytes);
                let frames = doc["frames"].as_array().expect("frames");
                let happy = frames
                    .iter()
                    .map(|f| f["weights"]["happy"].as_f64().unwrap_or(0.0))
                    .fold(0.0, f64::max);
                assert!(happy > 0.9, "{happy}");
                assert_eq!(doc["custom"], serde_json::json!(["fear", "disgust"]));
            }
        }
    }
}

#[test]
fn bilabial_onsets_get_pp_and_rhubarb_a_within_a_frame() {
    let dir = temp();
    for name in ["joy", "sadness", "anger", "fear", "disgust", "surprise"] {
        let input = format!("fixtures/paper/{name}.ssml");
        let trace = dir.path().join(format!("{name}.trace.json"));
        let th = dir.path().join(format!("{name}.th.json"));
        let rh = dir.path().join(format!("{name}.rh.json"));
        let generate = |format: &str, out: &std::path::Path, extra: &[&str]| {
            let mut args = vec![input.as_str(), "--format", format, "-o"];
            let out = out.to_string_lossy().into_owned();
            args.push(&out);
            args.extend_from_slice(extra);
            args.push("-q");
            let r = run("fap-gen", &args, None);
            assert_eq!(r.code, 0, "{}", r.stderr);
        };
        let trace_arg = trace.to_string_lossy().into_owned();
        generate("talkinghead-json", &th, &["--trace", &trace_arg]);
        generate("rhubarb-json", &rh, &[]);
        let trace = json(&std::fs::read(&trace).expect("trace"));
        let th = json(&std::fs::read(&th).expect("talkinghead"));
        let rh = json(&std::fs::read(&rh).expect("rhubarb"));
        let onsets: Vec<f64> = trace["syllables"]
            .as_array()
            .expect("syllables")
            .iter()
            .filter(|s| {
                s["syllable"]
                    .as_str()
                    .is_some_and(|p| p.starts_with(['b', 'p', 'm']))
            })
            .map(|s| s["start"].as_f64().unwrap_or(-1.0))
            .collect();
        assert!(!onsets.is_empty(), "{name} has b/p/m");
        let frame = 1.0 / 25.0;
        for onset in onsets {
            let pp = th["visemes"]
                .as_array()
                .expect("visemes")
                .iter()
                .zip(th["vtimes"].as_array().expect("times"))
                .any(|(v, t)| {
                    v == "PP" && (t.as_f64().unwrap_or(-1e9) / 1000.0 - onset).abs() <= frame
                });
            assert!(pp, "{name}: no PP at {onset}");
            let a = rh["mouthCues"].as_array().expect("cues").iter().any(|c| {
                c["value"] == "A" && (c["start"].as_f64().unwrap_or(-1e9) - onset).abs() <= frame
            });
            assert!(a, "{name}: no Rhubarb A at {onset}");
        }
    }
}

#[test]
fn a_live_link_recording_converts_to_fap_and_back() {
    let dir = temp();
    let csv = dir.path().join("take.csv");
    let fap = dir.path().join("take.fap");
    let again = dir.path().join("again.csv");
    let p = |x: &std::path::Path| x.to_string_lossy().into_owned();
    let r = run(
        "fap-gen",
        &[
            "fixtures/paper/surprise.ssml",
            "--format",
            "arkit-csv",
            "--fps",
            "60",
            "-o",
            &p(&csv),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = run("fap-convert", &[&p(&csv), "-o", &p(&fap)], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        std::fs::read_to_string(&fap)
            .expect("fap")
            .starts_with("2.1 live-link-face 60 ")
    );
    let r = run(
        "fap-convert",
        &[&p(&fap), "--to", "arkit-csv", "-o", &p(&again)],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let fap_again = dir.path().join("again.fap");
    let r = run("fap-convert", &[&p(&again), "-o", &p(&fap_again)], None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // Weights -> FAPs -> weights -> FAPs: the second weights may split the mouth between
    // shapes differently (mouthClose against mouthLowerDown and mouthUpperUp, for one), but
    // they stand for the same FAPs (docs/rigs.md).
    let read = |x: &std::path::Path| {
        fap_format::fap::read(&std::fs::read(x).expect("read")[..]).expect("a stream")
    };
    let (a, b) = (read(&fap), read(&fap_again));
    assert_eq!(a.frames.len(), b.frames.len());
    let mut worst = (0.0f32, 0u8);
    for (x, y) in a.frames.iter().zip(&b.frames) {
        for (fap, v) in x.low_level() {
            let d = (v - y.value_or_zero(fap)).abs();
            if d > worst.0 {
                worst = (d, fap.number());
            }
        }
    }
    assert!(worst.0 <= 25.0, "FAP {} changed by {}", worst.1, worst.0);
}

#[test]
fn bad_live_link_csvs_are_named_by_line_and_column() {
    let dir = temp();
    let header = "Timecode,BlendShapeCount,JawOpen,HeadYaw";
    for (body, code, want) in [
        (
            format!("{header}\n00:00:00:00.000,61,0.5,0\n00:00:00:01.000,61,NaN,0\n"),
            1,
            ":3:20: `NaN` is not a finite number",
        ),
        (
            "Timecode,BlendShapeCount,JawOpne\n".to_owned(),
            1,
            ":1:26: unknown column `JawOpne`",
        ),
        (
            format!("{header}\n00:00:00:05.000,61,0,0\n00:00:00:01.000,61,0,0\n"),
            1,
            ":3:1: the timecode goes back",
        ),
        (
            format!("{header}\n00:00:00:00.000,61,0,0,7\n"),
            1,
            ":2:1: the row has 5 fields",
        ),
        (
            format!("{header}\n00:00:0x:00.000,61,0,0\n"),
            1,
            ":2:1: `00:00:0x:00.000` is not a timecode",
        ),
        (
            format!("{header},JawOpen\n"),
            1,
            ":1:42: the column `JawOpen` is given twice",
        ),
    ] {
        let path = dir.path().join("bad.csv");
        std::fs::write(&path, &body).expect("written");
        let r = run(
            "fap-convert",
            &[
                &path.to_string_lossy(),
                "-o",
                &dir.path().join("out.fap").to_string_lossy(),
            ],
            None,
        );
        assert_eq!(r.code, code, "{body}: {}", r.stderr);
        assert!(
            r.stderr.contains(want),
            "{body}: {} (wanted {want})",
            r.stderr
        );
        assert!(
            !dir.path().join("out.fap").exists(),
            "no output left behind"
        );
    }
    // Clamped values and missing columns are notes, and the conversion goes on.
    let path = dir.path().join("odd.csv");
    std::fs::write(
        &path,
        format!("{header}\n00:00:00:00.000,61,1.5,0\n00:00:00:01.000,61,-0.2,2\n"),
    )
    .expect("written");
    let r = run(
        "fap-convert",
        &[
            &path.to_string_lossy(),
            "-o",
            &dir.path().join("odd.fap").to_string_lossy(),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("3 values outside [0, 1]"), "{}", r.stderr);
    assert!(
        r.stderr.contains("has no column for EyeBlinkLeft"),
        "{}",
        r.stderr
    );
}

/// A rig form times its frames by the stream's rate, so a rate out of range is refused
/// (it used to be written as `"fps":0`, which the arkit-json reader refuses) until
/// `--fps` brings it into range.
#[test]
fn a_rate_out_of_range_is_no_rig_stream() {
    let dir = temp();
    let mask = "0 0 1".to_owned() + &" 0".repeat(65);
    let slow = |fps: &str| format!("2.1 slow {fps} 2\n{mask}\n0 10\n{mask}\n1 20\n");
    let input = dir.path().join("slow.fap");
    std::fs::write(&input, slow("0.0000004")).expect("written");
    for form in [
        "arkit-csv",
        "arkit-json",
        "talkinghead-json",
        "rhubarb-json",
        "vrm-json",
    ] {
        let out = dir.path().join("out.json");
        let r = run(
            "fap-convert",
            &[
                &input.to_string_lossy(),
                "--to",
                form,
                "-o",
                &out.to_string_lossy(),
            ],
            None,
        );
        assert_eq!(r.code, 1, "{form}: {}", r.stderr);
        assert!(
            r.stderr.contains(&format!(
                "{}: cannot convert: the frame rate 0.0000004 is not from 0.001 to 1000 frames a second",
                input.display()
            )),
            "{form}: {}",
            r.stderr
        );
        assert!(!out.exists(), "{form}: no output left behind");
    }
    std::fs::write(&input, slow("0.0005")).expect("written");
    let out = dir.path().join("out.arkit.json");
    let r = run(
        "fap-convert",
        &[
            &input.to_string_lossy(),
            "--fps",
            "0.01",
            "--to",
            "arkit-json",
            "-o",
            &out.to_string_lossy(),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let doc = json(&std::fs::read(&out).expect("written"));
    assert_eq!(doc["fps"], 0.01);
    assert_eq!(doc["frames"].as_array().map(Vec::len), Some(40));
}

#[test]
fn live_lines_carry_the_chosen_rigs() {
    let r = run(
        "fap-gen",
        &["--stream", "--rig", "arkit,oculus,vrm"],
        Some("你好\n".as_bytes()),
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let line = r.stdout.lines().nth(10).expect("frames");
    let doc: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
    assert!(doc["arkit"]["weights"]["jawOpen"].is_number());
    assert_eq!(doc["arkit"]["head"].as_array().map(Vec::len), Some(3));
    assert!(doc["oculus"]["viseme_aa"].is_number());
    assert!(doc["vrm"]["happy"].is_number());
    let r = run("fap-gen", &["--stream", "--rig", "fbx"], Some(b""));
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("`fbx` is not a rig"), "{}", r.stderr);
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_001.fap",
            "--to",
            "vrm-json",
            "--values",
            "int",
        ],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
}

#[test]
fn fap_view_shows_a_capture_from_a_file_or_standard_input() {
    let dir = temp();
    let csv = std::fs::read("fixtures/rig/ba.csv")
        .or_else(|_| std::fs::read(crate::util::root().join("fixtures/rig/ba.csv")))
        .expect("the fixture");
    for (input, stdin) in [("fixtures/rig/ba.csv", None), ("-", Some(csv.as_slice()))] {
        let out = dir.path().join("frame.png");
        let r = run(
            "fap-view",
            &[input, "--frame", "3", "-o", &out.to_string_lossy(), "-q"],
            stdin,
        );
        assert_eq!(r.code, 0, "{input}: {}", r.stderr);
        assert!(
            std::fs::metadata(&out).is_ok_and(|m| m.len() > 1000),
            "{input}: a picture"
        );
        std::fs::remove_file(&out).expect("removed");
    }
}

#[test]
fn rhubarb_cues_name_the_audio_they_go_with() {
    if !crate::util::have("espeak-ng", "espeak-ng") {
        return;
    }
    let dir = temp();
    let (wav, cues) = (dir.path().join("ba.wav"), dir.path().join("ba.json"));
    let r = run(
        "fap-gen",
        &[
            "--text",
            "爸爸",
            "--audio",
            &wav.to_string_lossy(),
            "--format",
            "rhubarb-json",
            "-o",
            &cues.to_string_lossy(),
            "-q",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let doc = json(&std::fs::read(&cues).expect("the cues"));
    assert_eq!(doc["metadata"]["soundFile"], wav.to_string_lossy().as_ref());
}
