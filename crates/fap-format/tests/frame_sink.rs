//! `FrameSink` and `rig::RigWriter` through the public API: each form family (`.fap` text,
//! JSON, CSV, `.fba`, the rig forms) writes what that form's own writer writes, and reads
//! back, where this crate reads it, as the frames given.
#![cfg(feature = "serde")]

use std::io;

use fap_format::fap::{self, Frame, Header, Stream, WriteOptions};
use fap_format::rig::cues::Cue;
use fap_format::rig::live_link::LiveLinkReader;
use fap_format::rig::{
    ArkitMap, ArkitShape, CueTrack, Emotions, ExpressionLayer, OculusViseme, RhubarbShape,
    RigWriter,
};
use fap_format::{FapId, FrameRate, FrameSink, SinkError, StreamFormat, fba};

const FPS: f64 = 25.0;

/// Three frames: the jaw shut, open, half open, with a brow raised in the last.
fn frames() -> Vec<Frame> {
    [0.0, 600.0, 300.0]
        .into_iter()
        .enumerate()
        .map(|(n, jaw)| {
            let mut f = Frame::new(n as u32);
            f.set(FapId::OPEN_JAW, jaw).expect("a low-level FAP");
            if n == 2 {
                f.set(FapId::new(31).expect("FAP 31"), 120.0)
                    .expect("a low-level FAP");
            }
            f
        })
        .collect()
}

fn header() -> Header {
    Header::new("demo", FPS, 3)
}

/// Writes `frames` through `sink` and ends it with `trailing`.
fn write_all<W: io::Write>(
    mut sink: FrameSink<W>,
    frames: &[Frame],
    trailing: &[String],
) -> Result<W, SinkError> {
    for f in frames {
        sink.write_frame(f)?;
    }
    sink.finish(trailing)
}

fn sink(format: StreamFormat, opts: WriteOptions) -> FrameSink<Vec<u8>> {
    FrameSink::new(format, Vec::new(), &header(), opts).expect("the sink starts")
}

#[test]
fn fap_text_is_the_stream_writers_output_with_its_options_and_trailing_comments() {
    let trailing = vec!["the end".to_owned()];
    let opts = WriteOptions::xface_exact().comments(true);
    let bytes = write_all(sink(StreamFormat::Fap, opts), &frames(), &trailing).unwrap();

    let stream = Stream {
        header: header(),
        frames: frames(),
        trailing_comments: trailing.clone(),
    };
    let mut expected = Vec::new();
    fap::write(&mut expected, &stream, &opts).unwrap();
    assert_eq!(bytes, expected);
    // xface-exact's CRLF lines, the trailing comment last.
    assert!(
        bytes.ends_with(b"#the end\r\n"),
        "{}",
        String::from_utf8_lossy(&bytes)
    );

    let back = fap::read(&bytes[..]).unwrap();
    assert_eq!(back.frames, frames());
    assert_eq!(back.trailing_comments, trailing);

    // Without `comments`, the trailing comments are left out.
    let plain = write_all(
        sink(StreamFormat::Fap, WriteOptions::default()),
        &frames(),
        &trailing,
    )
    .unwrap();
    assert!(!String::from_utf8(plain).unwrap().contains("the end"));
}

#[test]
fn fap_text_lines_formatted_elsewhere_are_written_as_frames() {
    let mut by_lines = sink(StreamFormat::Fap, WriteOptions::default());
    let mut lines = by_lines
        .frame_lines()
        .expect(".fap text has a line formatter");
    let mut formatted = Vec::new();
    for f in &frames() {
        lines.push_frame(f, &mut formatted).unwrap();
    }
    by_lines.write_lines(&formatted, 3).unwrap();
    let by_lines = by_lines.finish(&[]).unwrap();

    let by_frames = write_all(
        sink(StreamFormat::Fap, WriteOptions::default()),
        &frames(),
        &[],
    )
    .unwrap();
    assert_eq!(by_lines, by_frames);

    for format in [
        StreamFormat::Json,
        StreamFormat::Csv,
        StreamFormat::ArkitCsv,
    ] {
        let mut other = sink(format, WriteOptions::default());
        assert!(other.frame_lines().is_none(), "{format}");
        let e = other.write_lines(&formatted, 3).unwrap_err();
        assert!(matches!(e, SinkError::Usage(_)), "{format}: {e}");
    }
}

