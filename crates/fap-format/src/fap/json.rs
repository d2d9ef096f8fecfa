//! JSON export and import of FAP streams.
//!
//! The shape is stable (scripts depend on it):
//!
//! ```json
//! {"header":{"version":"2.1","name":"demo","fps":25,"frames":2},
//!  "frames":[{"frame":0,"faps":{"3":10,"4":-154.8}},
//!            {"frame":1,"faps":{},"viseme":[1,0,63,0],"expression":[1,40,0,0,0,0]}]}
//! ```
//!
//! - `faps` holds exactly the present low-level FAPs, keyed by FAP number; values are JSON
//!   numbers (whole values without a decimal point, others in the shortest form that reads
//!   back as the same 32-bit float).
//! - `viseme` is `[select1, select2, blend, def]` and `expression` is
//!   `[select1, intensity1, select2, intensity2, init_face, def]`, present only when FAP 1 /
//!   FAP 2 are. In the dialects that write FAP 1/2 as one number (older Xface, Greta) they
//!   are that number instead of an array.
//! - `comments` (on the header and on frames) and `trailing_comments` appear only when the
//!   input had `#` lines.
//!
//! [`Stream`], [`Header`] and [`Frame`] implement serde's `Serialize` (and `Stream`
//! `Deserialize`) in this shape, so the model also goes to and from any other serde format.

use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, Read, Write};

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use super::frame::{ExpressionFields, Fap1, Fap2, Frame, VisemeFields};
use super::header::Header;
use super::stream::Stream;
use crate::tables::faps::FapId;

/// A JSON number for a FAP value: an integer when the value is whole.
pub(super) struct Num(pub(super) f32);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0 + 0.0;
        if v.fract() == 0.0 && v.abs() < 9.0e15 {
            s.serialize_i64(v as i64)
        } else {
            s.serialize_f32(v)
        }
    }
}

struct Fps(f64);

impl Serialize for Fps {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.fract() == 0.0 && self.0.abs() < 9.0e15 {
            s.serialize_i64(self.0 as i64)
        } else {
            s.serialize_f64(self.0)
        }
    }
}

struct HeaderJson<'a>(&'a Header);

impl Serialize for HeaderJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let h = self.0;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("version", &h.version)?;
        m.serialize_entry("name", &h.name)?;
        m.serialize_entry("fps", &Fps(h.fps))?;
        m.serialize_entry("frames", &h.declared_frames)?;
        if !h.comments.is_empty() {
            m.serialize_entry("comments", &h.comments)?;
        }
        m.end()
    }
}

pub(super) struct Faps<'a>(pub(super) &'a Frame);

impl Serialize for Faps<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.low_level_mask().len()))?;
        for (fap, v) in self.0.low_level() {
            m.serialize_entry(&fap.number().to_string(), &Num(v))?;
        }
        m.end()
    }
}

/// The `viseme` and `expression` entries of a frame, when FAP 1 / FAP 2 are present.
pub(super) fn high_level_entries<M: SerializeMap>(m: &mut M, f: &Frame) -> Result<(), M::Error> {
    match f.viseme {
        Some(Fap1::Viseme(v)) => m.serialize_entry("viseme", &v.fields())?,
        Some(Fap1::Single(v)) => m.serialize_entry("viseme", &Num(v))?,
        None => {}
    }
    match f.expression {
        Some(Fap2::Expression(e)) => m.serialize_entry("expression", &e.fields())?,
        Some(Fap2::Single(v)) => m.serialize_entry("expression", &Num(v))?,
        None => {}
    }
    Ok(())
}

/// Serializes one frame in the documented JSON shape.
pub struct FrameJson<'a>(pub &'a Frame);

impl Serialize for FrameJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let f = self.0;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("frame", &f.number)?;
        m.serialize_entry("faps", &Faps(f))?;
        high_level_entries(&mut m, f)?;
        if !f.comments.is_empty() {
            m.serialize_entry("comments", &f.comments)?;
        }
        m.end()
    }
}

impl Serialize for Frame {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        FrameJson(self).serialize(s)
    }
}

impl Serialize for Header {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        HeaderJson(self).serialize(s)
    }
}

impl Serialize for Stream {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("header", &self.header)?;
        m.serialize_entry("frames", &self.frames)?;
        if !self.trailing_comments.is_empty() {
            m.serialize_entry("trailing_comments", &self.trailing_comments)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Stream {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        StreamDoc::deserialize(d).map(StreamDoc::into_stream)
    }
}

/// Writes a stream as JSON frame by frame, in constant memory.
pub struct JsonWriter<W: Write> {
    out: W,
    first: bool,
}

impl<W: Write> JsonWriter<W> {
    /// Writes the opening and the header.
    ///
    /// # Errors
    /// I/O errors.
    pub fn new(mut out: W, header: &Header) -> io::Result<JsonWriter<W>> {
        out.write_all(b"{\"header\":")?;
        serde_json::to_writer(&mut out, &HeaderJson(header))?;
        out.write_all(b",\"frames\":[")?;
        Ok(JsonWriter { out, first: true })
    }

