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

use std::fmt::{self, Write as _};
use std::io::{self, Read, Write};
use std::marker::PhantomData;

use serde::Deserializer;
use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};

use super::arkit::{ArkitFrame, ArkitShape, Rotation};
use super::cues::Cue;
use super::visemes::{OculusViseme, RhubarbShape};
use super::vrm::{VrmExpression, VrmFrame};
use crate::FrameRate;

/// Writes a number with at most 6 decimals and no trailing zeros (`-0` as `0`).
fn number(out: &mut String, v: f64) {
    crate::cfloat::push_trimmed(out, v, 6);
}

/// Writes `s` as a JSON string, escaped as serde_json escapes it.
fn string(out: &mut String, s: &str) {
    if s.bytes().all(|b| b >= 0x20 && b != b'"' && b != b'\\') {
        out.push('"');
        out.push_str(s);
        out.push('"');
    } else {
        out.push_str(&serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into()));
    }
}

/// Writes each item with `each`, a comma between two.
fn comma_separated<T>(
    out: &mut String,
    items: impl IntoIterator<Item = T>,
    mut each: impl FnMut(&mut String, T),
) {
    for (i, item) in items.into_iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        each(out, item);
    }
}

/// `[a,b,…]`, each item written with `each`.
fn array<T>(
    out: &mut String,
    items: impl IntoIterator<Item = T>,
    each: impl FnMut(&mut String, T),
) {
    out.push('[');
    comma_separated(out, items, each);
    out.push(']');
}

/// A frame that a JSON rig stream carries: [`ArkitFrame`] in `arkit-json`, [`VrmFrame`] in
/// `vrm-json`.
pub trait JsonFrame: sealed::Sealed {
    /// The document's `format`.
    const FORMAT: &'static str;

    /// Writes the members of the document that come after `fps`, each after a comma.
    fn head_members(out: &mut String);

    /// Writes the frame's members that come after `t`, each after a comma.
    fn members(&self, out: &mut String);
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::ArkitFrame {}
    impl Sealed for super::VrmFrame {}
}

impl JsonFrame for ArkitFrame {
    const FORMAT: &'static str = "arkit-json";

    fn head_members(out: &mut String) {
        out.push_str(",\"shapes\":");
        array(out, ArkitShape::ALL.iter().map(|s| s.name()), string);
    }

    fn members(&self, out: &mut String) {
        out.push(',');
        arkit_members(out, self);
    }
}

impl JsonFrame for VrmFrame {
    const FORMAT: &'static str = "vrm-json";

    fn head_members(out: &mut String) {
        let names = |custom: bool| {
            VrmExpression::ALL
                .iter()
                .filter(move |e| e.is_custom() == custom)
                .map(|e| e.name())
        };
        out.push_str(",\"expressions\":");
        array(out, names(false), string);
        out.push_str(",\"custom\":");
        array(out, names(true), string);
    }

    fn members(&self, out: &mut String) {
        out.push_str(",\"weights\":");
        vrm_weights(out, self);
    }
}

/// Writes a JSON rig stream a frame at a time: `{"format":…,"fps":…,` + the head members of
/// `F` + `"frames":[` + `{"frame":N,"t":T,…}` per frame + `]}`.
#[derive(Debug)]
pub struct JsonFrameWriter<W: Write, F: JsonFrame> {
    out: W,
    first: bool,
    line: String,
    frames: PhantomData<fn(&F)>,
}

/// Writes `arkit-json` a frame at a time.
pub type ArkitJsonWriter<W> = JsonFrameWriter<W, ArkitFrame>;

/// Writes `vrm-json` a frame at a time.
pub type VrmJsonWriter<W> = JsonFrameWriter<W, VrmFrame>;

impl<W: Write, F: JsonFrame> JsonFrameWriter<W, F> {
    /// Starts the document.
    ///
    /// # Errors
    /// I/O errors.
    pub fn new(mut out: W, fps: FrameRate) -> io::Result<JsonFrameWriter<W, F>> {
        let mut head = String::from("{\"format\":");
        string(&mut head, F::FORMAT);
        head.push_str(",\"fps\":");
        number(&mut head, fps.get());
        F::head_members(&mut head);
        head.push_str(",\"frames\":[");
        out.write_all(head.as_bytes())?;
        Ok(JsonFrameWriter {
            out,
            first: true,
            line: String::new(),
            frames: PhantomData,
        })
    }