#[test]
fn json_reads_back_as_the_stream() {
    let trailing = vec!["kept".to_owned()];
    let bytes = write_all(
        sink(StreamFormat::Json, WriteOptions::default()),
        &frames(),
        &trailing,
    )
    .unwrap();
    assert_eq!(StreamFormat::from_bytes(&bytes), Some(StreamFormat::Json));
    let back = fap::json::from_reader(&bytes[..]).unwrap();
    assert_eq!(back.header, header());
    assert_eq!(back.frames, frames());
    assert_eq!(back.trailing_comments, trailing);
}

#[test]
fn csv_has_a_header_row_and_a_row_a_frame() {
    let bytes = write_all(
        sink(StreamFormat::Csv, WriteOptions::default()),
        &frames(),
        &[],
    )
    .unwrap();
    let mut expected = fap::csv::CsvWriter::new(Vec::new(), FPS).unwrap();
    for f in &frames() {
        expected.write_frame(f).unwrap();
    }
    assert_eq!(bytes, expected.finish().unwrap());

    let text = String::from_utf8(bytes).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 4, "{text}");
    let columns: Vec<&str> = rows[0].split(',').collect();
    let jaw = columns.iter().position(|c| *c == "open_jaw").unwrap();
    let cells: Vec<Vec<&str>> = rows[1..].iter().map(|r| r.split(',').collect()).collect();
    assert_eq!(
        cells.iter().map(|c| c[jaw]).collect::<Vec<_>>(),
        ["0", "600", "300"]
    );
    // frame, time_s: frame number / fps.
    assert_eq!((cells[2][0], cells[2][1]), ("2", "0.08"));
}

#[test]
fn fba_is_the_encoders_output_and_decodes_back() {
    let bytes = write_all(
        sink(StreamFormat::Fba, WriteOptions::default()),
        &frames(),
        &[],
    )
    .unwrap();
    let opts = fba::EncodeOptions::default();
    assert_eq!(bytes, fba::encode(&frames(), FPS, &opts).unwrap().bytes);
    assert_eq!(StreamFormat::from_bytes(&bytes), Some(StreamFormat::Fba));

    let back = fba::decode_all(&bytes[..], "sink", 10).unwrap();
    assert_eq!(back.frames.len(), 3);
    let quant = u32::from(opts.fap_quant);
    for (a, b) in frames().iter().zip(&back.frames) {
        assert_eq!(a.number, b.number);
        for (fap, v) in a.low_level() {
            let got = b.get(fap).expect("the FAP is coded");
            assert!(
                (f64::from(v) - f64::from(got)).abs() <= fba::step(fap, quant) / 2.0 + 1e-9,
                "frame {}, FAP {}: {v} came back as {got}",
                a.number,
                fap.number()
            );
        }
    }

    // `FrameSink::fba` takes the encoder's options.
    let coarse = fba::EncodeOptions {
        fap_quant: 31,
        ..fba::EncodeOptions::default()
    };
    let sink = FrameSink::fba(Vec::new(), FPS, &coarse).unwrap();
    let coarse_bytes = write_all(sink, &frames(), &[]).unwrap();
    assert_eq!(
        coarse_bytes,
        fba::encode(&frames(), FPS, &coarse).unwrap().bytes
    );
    assert_ne!(coarse_bytes, bytes);
}

