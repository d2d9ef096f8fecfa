//! The JSON forms of rig streams.
//!
//! - `arkit-json`: `{"format":"arkit-json","fps":25,"shapes":[52 names],"frames":[{"frame":0,
//!   "t":0,"weights":{"eyeBlinkLeft":0,…,"tongueOut":0},"head":[yaw,pitch,roll],
//!   "leftEye":[…],"rightEye":[…]},…]}`: every frame holds all 52 weights (Apple's names) and
//!   the rotations of [`super::Rotation`]. Written and read a frame at a time.
//! - `vrm-json`: `{"format":"vrm-json","fps":25,"expressions":[the preset names],
//!   "custom":["fear","disgust"],"frames":[{"frame":0,"t":0,"weights":{"aa":0,…}},…]}`.
//! - `talkinghead-json`: what TalkingHead's `speakAudio` takes besides the audio:
//!   `{"words":[…],"wtimes":[ms],"wdurations":[ms],"visemes":["PP","aa",…],"vtimes":[ms],
//!   "vdurations":[ms]}` (Oculus viseme names; silence is left out, as TalkingHead rests
//!   between visemes).
//! - `rhubarb-json`: Rhubarb Lip Sync's `{"metadata":{"soundFile":"…","duration":1.23},
//!   "mouthCues":[{"start":0.00,"end":0.12,"value":"X"},…]}`: cues contiguous from 0 to the
//!   duration, times with 2 decimals as Rhubarb writes them.

use std::fmt;
use std::io::{self, Read, Write};

use serde::Deserializer;
use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};

use super::arkit::{ArkitFrame, ArkitShape, Rotation};
use super::cues::Cue;
use super::visemes::{OculusViseme, RhubarbShape};
use super::vrm::{VrmExpression, VrmFrame};

/// Writes a number with at most 6 decimals and no trailing zeros (`-0` as `0`).
fn number(out: &mut String, v: f64) {
    use std::fmt::Write as _;
    let v = if v.is_finite() { v } else { 0.0 };
    let text = format!("{:.6}", v + 0.0);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    let _ = write!(out, "{}", if text == "-0" { "0" } else { text });
}

/// A frame's time, seconds, with 6 decimals.
fn time(out: &mut String, t: f64) {
    number(out, t);
}

/// A document whose last member is an array of frames, written a frame at a time:
/// `…,"frames":[` + `{"frame":N,"t":T,…}` per frame + `]}`.
#[derive(Debug)]
struct FrameArray<W: Write> {
    out: W,
    first: bool,
    line: String,
}

impl<W: Write> FrameArray<W> {
    /// Writes `head`, which ends with `"frames":[`.
    fn new(mut out: W, head: &str) -> io::Result<FrameArray<W>> {
        out.write_all(head.as_bytes())?;
        Ok(FrameArray {
            out,
            first: true,
            line: String::new(),
        })
    }

    /// Writes frame `number` at `t` seconds; `members` adds the rest of its members, each
    /// after a comma.
    fn frame(&mut self, number: u32, t: f64, members: impl FnOnce(&mut String)) -> io::Result<()> {
        let l = &mut self.line;
        l.clear();
        if !self.first {
            l.push(',');
        }
        self.first = false;
        l.push_str("\n{\"frame\":");
        l.push_str(&number.to_string());
        l.push_str(",\"t\":");
        time(l, t);
        members(l);
        l.push('}');
        self.out.write_all(l.as_bytes())
    }

    fn finish(mut self) -> io::Result<W> {
        self.out.write_all(b"\n]}\n")?;
        self.out.flush()?;
        Ok(self.out)
    }
}

/// `"a","b",…`.
fn quoted_list<'a>(names: impl Iterator<Item = &'a str>) -> String {
    names
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(",")
}

/// Writes `arkit-json` a frame at a time.
#[derive(Debug)]
pub struct ArkitJsonWriter<W: Write>(FrameArray<W>);

impl<W: Write> ArkitJsonWriter<W> {
    /// Starts the document.
    ///
    /// # Errors
    /// I/O errors.
    pub fn new(out: W, fps: f64) -> io::Result<ArkitJsonWriter<W>> {
        let mut head = String::from("{\"format\":\"arkit-json\",\"fps\":");
        number(&mut head, fps);
        head.push_str(&format!(
            ",\"shapes\":[{}],\"frames\":[",
            quoted_list(ArkitShape::ALL.iter().map(|s| s.name()))
        ));
        FrameArray::new(out, &head).map(ArkitJsonWriter)
    }