    /// Writes frame `number` at `t` seconds.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame(&mut self, number: u32, t: f64, frame: &F) -> io::Result<()> {
        let l = &mut self.line;
        l.clear();
        if !self.first {
            l.push(',');
        }
        self.first = false;
        let _ = write!(l, "\n{{\"frame\":{number},\"t\":");
        self::number(l, t);
        frame.members(l);
        l.push('}');
        self.out.write_all(l.as_bytes())
    }

    /// Ends the document, flushes and gives the output back.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.write_all(b"\n]}\n")?;
        self.out.flush()?;
        Ok(self.out)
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
        out.push(',');
        string(out, key);
        out.push(':');
        rotation(out, r);
    }
}

/// `{"name":weight,…}`.
fn weight_map<'a>(out: &mut String, entries: impl Iterator<Item = (&'a str, f32)>) {
    out.push('{');
    comma_separated(out, entries, |out, (name, w)| {
        string(out, name);
        out.push(':');
        number(out, f64::from(w));
    });
    out.push('}');
}

/// `{"eyeBlinkLeft":0.1,…}` with all 52 shapes.
fn arkit_weights(out: &mut String, frame: &ArkitFrame) {
    weight_map(
        out,
        ArkitShape::ALL.iter().map(|s| (s.name(), frame.weight(*s))),
    );
}