#[test]
fn arkit_csv_reads_back_as_the_frames_weights_at_their_times() {
    let bytes = write_all(
        sink(StreamFormat::ArkitCsv, WriteOptions::default()),
        &frames(),
        &[],
    )
    .unwrap();
    assert_eq!(
        StreamFormat::from_bytes(&bytes),
        Some(StreamFormat::ArkitCsv)
    );
    let mut reader = LiveLinkReader::new(&bytes[..]).unwrap();
    let mut rows = Vec::new();
    while let Some(row) = reader.next_row().unwrap() {
        rows.push(row);
    }
    assert_eq!(rows.len(), 3);
    for (row, f) in rows.iter().zip(frames()) {
        assert!(
            (row.t - f64::from(f.number) / FPS).abs() < 1e-6,
            "{}",
            row.t
        );
        let expected = ArkitMap::standard().to_arkit(&f);
        for shape in [ArkitShape::JawOpen, ArkitShape::BrowInnerUp] {
            assert!(
                (row.frame.weight(shape) - expected.weight(shape)).abs() < 1e-6,
                "frame {}, {shape:?}",
                f.number
            );
        }
    }
    assert_eq!(rows[0].frame.weight(ArkitShape::JawOpen), 0.0);
    assert!(rows[1].frame.weight(ArkitShape::JawOpen) > rows[2].frame.weight(ArkitShape::JawOpen));
}

/// An expression layer that reads every frame as full joy and takes the whole frame for
/// expression, leaving no speech.
struct AllJoy;

impl ExpressionLayer for AllJoy {
    fn emotions(&self, _: &Frame) -> Emotions {
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    }

    fn speech_part(&self, frame: &Frame) -> Frame {
        Frame::new(frame.number)
    }
}

/// The weight of VRM `expression` in each frame of a `vrm-json` document.
fn vrm_weights(bytes: &[u8], expression: &str) -> Vec<f64> {
    let doc: serde_json::Value = serde_json::from_slice(bytes).expect("vrm-json is JSON");
    let frames = doc["frames"].as_array().expect("a frames array");
    frames
        .iter()
        .map(|f| {
            f.pointer(&format!("/weights/{expression}"))
                .and_then(serde_json::Value::as_f64)
                .unwrap_or_else(|| panic!("no {expression} in {f}"))
        })
        .collect()
}

#[test]
fn vrm_json_takes_its_emotions_and_visemes_through_the_expression_layer() {
    let plain = write_all(
        sink(StreamFormat::VrmJson, WriteOptions::default()),
        &frames(),
        &[],
    )
    .unwrap();
    assert_eq!(vrm_weights(&plain, "happy"), [0.0, 0.0, 0.0]);
    let aa = vrm_weights(&plain, "aa");
    assert!(aa[1] > 0.0, "the open jaw is a vowel: {aa:?}");

    let mut layered = sink(StreamFormat::VrmJson, WriteOptions::default());
    let FrameSink::Rig(rig) = &mut layered else {
        panic!("vrm-json is a rig form");
    };
    rig.set_expressions(Box::new(AllJoy));
    let layered = write_all(layered, &frames(), &[]).unwrap();
    assert_eq!(vrm_weights(&layered, "happy"), [1.0, 1.0, 1.0]);
    // The layer took the whole frame: no speech is left to read a vowel from.
    assert_eq!(vrm_weights(&layered, "aa"), [0.0, 0.0, 0.0]);
}

/// A cue track that says the same whatever the frames: `B` then `X`, and one word.
struct FixedTrack;

impl CueTrack for FixedTrack {
    fn oculus(&self, duration_s: f64) -> Vec<Cue<OculusViseme>> {
        vec![Cue {
            start: 0.0,
            end: duration_s,
            value: OculusViseme::Pp,
        }]
    }

    fn rhubarb(&self, duration_s: f64) -> Vec<Cue<RhubarbShape>> {
        vec![
            Cue {
                start: 0.0,
                end: 0.04,
                value: RhubarbShape::B,
            },
            Cue {
                start: 0.04,
                end: duration_s,
                value: RhubarbShape::X,
            },
        ]
    }

    fn words(&self) -> Vec<Cue<String>> {
        vec![Cue {
            start: 0.0,
            end: 0.1,
            value: "hm".to_owned(),
        }]
    }
}