    /// Writes one frame, on a line of its own.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame(&mut self, frame: &Frame) -> io::Result<()> {
        self.out
            .write_all(if self.first { b"\n" } else { b",\n" })?;
        self.first = false;
        serde_json::to_writer(&mut self.out, &FrameJson(frame))?;
        Ok(())
    }

    /// Writes the trailing comments (if any) and the closing, flushes, and gives the output
    /// back.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(mut self, trailing_comments: &[String]) -> io::Result<W> {
        self.out.write_all(b"]")?;
        if !trailing_comments.is_empty() {
            self.out.write_all(b",\"trailing_comments\":")?;
            serde_json::to_writer(&mut self.out, trailing_comments)?;
        }
        self.out.write_all(b"}\n")?;
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Writes a whole stream as JSON.
///
/// # Errors
/// I/O errors.
pub fn to_writer<W: Write>(out: W, stream: &Stream) -> io::Result<W> {
    let mut w = JsonWriter::new(out, &stream.header)?;
    for f in &stream.frames {
        w.write_frame(f)?;
    }
    w.finish(&stream.trailing_comments)
}

/// Reading JSON failed: a syntax or shape error at a line and column.
#[derive(Debug, thiserror::Error)]
#[error("{line}:{column}: {message}")]
pub struct JsonError {
    /// 1-based line (0 for I/O errors).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// Reads a stream from JSON in the documented shape.
///
/// # Errors
/// [`JsonError`] with the position of the first problem: bad JSON, an unknown field, a key
/// that is not a low-level FAP number, a value that is not a finite number, or FAP 1/2
/// fields out of range.
pub fn from_reader<R: Read>(input: R) -> Result<Stream, JsonError> {
    let doc: StreamDoc = serde_json::from_reader(input).map_err(|e| JsonError {
        line: e.line(),
        column: e.column().max(1),
        message: strip_position(&e),
    })?;
    Ok(doc.into_stream())
}

/// What [`for_each_frame`] read besides the frames.
#[derive(Clone, Debug, PartialEq)]
pub struct JsonOutline {
    /// The header (`None` only when reading stopped before it, in a document that puts
    /// `frames` first).
    pub header: Option<Header>,
    /// The trailing comments (empty when reading stopped before them).
    pub trailing_comments: Vec<String>,
    /// Whether `each` stopped the reading.
    pub stopped: bool,
}

/// Reads a stream from JSON frame by frame, in constant memory: `each` gets every frame as
/// it is read and returns whether to go on. The document is checked as [`from_reader`]
/// checks it, up to where reading stopped.
///
/// # Errors
/// As [`from_reader`]; a missing `header` or `frames` is an error too.
pub fn for_each_frame<R: Read>(
    input: R,
    each: &mut dyn FnMut(Frame) -> bool,
) -> Result<JsonOutline, JsonError> {
    let mut de = serde_json::Deserializer::from_reader(input);
    let mut outline = JsonOutline {
        header: None,
        trailing_comments: Vec::new(),
        stopped: false,
    };
    let result = de::DeserializeSeed::deserialize(
        StreamSeed {
            each,
            outline: &mut outline,
        },
        &mut de,
    )
    .and_then(|()| de.end());
    match result {
        Ok(()) => Ok(outline),
        Err(_) if outline.stopped => Ok(outline),
        Err(e) => Err(JsonError {
            line: e.line(),
            column: e.column().max(1),
            message: strip_position(&e),
        }),
    }
}

/// The message of the error that stops reading when `each` says so.
const STOPPED: &str = "reading stopped by the caller";

struct StreamSeed<'a, 'b> {
    each: &'a mut dyn FnMut(Frame) -> bool,
    outline: &'b mut JsonOutline,
}

impl<'de> de::DeserializeSeed<'de> for StreamSeed<'_, '_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for StreamSeed<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a stream object {\"header\":...,\"frames\":[...]}")
    }
    fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut frames_seen = false;
        while let Some(key) = map.next_key::<String>()? {
            match key.as_str() {
                "header" => {
                    let h: HeaderDoc = map.next_value()?;
                    self.outline.header = Some(Header {
                        version: h.version,
                        name: h.name,
                        fps: h.fps,
                        declared_frames: h.frames,
                        comments: h.comments,
                    });
                }
                "frames" => {
                    frames_seen = true;
                    map.next_value_seed(FramesSeed {
                        each: &mut *self.each,
                        stopped: &mut self.outline.stopped,
                    })?;
                }
                "trailing_comments" => self.outline.trailing_comments = map.next_value()?,
                other => {
                    return Err(de::Error::unknown_field(
                        other,
                        &["header", "frames", "trailing_comments"],
                    ));
                }
            }
        }
        if self.outline.header.is_none() {
            return Err(de::Error::missing_field("header"));
        }
        if !frames_seen {
            return Err(de::Error::missing_field("frames"));
        }
        Ok(())
    }
}