    /// Writes frame `number` at `t` seconds.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame(&mut self, number: u32, t: f64, frame: &ArkitFrame) -> io::Result<()> {
        self.0.frame(number, t, |l| {
            l.push(',');
            arkit_members(l, frame);
        })
    }

    /// Ends the document, flushes and gives the output back.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(self) -> io::Result<W> {
        self.0.finish()
    }
}

/// `"weights":{…},"head":[yaw,pitch,roll],"leftEye":[…],"rightEye":[…]`: an ARKit frame's
/// members, as arkit-json frames and live lines (`"arkit":{…}`) carry them.
pub fn arkit_members(out: &mut String, frame: &ArkitFrame) {
    out.push_str("\"weights\":");
    arkit_weights(out, frame);
    for (key, r) in [
        ("head", &frame.head),
        ("leftEye", &frame.left_eye),
        ("rightEye", &frame.right_eye),
    ] {
        out.push_str(",\"");
        out.push_str(key);
        out.push_str("\":");
        rotation(out, r);
    }
}

/// `{"name":weight,…}`.
fn weight_map<'a>(out: &mut String, entries: impl Iterator<Item = (&'a str, f32)>) {
    out.push('{');
    for (i, (name, w)) in entries.enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push('"');
        out.push_str(name);
        out.push_str("\":");
        number(out, f64::from(w));
    }
    out.push('}');
}

/// `{"eyeBlinkLeft":0.1,…}` with all 52 shapes.
pub fn arkit_weights(out: &mut String, frame: &ArkitFrame) {
    weight_map(
        out,
        ArkitShape::ALL.iter().map(|s| (s.name(), frame.weight(*s))),
    );
}

fn rotation(out: &mut String, r: &Rotation) {
    out.push('[');
    for (i, v) in r.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        number(out, f64::from(*v));
    }
    out.push(']');
}

/// `{"viseme_sil":0.9,…}` with the 15 Oculus visemes under their morph-target names.
pub fn oculus_weights(out: &mut String, weights: &[f32; OculusViseme::COUNT]) {
    weight_map(
        out,
        OculusViseme::ALL
            .iter()
            .map(|v| v.target_name())
            .zip(weights.iter().copied()),
    );
}

/// `{"aa":0.1,…}` with every VRM expression.
pub fn vrm_weights(out: &mut String, frame: &VrmFrame) {
    weight_map(
        out,
        VrmExpression::ALL
            .iter()
            .map(|e| (e.name(), frame.weight(*e))),
    );
}

/// Writes `vrm-json` a frame at a time.
#[derive(Debug)]
pub struct VrmJsonWriter<W: Write>(FrameArray<W>);

impl<W: Write> VrmJsonWriter<W> {
    /// Starts the document.
    ///
    /// # Errors
    /// I/O errors.
    pub fn new(out: W, fps: f64) -> io::Result<VrmJsonWriter<W>> {
        let mut head = String::from("{\"format\":\"vrm-json\",\"fps\":");
        number(&mut head, fps);
        let list = |custom: bool| {
            quoted_list(
                VrmExpression::ALL
                    .iter()
                    .filter(|e| e.is_custom() == custom)
                    .map(|e| e.name()),
            )
        };
        head.push_str(&format!(
            ",\"expressions\":[{}],\"custom\":[{}],\"frames\":[",
            list(false),
            list(true)
        ));
        FrameArray::new(out, &head).map(VrmJsonWriter)
    }

    /// Writes frame `number` at `t` seconds.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame(&mut self, number: u32, t: f64, frame: &VrmFrame) -> io::Result<()> {
        self.0.frame(number, t, |l| {
            l.push_str(",\"weights\":");
            vrm_weights(l, frame);
        })
    }

    /// Ends the document, flushes and gives the output back.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(self) -> io::Result<W> {
        self.0.finish()
    }
}

/// Milliseconds, rounded.
fn ms(t: f64) -> i64 {
    (t * 1000.0).round() as i64
}

/// Writes `talkinghead-json`: the visemes (silence left out) and the words.
///
/// # Errors
/// I/O errors.
pub fn write_talkinghead<W: Write>(
    mut out: W,
    visemes: &[Cue<OculusViseme>],
    words: &[Cue<String>],
) -> io::Result<W> {
    let spoken: Vec<&Cue<OculusViseme>> = visemes
        .iter()
        .filter(|c| c.value != OculusViseme::Sil && ms(c.end) > ms(c.start))
        .collect();
    let strings = |items: Vec<String>| format!("[{}]", items.join(","));
    let quoted = |s: &str| serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into());
    let doc = format!(
        "{{\"words\":{},\"wtimes\":{},\"wdurations\":{},\"visemes\":{},\"vtimes\":{},\"vdurations\":{}}}\n",
        strings(words.iter().map(|w| quoted(&w.value)).collect()),
        strings(words.iter().map(|w| ms(w.start).to_string()).collect()),
        strings(
            words
                .iter()
                .map(|w| (ms(w.end) - ms(w.start)).to_string())
                .collect()
        ),
        strings(spoken.iter().map(|c| quoted(c.value.name())).collect()),
        strings(spoken.iter().map(|c| ms(c.start).to_string()).collect()),
        strings(
            spoken
                .iter()
                .map(|c| (ms(c.end) - ms(c.start)).to_string())
                .collect()
        ),
    );
    out.write_all(doc.as_bytes())?;
    out.flush()?;
    Ok(out)
}