/// `[yaw,pitch,roll]`.
fn rotation(out: &mut String, r: &Rotation) {
    array(out, r, |out, v| number(out, f64::from(*v)));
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

/// Milliseconds, rounded.
fn ms(t: f64) -> i64 {
    (t * 1000.0).round() as i64
}

/// Writes a whole number.
fn integer(out: &mut String, v: i64) {
    let _ = write!(out, "{v}");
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
    let mut doc = String::from("{\"words\":");
    array(&mut doc, words, |o, w| string(o, &w.value));
    doc.push_str(",\"wtimes\":");
    array(&mut doc, words, |o, w| integer(o, ms(w.start)));
    doc.push_str(",\"wdurations\":");
    array(&mut doc, words, |o, w| integer(o, ms(w.end) - ms(w.start)));
    doc.push_str(",\"visemes\":");
    array(&mut doc, &spoken, |o, c| string(o, c.value.name()));
    doc.push_str(",\"vtimes\":");
    array(&mut doc, &spoken, |o, c| integer(o, ms(c.start)));
    doc.push_str(",\"vdurations\":");
    array(&mut doc, &spoken, |o, c| {
        integer(o, ms(c.end) - ms(c.start))
    });
    doc.push_str("}\n");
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
    // Each row starts where the one before ends: a gap before a cue is held by the row
    // before it.
    let mut rows: Vec<(i64, i64, RhubarbShape)> = Vec::new();
    let mut push = |start: i64, stop: i64, value: RhubarbShape| {
        let start = rows.last().map_or(0, |r| r.1).max(start.min(end));
        let stop = stop.min(end);
        if stop <= start {
            return;
        }
        match rows.last_mut() {
            Some(last) if last.2 == value => last.1 = stop,
            Some(last) => {
                last.1 = start;
                rows.push((start, stop, value));
            }
            None => rows.push((start, stop, value)),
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
    let mut doc = String::from("{\n  \"metadata\": {\n    \"soundFile\": ");
    string(&mut doc, sound_file);
    let _ = write!(
        doc,
        ",\n    \"duration\": {}\n  }},\n  \"mouthCues\": [\n",
        seconds(end)
    );
    for (i, (start, stop, value)) in rows.iter().enumerate() {
        let _ = writeln!(
            doc,
            "    {{ \"start\": {}, \"end\": {}, \"value\": \"{}\" }}{}",
            seconds(*start),
            seconds(*stop),
            value.name(),
            if i + 1 < rows.len() { "," } else { "" }
        );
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
    crate::stream_format::looks_like_arkit_json(bytes)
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
) -> Result<FrameRate, ArkitJsonError> {
    let mut de = serde_json::Deserializer::from_reader(input);
    let mut state = State {
        each,
        fps: None,
        stopped: false,
        last: None,
    };
    let result = DeserializeSeed::deserialize(Doc(&mut state), &mut de)
        .and_then(|fps| de.end().map(|()| fps));
    match (result, state.fps) {
        (Ok(fps), _) => Ok(fps),
        // `each` stopped the reading, within the frames (so after `fps`).
        (Err(_), Some(fps)) if state.stopped => Ok(fps),
        (Err(e), _) => Err(ArkitJsonError {
            line: e.line().max(1),
            column: e.column().max(1),
            message: crate::fap::json::strip_position(&e),
        }),
    }
}

struct State<'a> {
    each: &'a mut dyn FnMut(u32, ArkitFrame) -> bool,
    fps: Option<FrameRate>,
    stopped: bool,
    last: Option<u32>,
}

struct Doc<'s, 'a>(&'s mut State<'a>);

impl<'de> DeserializeSeed<'de> for Doc<'_, '_> {
    type Value = FrameRate;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<FrameRate, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for Doc<'_, '_> {
    type Value = FrameRate;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an arkit-json object {\"format\":\"arkit-json\",\"fps\":…,\"frames\":[…]}")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<FrameRate, A::Error> {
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
                    let fps = FrameRate::new(fps).map_err(de::Error::custom)?;
                    self.0.fps = Some(fps);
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
        // `frames` is read only after `fps`.
        self.0
            .fps
            .filter(|_| frames_seen)
            .ok_or_else(|| de::Error::custom("no `frames`"))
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
            let mut rig = ArkitFrame {
                weights: frame.weights.0,
                ..ArkitFrame::default()
            };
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
    weights: Weights,
    #[serde(default)]
    head: Option<[f32; 3]>,
    #[serde(default, rename = "leftEye")]
    left_eye: Option<[f32; 3]>,
    #[serde(default, rename = "rightEye")]
    right_eye: Option<[f32; 3]>,
}

/// A frame's `weights`, read straight into the 52 weights: each key is matched to its shape
/// as it is read (no map and no string a key), each weight checked and clamped to [0, 1].
/// A shape the frame does not name keeps [`ArkitFrame::default`]'s weight.
struct Weights([f32; ArkitShape::COUNT]);

impl Default for Weights {
    fn default() -> Self {
        Weights(ArkitFrame::default().weights)
    }
}

impl<'de> de::Deserialize<'de> for Weights {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Weights, D::Error> {
        d.deserialize_map(WeightsVisitor)
    }
}

struct WeightsVisitor;

impl<'de> Visitor<'de> for WeightsVisitor {
    type Value = Weights;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an object of ARKit shape weights")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Weights, A::Error> {
        let mut weights = Weights::default();
        while let Some(shape) = map.next_key_seed(ShapeName)? {
            let w: f32 = map.next_value()?;
            if !w.is_finite() {
                return Err(de::Error::custom(format!(
                    "the weight of {} is not finite",
                    shape.name()
                )));
            }
            weights.0[shape.index()] = w.clamp(0.0, 1.0);
        }
        Ok(weights)
    }
}

/// A weight's key, as the [`ArkitShape`] it names ([`ArkitShape::from_name`]).
struct ShapeName;

impl<'de> DeserializeSeed<'de> for ShapeName {
    type Value = ArkitShape;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<ArkitShape, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for ShapeName {
    type Value = ArkitShape;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an ARKit shape's name")
    }
    fn visit_str<E: de::Error>(self, name: &str) -> Result<ArkitShape, E> {
        ArkitShape::from_name(name)
            .ok_or_else(|| E::custom(format!("`{}` is not an ARKit shape", name.escape_debug())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rate(fps: f64) -> FrameRate {
        FrameRate::new(fps).expect("in range")
    }

    #[test]
    fn arkit_json_round_trips() {
        let mut w = ArkitJsonWriter::new(Vec::new(), rate(25.0)).expect("start");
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
        assert_eq!(fps.get(), 25.0);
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
    fn weights_are_read_by_their_shape_names_and_refused_at_the_key() {
        let doc = |weights: &str| {
            format!(
                "{{\"format\":\"arkit-json\",\"fps\":25,\"frames\":[{{\"frame\":0,\"weights\":{{{weights}}}}}]}}"
            )
        };
        let mut got = Vec::new();
        read_arkit_json(
            doc("\"JawOpen\":0.5,\"tongueout\":2,\"eyeBlinkLeft\":-1,\"jawOpen\":0.25").as_bytes(),
            &mut |_, rig| {
                got.push(rig);
                true
            },
        )
        .expect("reads");
        let mut want = ArkitFrame::default();
        want.set_weight(ArkitShape::JawOpen, 0.25); // the last of two spellings
        want.set_weight(ArkitShape::TongueOut, 1.0); // clamped
        assert_eq!(got, [want]);
        let text = doc("\"jawOpen\":0,\"jawOpne\":1");
        let e = read_arkit_json(text.as_bytes(), &mut |_, _| true).expect_err("bad key");
        // At the key's closing quote (1-based), not at the end of its frame.
        let quote = text.find("jawOpne").expect("there") + "jawOpne\"".len() + 1;
        assert_eq!((e.line, e.column), (1, quote), "{e}");
        assert_eq!(e.message, "`jawOpne` is not an ARKit shape");
        let e = read_arkit_json(doc("\"jawopen\":1e39").as_bytes(), &mut |_, _| true)
            .expect_err("past f32");
        assert_eq!(e.message, "number out of range");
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
        // TalkingHead's times and durations are in milliseconds.
        assert_eq!(doc["vtimes"], serde_json::json!([300, 350]));
        assert_eq!(doc["vdurations"], serde_json::json!([50, 250]));
        assert_eq!(doc["words"], serde_json::json!(["ba1"]));
        assert_eq!(doc["wdurations"], serde_json::json!([300]));
    }

    /// Every writer's bytes, pinned: numbers trimmed (`-0`, NaN and rounding to `0`),
    /// strings escaped, cues made contiguous.
    #[test]
    fn writers_write_these_bytes() {
        let mut doc = String::new();
        let mut a = ArkitJsonWriter::new(Vec::new(), rate(29.97)).expect("start");
        let mut f = ArkitFrame::default();
        f.weights[0] = 0.123_456_78;
        f.weights[1] = -0.0;
        f.weights[2] = f32::NAN;
        f.weights[3] = 1.0;
        f.weights[51] = 0.000_000_4;
        f.head = [0.1, -0.000_000_1, -0.05];
        f.left_eye = [0.5, 0.25, 0.0];
        a.write_frame(0, 0.0, &f).expect("frame");
        a.write_frame(7, 0.233_566_9, &ArkitFrame::default())
            .expect("frame");
        doc.push_str(&String::from_utf8(a.finish().expect("end")).expect("utf-8"));
        let mut v = VrmJsonWriter::new(Vec::new(), rate(25.0)).expect("start");
        let mut vf = VrmFrame::default();
        vf.weights[0] = 0.75;
        vf.weights[18] = 0.015_625;
        v.write_frame(3, 0.12, &vf).expect("frame");
        v.write_frame(4, 0.16, &VrmFrame::default()).expect("frame");
        doc.push_str(&String::from_utf8(v.finish().expect("end")).expect("utf-8"));
        fn cue<T>(start: f64, end: f64, value: T) -> Cue<T> {
            Cue { start, end, value }
        }
        let visemes = [
            cue(0.0, 0.1, OculusViseme::Sil),
            cue(0.1, 0.2004, OculusViseme::Pp),
            cue(0.2004, 0.2006, OculusViseme::Aa),
            cue(0.2006, 0.45, OculusViseme::Nn),
        ];
        let words = [
            cue(0.1, 0.45, "ba\"\\\n\u{1}你".to_owned()),
            cue(0.45, 0.5, "x".to_owned()),
        ];
        let th = write_talkinghead(Vec::new(), &visemes, &words).expect("written");
        doc.push_str(&String::from_utf8(th).expect("utf-8"));
        let shapes = [
            cue(0.0, 0.004, RhubarbShape::A),
            cue(0.12, 0.3, RhubarbShape::B),
            cue(0.3, 0.31, RhubarbShape::B),
            cue(0.35, 0.5, RhubarbShape::C),
            cue(0.5, 0.501, RhubarbShape::D),
            cue(0.6, 0.9, RhubarbShape::X),
            cue(0.9, 1.0, RhubarbShape::E),
        ];
        for duration in [1.26, 0.95, 0.0] {
            let r = write_rhubarb(Vec::new(), &shapes, duration, "dir/\"a\".wav").expect("written");
            doc.push_str(&String::from_utf8(r).expect("utf-8"));
        }
        let r = write_rhubarb(Vec::new(), &[], 0.5, "b.wav").expect("written");
        doc.push_str(&String::from_utf8(r).expect("utf-8"));
        insta::assert_snapshot!(doc);
    }
}