struct FramesSeed<'a, 'b> {
    each: &'a mut dyn FnMut(Frame) -> bool,
    stopped: &'b mut bool,
}

impl<'de> de::DeserializeSeed<'de> for FramesSeed<'_, '_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for FramesSeed<'_, '_> {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an array of frames")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(f) = seq.next_element::<FrameDoc>()? {
            if !(self.each)(f.into_frame()) {
                *self.stopped = true;
                return Err(de::Error::custom(STOPPED));
            }
        }
        Ok(())
    }
}

/// A serde_json error's message without the ` at line L column C` it ends with (callers
/// report the position in their own fields).
pub(crate) fn strip_position(e: &serde_json::Error) -> String {
    let mut text = e.to_string();
    if let Some(i) = text.rfind(" at line ") {
        text.truncate(i);
    }
    text
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StreamDoc {
    header: HeaderDoc,
    frames: Vec<FrameDoc>,
    #[serde(default)]
    trailing_comments: Vec<String>,
}

impl StreamDoc {
    fn into_stream(self) -> Stream {
        let header = Header {
            version: self.header.version,
            name: self.header.name,
            fps: self.header.fps,
            declared_frames: self.header.frames,
            comments: self.header.comments,
        };
        let frames = self.frames.into_iter().map(FrameDoc::into_frame).collect();
        Stream {
            header,
            frames,
            trailing_comments: self.trailing_comments,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct HeaderDoc {
    version: String,
    name: String,
    fps: f64,
    frames: u64,
    #[serde(default)]
    comments: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameDoc {
    frame: u32,
    #[serde(default)]
    faps: BTreeMap<FapKey, Finite>,
    #[serde(default)]
    viseme: Option<VisemeDoc>,
    #[serde(default)]
    expression: Option<ExpressionDoc>,
    #[serde(default)]
    comments: Vec<String>,
}

impl FrameDoc {
    fn into_frame(self) -> Frame {
        let mut frame = Frame::new(self.frame);
        for (FapKey(fap), Finite(v)) in self.faps {
            frame.put(fap, v);
        }
        frame.viseme = self.viseme.map(|v| v.0);
        frame.expression = self.expression.map(|e| e.0);
        frame.comments = self.comments;
        frame
    }
}

#[derive(PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct FapKey(pub(super) FapId);

impl<'de> Deserialize<'de> for FapKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse::<u8>()
            .ok()
            .and_then(FapId::new)
            .filter(|f| !f.is_high_level())
            .map(FapKey)
            .ok_or_else(|| {
                de::Error::custom(format!("`{s}` is not a low-level FAP number (3 to 68)"))
            })
    }
}

pub(super) struct Finite(pub(super) f32);

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f32::deserialize(d)?;
        if v.is_finite() {
            Ok(Finite(v))
        } else {
            Err(de::Error::custom(
                "a FAP value must be a finite 32-bit number",
            ))
        }
    }
}

/// FAP 1 or 2 as JSON: a number, or an array of integer fields with maxima.
fn high_level<'de, D: Deserializer<'de>>(
    d: D,
    what: &'static str,
    max: &'static [u8],
) -> Result<Result<Vec<u8>, f32>, D::Error> {
    struct V {
        what: &'static str,
        max: &'static [u8],
    }
    impl<'de> Visitor<'de> for V {
        type Value = Result<Vec<u8>, f32>;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(
                f,
                "the {} fields as an array of {} integers, or one number",
                self.what,
                self.max.len()
            )
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
            let f = v as f32;
            if f.is_finite() {
                Ok(Err(f))
            } else {
                Err(E::custom("a FAP value must be a finite 32-bit number"))
            }
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
            self.visit_f64(v as f64)
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
            self.visit_f64(v as f64)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut out = Vec::with_capacity(self.max.len());
            while let Some(v) = seq.next_element::<u64>()? {
                let i = out.len();
                let Some(&max) = self.max.get(i) else {
                    return Err(de::Error::custom(format!(
                        "{} takes {} fields",
                        self.what,
                        self.max.len()
                    )));
                };
                match u8::try_from(v) {
                    Ok(v) if v <= max => out.push(v),
                    _ => {
                        return Err(de::Error::custom(format!(
                            "{} field {} is {v}; the largest is {max}",
                            self.what,
                            i + 1
                        )));
                    }
                }
            }
            if out.len() != self.max.len() {
                return Err(de::Error::custom(format!(
                    "{} takes {} fields, found {}",
                    self.what,
                    self.max.len(),
                    out.len()
                )));
            }
            Ok(Ok(out))
        }
    }
    d.deserialize_any(V { what, max })
}