/// Writes `rhubarb-json`: cues rounded to hundredths, contiguous from 0 to `duration`
/// (a cue that rounds to no time is dropped; the gap before the first is idle `X`).
///
/// # Errors
/// I/O errors.
pub fn write_rhubarb<W: Write>(
    mut out: W,
    cues: &[Cue<RhubarbShape>],
    duration: f64,
    sound_file: &str,
) -> io::Result<W> {
    let cs = |t: f64| (t.max(0.0) * 100.0).round() as i64;
    let end = cs(duration);
    let mut rows: Vec<(i64, i64, RhubarbShape)> = Vec::new();
    let mut push = |start: i64, stop: i64, value: RhubarbShape| {
        let start = rows.last().map_or(0, |r| r.1).max(start.min(end));
        let stop = stop.min(end);
        if stop <= start {
            return;
        }
        match rows.last_mut() {
            Some(last) if last.2 == value => last.1 = stop,
            Some(last) if last.1 < start => {
                let gap_to = start;
                last.1 = gap_to;
                rows.push((start, stop, value));
            }
            _ => rows.push((start, stop, value)),
        }
    };
    for c in cues {
        push(cs(c.start), cs(c.end), c.value);
    }
    // Contiguous from 0 to the end: an idle start, idle after the last cue.
    if rows.first().is_none_or(|r| r.0 > 0) {
        let until = rows.first().map_or(end, |r| r.0);
        rows.insert(0, (0, until, RhubarbShape::X));
    }
    for i in 1..rows.len() {
        rows[i].0 = rows[i - 1].1;
    }
    if let Some(last) = rows.last().copied()
        && last.1 < end
    {
        if last.2 == RhubarbShape::X {
            if let Some(l) = rows.last_mut() {
                l.1 = end;
            }
        } else {
            rows.push((last.1, end, RhubarbShape::X));
        }
    }
    rows.retain(|r| r.1 > r.0);
    let seconds = |c: i64| format!("{}.{:02}", c / 100, c % 100);
    let mut doc = format!(
        "{{\n  \"metadata\": {{\n    \"soundFile\": {},\n    \"duration\": {}\n  }},\n  \"mouthCues\": [\n",
        serde_json::to_string(sound_file).unwrap_or_else(|_| "\"\"".into()),
        seconds(end)
    );
    for (i, (start, stop, value)) in rows.iter().enumerate() {
        doc.push_str(&format!(
            "    {{ \"start\": {}, \"end\": {}, \"value\": \"{}\" }}{}\n",
            seconds(*start),
            seconds(*stop),
            value.name(),
            if i + 1 < rows.len() { "," } else { "" }
        ));
    }
    doc.push_str("  ]\n}\n");
    out.write_all(doc.as_bytes())?;
    out.flush()?;
    Ok(out)
}

/// An `arkit-json` document that cannot be read: where, and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{line}:{column}: {message}")]
pub struct ArkitJsonError {
    /// The line, 1-based.
    pub line: usize,
    /// The column, 1-based.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// True if `bytes` look like `arkit-json` (its `format` key near the start).
pub fn looks_like_arkit_json(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(256)];
    memchr::memmem::find(head, b"\"format\":\"arkit-json\"").is_some()
        || memchr::memmem::find(head, b"\"format\": \"arkit-json\"").is_some()
}