#[test]
fn cue_forms_read_the_frames_mouths_or_take_a_track() {
    let fps = FrameRate::new(FPS).unwrap();
    let write = |format: StreamFormat, track: bool| {
        let mut w = RigWriter::new(format, Vec::new(), fps)
            .unwrap()
            .expect("a rig form");
        if track {
            w.set_track(Box::new(FixedTrack));
        }
        w.set_sound_file("take.wav");
        for f in &frames() {
            w.write_frame(f).unwrap();
        }
        let bytes = w.finish().unwrap();
        serde_json::from_slice::<serde_json::Value>(&bytes).unwrap()
    };
    let duration = 3.0 / FPS;

    let read = write(StreamFormat::RhubarbJson, false);
    assert_eq!(read["metadata"]["soundFile"], "take.wav");
    assert_eq!(read["metadata"]["duration"], duration);
    let cues = read["mouthCues"].as_array().unwrap();
    assert_eq!(cues[0]["value"], "X", "frame 0's jaw is shut: {read}");
    assert!(cues.len() >= 2, "the open jaw is another shape: {read}");

    let tracked = write(StreamFormat::RhubarbJson, true);
    let expected = serde_json::json!([
        {"start": 0.0, "end": 0.04, "value": "B"},
        {"start": 0.04, "end": duration, "value": "X"},
    ]);
    assert_eq!(tracked["mouthCues"], expected, "{tracked}");

    let read = write(StreamFormat::TalkingHeadJson, false);
    assert_eq!(read["words"], serde_json::json!([]));
    assert_ne!(read["visemes"], serde_json::json!([]), "{read}");
    let tracked = write(StreamFormat::TalkingHeadJson, true);
    assert_eq!(tracked["words"], serde_json::json!(["hm"]));
    assert_eq!(tracked["visemes"], serde_json::json!(["PP"]));
    assert_eq!(tracked["vdurations"], serde_json::json!([120]));

    // Not a rig form: no rig writer.
    assert!(
        RigWriter::new(StreamFormat::Fap, Vec::new(), fps)
            .unwrap()
            .is_none()
    );
}

/// A writer that always fails.
struct Broken;

impl io::Write for Broken {
    fn write(&mut self, _: &[u8]) -> io::Result<usize> {
        Err(io::Error::new(io::ErrorKind::BrokenPipe, "closed"))
    }

    fn flush(&mut self) -> io::Result<()> {
        Err(io::Error::new(io::ErrorKind::BrokenPipe, "closed"))
    }
}

#[test]
fn errors_say_whose_fault_they_are() {
    // The output's: every family reports its writer's I/O error as I/O.
    for format in [
        StreamFormat::Fap,
        StreamFormat::Json,
        StreamFormat::Csv,
        StreamFormat::Fba,
        StreamFormat::ArkitCsv,
        StreamFormat::RhubarbJson,
    ] {
        let e = FrameSink::new(format, Broken, &header(), WriteOptions::default())
            .and_then(|s| write_all(s, &frames(), &[]))
            .err()
            .expect("nothing can be written");
        assert_eq!(
            e.io_error().map(io::Error::kind),
            Some(io::ErrorKind::BrokenPipe),
            "{format}: {e:?}"
        );
        assert!(e.is_io());
    }

    // The stream's: a frame past the declared count is not I/O.
    let mut fap = sink(StreamFormat::Fap, WriteOptions::default());
    let e = fap.write_frame(&Frame::new(7)).unwrap_err();
    assert!(matches!(e, SinkError::Fap(_)) && !e.is_io(), "{e:?}");

    // The rate: a rig form times frames by a FrameRate.
    let e = FrameSink::new(
        StreamFormat::ArkitJson,
        Vec::new(),
        &Header::new("demo", 5000.0, 0),
        WriteOptions::default(),
    )
    .err()
    .expect("5000 a second is no rig rate");
    assert!(matches!(e, SinkError::RigRate(_)) && !e.is_io(), "{e:?}");
    assert!(
        e.to_string().ends_with("(a rig form's times need one)"),
        "{e}"
    );

    // The caller's: a live form has no header to start with.
    for format in [StreamFormat::JsonLines, StreamFormat::XfaceFrames] {
        let e = FrameSink::new(format, Vec::new(), &header(), WriteOptions::default())
            .err()
            .expect("a live form");
        assert!(matches!(e, SinkError::Usage(_)), "{format}: {e:?}");
    }
}