pub(super) struct VisemeDoc(pub(super) Fap1);

impl<'de> Deserialize<'de> for VisemeDoc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(VisemeDoc(
            match high_level(d, "viseme", &[14, 14, 63, 1])? {
                Ok(f) => Fap1::Viseme(VisemeFields::from_fields([f[0], f[1], f[2], f[3]])),
                Err(v) => Fap1::Single(v),
            },
        ))
    }
}

pub(super) struct ExpressionDoc(pub(super) Fap2);

impl<'de> Deserialize<'de> for ExpressionDoc {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(ExpressionDoc(
            match high_level(d, "expression", &[6, 63, 6, 63, 1, 1])? {
                Ok(f) => Fap2::Expression(ExpressionFields::from_fields([
                    f[0], f[1], f[2], f[3], f[4], f[5],
                ])),
                Err(v) => Fap2::Single(v),
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_position_drops_only_the_trailing_position() {
        let e = serde_json::from_str::<u32>("\"x\"").expect_err("not a number");
        assert!(e.to_string().ends_with(" at line 1 column 3"), "{e}");
        assert_eq!(
            strip_position(&e),
            "invalid type: string \"x\", expected u32"
        );
    }

    fn sample() -> Stream {
        let mut a = Frame::new(0);
        a.put(FapId::OPEN_JAW, 10.0);
        a.put(FapId::LOWER_T_MIDLIP, -154.8);
        let mut b = Frame::new(1);
        b.viseme = Some(Fap1::Viseme(VisemeFields {
            select1: 1,
            select2: 0,
            blend: 63,
            def: false,
        }));
        b.expression = Some(Fap2::Expression(ExpressionFields {
            select1: 1,
            intensity1: 40,
            ..ExpressionFields::default()
        }));
        b.comments = vec![" joy".into()];
        Stream {
            header: Header::new("demo", 25.0, 2),
            frames: vec![a, b],
            trailing_comments: vec![],
        }
    }

    #[test]
    fn documented_shape() {
        let text =
            String::from_utf8(to_writer(Vec::new(), &sample()).expect("in memory")).expect("utf8");
        insta::assert_snapshot!(text, @r###"
        {"header":{"version":"2.1","name":"demo","fps":25,"frames":2},"frames":[
        {"frame":0,"faps":{"3":10,"4":-154.8}},
        {"frame":1,"faps":{},"viseme":[1,0,63,0],"expression":[1,40,0,0,0,0],"comments":[" joy"]}]}
        "###);
        assert_eq!(from_reader(text.as_bytes()).expect("reads back"), sample());
        // The model's own serde impls give the same document.
        let via_serde = serde_json::to_string(&sample()).expect("serializes");
        assert_eq!(
            serde_json::from_str::<serde_json::Value>(&via_serde).expect("json"),
            serde_json::from_str::<serde_json::Value>(&text).expect("json")
        );
        assert_eq!(
            serde_json::from_str::<Stream>(&via_serde).expect("deserializes"),
            sample()
        );
    }

    #[test]
    fn errors_carry_positions() {
        let bad = "{\"header\":{\"version\":\"2.1\",\"name\":\"x\",\"fps\":25,\"frames\":1},\n\"frames\":[{\"frame\":0,\"faps\":{\"70\":1}}]}";
        let e = from_reader(bad.as_bytes()).expect_err("70 is no FAP");
        assert_eq!(
            (e.line, e.message.as_str()),
            (2, "`70` is not a low-level FAP number (3 to 68)")
        );
        let bad = "{\"header\":{\"version\":\"2.1\",\"name\":\"x\",\"fps\":25,\"frames\":1},\"frames\":[{\"frame\":0,\"viseme\":[15,0,0,0]}]}";
        let e = from_reader(bad.as_bytes()).expect_err("15 is out of range");
        assert!(
            e.message
                .contains("viseme field 1 is 15; the largest is 14"),
            "{}",
            e.message
        );
    }
}