/// Reads `arkit-json` a frame at a time: `each` gets every frame's number and weights, and
/// returns whether to go on. Returns the frame rate.
///
/// # Errors
/// The document is not `arkit-json`: another `format`, no `fps` before the frames, an
/// unknown shape name, a weight or rotation that is not a finite number, frame numbers not
/// increasing.
pub fn read_arkit_json<R: Read>(
    input: R,
    each: &mut dyn FnMut(u32, ArkitFrame) -> bool,
) -> Result<f64, ArkitJsonError> {
    let mut de = serde_json::Deserializer::from_reader(input);
    let mut state = State {
        each,
        fps: None,
        stopped: false,
        last: None,
    };
    let result = DeserializeSeed::deserialize(Doc(&mut state), &mut de).and_then(|()| de.end());
    let stopped = state.stopped;
    let fps = state.fps;
    match result {
        Ok(()) => Ok(fps.unwrap_or_default()),
        Err(_) if stopped => Ok(fps.unwrap_or_default()),
        Err(e) => Err(ArkitJsonError {
            line: e.line().max(1),
            column: e.column().max(1),
            message: {
                let full = e.to_string();
                match full.rfind(" at line ") {
                    Some(i) => full[..i].to_owned(),
                    None => full,
                }
            },
        }),
    }
}

struct State<'a> {
    each: &'a mut dyn FnMut(u32, ArkitFrame) -> bool,
    fps: Option<f64>,
    stopped: bool,
    last: Option<u32>,
}

struct Doc<'s, 'a>(&'s mut State<'a>);

impl<'de> DeserializeSeed<'de> for Doc<'_, '_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for Doc<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an arkit-json object {\"format\":\"arkit-json\",\"fps\":…,\"frames\":[…]}")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut format_seen = false;
        let mut frames_seen = false;
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "format" => {
                    let f: String = map.next_value()?;
                    if f != "arkit-json" {
                        return Err(de::Error::custom(format!(
                            "the format is `{}`, not arkit-json",
                            f.escape_debug()
                        )));
                    }
                    format_seen = true;
                }
                "fps" => {
                    let fps: f64 = map.next_value()?;
                    let fps = crate::FrameRate::new(fps).map_err(de::Error::custom)?;
                    self.0.fps = Some(fps.get());
                }
                "shapes" => {
                    let names: Vec<String> = map.next_value()?;
                    if let Some(bad) = names.iter().find(|n| ArkitShape::from_name(n).is_none()) {
                        return Err(de::Error::custom(format!(
                            "`{}` is not an ARKit shape",
                            bad.escape_debug()
                        )));
                    }
                }
                "frames" => {
                    if self.0.fps.is_none() {
                        return Err(de::Error::custom("`fps` must come before `frames`"));
                    }
                    frames_seen = true;
                    map.next_value_seed(Frames(&mut *self.0))?;
                    if self.0.stopped {
                        return Err(de::Error::custom("stopped"));
                    }
                }
                other => {
                    return Err(de::Error::custom(format!(
                        "unknown key `{}` (expected format, fps, shapes, frames)",
                        other.escape_debug()
                    )));
                }
            }
        }
        if !format_seen {
            return Err(de::Error::custom("no `\"format\":\"arkit-json\"`"));
        }
        if !frames_seen {
            return Err(de::Error::custom("no `frames`"));
        }
        Ok(())
    }
}

struct Frames<'s, 'a>(&'s mut State<'a>);

impl<'de> DeserializeSeed<'de> for Frames<'_, '_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Frames<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of frames")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(frame) = seq.next_element::<FrameDoc>()? {
            let number = frame.frame;
            if self.0.last.is_some_and(|l| number <= l) {
                return Err(de::Error::custom(format!(
                    "frame {number} does not come after frame {}",
                    self.0.last.unwrap_or(0)
                )));
            }
            self.0.last = Some(number);
            let mut rig = ArkitFrame::default();
            for (name, w) in frame.weights {
                let Some(s) = ArkitShape::from_name(&name) else {
                    return Err(de::Error::custom(format!(
                        "`{}` is not an ARKit shape",
                        name.escape_debug()
                    )));
                };
                if !w.is_finite() {
                    return Err(de::Error::custom(format!(
                        "the weight of {name} is not finite"
                    )));
                }
                rig.weights[s.index()] = w.clamp(0.0, 1.0);
            }
            for (slot, given) in [
                (&mut rig.head, frame.head),
                (&mut rig.left_eye, frame.left_eye),
                (&mut rig.right_eye, frame.right_eye),
            ] {
                if let Some(r) = given {
                    if r.iter().any(|v| !v.is_finite()) {
                        return Err(de::Error::custom("a rotation is not finite"));
                    }
                    *slot = r.map(|v| v.clamp(-1.0, 1.0));
                }
            }
            if !(self.0.each)(number, rig) {
                self.0.stopped = true;
                return Err(de::Error::custom("stopped"));
            }
        }
        Ok(())
    }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameDoc {
    frame: u32,
    #[serde(default)]
    #[allow(dead_code)]
    t: Option<f64>,
    #[serde(default)]
    weights: std::collections::BTreeMap<String, f32>,
    #[serde(default)]
    head: Option<[f32; 3]>,
    #[serde(default, rename = "leftEye")]
    left_eye: Option<[f32; 3]>,
    #[serde(default, rename = "rightEye")]
    right_eye: Option<[f32; 3]>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arkit_json_round_trips() {
        let mut w = ArkitJsonWriter::new(Vec::new(), 25.0).expect("start");
        let mut f = ArkitFrame::default();
        f.set_weight(ArkitShape::JawOpen, 0.25);
        f.head = [0.1, 0.0, -0.05];
        w.write_frame(0, 0.0, &f).expect("frame");
        w.write_frame(1, 0.04, &ArkitFrame::default())
            .expect("frame");
        let bytes = w.finish().expect("end");
        assert!(looks_like_arkit_json(&bytes));
        let doc: serde_json::Value = serde_json::from_slice(&bytes).expect("valid JSON");
        assert_eq!(doc["frames"][0]["weights"]["jawOpen"], 0.25);
        let mut got = Vec::new();
        let fps = read_arkit_json(&bytes[..], &mut |n, rig| {
            got.push((n, rig));
            true
        })
        .expect("reads");
        assert_eq!(fps, 25.0);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].1, f);
    }

    #[test]
    fn bad_arkit_json_says_where() {
        for (text, want) in [
            ("{\"format\":\"vrm-json\"}", "the format is `vrm-json`"),
            (
                "{\"format\":\"arkit-json\",\"frames\":[]}",
                "`fps` must come before",
            ),
            (
                "{\"format\":\"arkit-json\",\"fps\":25,\"frames\":[{\"frame\":0,\"weights\":{\"jawOpne\":1}}]}",
                "`jawOpne` is not an ARKit shape",
            ),
            (
                "{\"format\":\"arkit-json\",\"fps\":25,\"frames\":[{\"frame\":1},{\"frame\":1}]}",
                "frame 1 does not come after frame 1",
            ),
            ("{\"format\":\"arkit-json\",\"fps\":25,\"frames\":[", "EOF"),
        ] {
            let e = read_arkit_json(text.as_bytes(), &mut |_, _| true)
                .expect_err(text)
                .to_string();
            assert!(e.contains(want), "{e} (wanted {want})");
            assert!(e.starts_with("1:"), "{e}");
        }
    }

    #[test]
    fn rhubarb_cues_are_contiguous_from_zero() {
        let cues = vec![
            Cue {
                start: 0.3,
                end: 0.5,
                value: RhubarbShape::A,
            },
            Cue {
                start: 0.5,
                end: 0.501,
                value: RhubarbShape::B,
            },
            Cue {
                start: 0.501,
                end: 0.9,
                value: RhubarbShape::D,
            },
        ];
        let out = write_rhubarb(Vec::new(), &cues, 1.2, "a.wav").expect("written");
        let doc: serde_json::Value = serde_json::from_slice(&out).expect("JSON");
        let c = doc["mouthCues"].as_array().expect("cues");
        let got: Vec<(f64, f64, &str)> = c
            .iter()
            .map(|c| {
                (
                    c["start"].as_f64().unwrap_or(-1.0),
                    c["end"].as_f64().unwrap_or(-1.0),
                    c["value"].as_str().unwrap_or(""),
                )
            })
            .collect();
        assert_eq!(
            got,
            vec![
                (0.0, 0.3, "X"),
                (0.3, 0.5, "A"),
                (0.5, 0.9, "D"),
                (0.9, 1.2, "X")
            ]
        );
        assert_eq!(doc["metadata"]["duration"], 1.2);
    }

    #[test]
    fn talkinghead_leaves_silence_out() {
        let visemes = vec![
            Cue {
                start: 0.0,
                end: 0.3,
                value: OculusViseme::Sil,
            },
            Cue {
                start: 0.3,
                end: 0.35,
                value: OculusViseme::Pp,
            },
            Cue {
                start: 0.35,
                end: 0.6,
                value: OculusViseme::Aa,
            },
        ];
        let words = vec![Cue {
            start: 0.3,
            end: 0.6,
            value: "ba1".to_owned(),
        }];
        let out = write_talkinghead(Vec::new(), &visemes, &words).expect("written");
        let doc: serde_json::Value = serde_json::from_slice(&out).expect("JSON");
        assert_eq!(doc["visemes"], serde_json::json!(["PP", "aa"]));
        assert_eq!(doc["vtimes"], serde_json::json!([300, 350]));
        assert_eq!(doc["vdurations"], serde_json::json!([50, 250]));
        assert_eq!(doc["words"], serde_json::json!(["ba1"]));
        assert_eq!(doc["wdurations"], serde_json::json!([300]));
    }
}
