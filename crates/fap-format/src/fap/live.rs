//! Live FAP streams: frames one at a time with no header, as a generator produces them
//! (`fap-gen --stream`) and a player shows them as they arrive (`fap-view -`).
//!
//! Two forms ([`LiveFormat`]):
//! - **jsonl**: one JSON object per line. A frame is
//!   `{"frame":N,"t":seconds,"faps":{"3":12,"4":-40}}`, with `viseme` and `expression` as in
//!   [`super::json`] when FAP 1 / FAP 2 are present. Any other object has an `"event"` key
//!   (the generator's events, such as `{"event":"viseme",...}`) and is passed on as an
//!   [`Item::Event`].
//! - **xface-frames**: the headerless network form that Xface's `FAPFile::openString`
//!   (QFace) reads: for every frame a line of 68 mask integers (1 present, 0 absent) and a
//!   line of the present low-level values in FAP order. FAP 1 and FAP 2 take no value in
//!   that reader, so they are always written absent. Frames have no numbers: they count
//!   from 0. The reader takes the values as tokens over any line breaks, as QFace does, and
//!   skips blank lines and `#` comment lines.
//!
//! Both readers work line by line from any [`BufRead`], with at most [`MAX_LINE_BYTES`]
//! held, so a reader shows each frame as soon as its line has arrived.

use std::fmt;
use std::io::{self, BufRead, Write};

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use super::frame::Frame;
use super::json::{ExpressionDoc, FapKey, Faps, Finite, VisemeDoc, high_level_entries};
use crate::StreamFormat;
use crate::tables::faps::FapId;

/// The longest line read, bytes.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The frame rate of the xface-frames form, which carries none (QFace plays it at 25).
pub const XFACE_FRAMES_FPS: f64 = 25.0;

/// A live stream's form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LiveFormat {
    /// One JSON object per line.
    Jsonl,
    /// Headerless Xface mask/values line pairs.
    XfaceFrames,
}

impl LiveFormat {
    /// The form's name on the command line (`jsonl`, `xface-frames`).
    pub fn name(self) -> &'static str {
        match self {
            LiveFormat::Jsonl => "jsonl",
            LiveFormat::XfaceFrames => "xface-frames",
        }
    }
    /// The live form of a [`StreamFormat`], for the two live ones
    /// ([`StreamFormat::is_live`]).
    pub fn from_format(format: StreamFormat) -> Option<LiveFormat> {
        match format {
            StreamFormat::JsonLines => Some(LiveFormat::Jsonl),
            StreamFormat::XfaceFrames => Some(LiveFormat::XfaceFrames),
            _ => None,
        }
    }

    /// The live form a stream's first line shows, if it is one
    /// ([`StreamFormat::from_first_line`]).
    pub fn from_first_line(first_line: &[u8]) -> Option<LiveFormat> {
        LiveFormat::from_format(StreamFormat::from_first_line(first_line)?)
    }

    /// This form as a [`StreamFormat`].
    pub fn format(self) -> StreamFormat {
        match self {
            LiveFormat::Jsonl => StreamFormat::JsonLines,
            LiveFormat::XfaceFrames => StreamFormat::XfaceFrames,
        }
    }
}

/// A frame with its time, in the jsonl shape.
struct LiveFrame<'a> {
    frame: &'a Frame,
    t: f64,
}

impl Serialize for LiveFrame<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let f = self.frame;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("frame", &f.number)?;
        m.serialize_entry("t", &self.t)?;
        m.serialize_entry("faps", &Faps(f))?;
        high_level_entries(&mut m, f)?;
        m.end()
    }
}

/// Writes a live stream, a frame (or event) at a time.
#[derive(Debug)]
pub struct LiveWriter<W: Write> {
    out: W,
    format: LiveFormat,
    fps: f64,
    line: String,
}

impl<W: Write> LiveWriter<W> {
    /// A writer of `format`; frame n is at n / `fps` seconds.
    pub fn new(out: W, format: LiveFormat, fps: f64) -> LiveWriter<W> {
        LiveWriter {
            out,
            format,
            fps,
            line: String::new(),
        }
    }

    /// Writes one frame (it is not flushed: see [`LiveWriter::flush`]).
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame(&mut self, frame: &Frame) -> io::Result<()> {
        match self.format {
            LiveFormat::Jsonl => {
                let t = f64::from(frame.number) / self.fps;
                serde_json::to_writer(&mut self.out, &LiveFrame { frame, t })?;
                self.out.write_all(b"\n")
            }
            LiveFormat::XfaceFrames => {
                use std::fmt::Write as _;
                self.line.clear();
                for k in 0..FapId::COUNT {
                    let f = FapId::from_index(k);
                    let on = !f.is_high_level() && frame.contains(f);
                    self.line.push_str(if on { "1" } else { "0" });
                    self.line
                        .push(if k + 1 == FapId::COUNT { '\n' } else { ' ' });
                }
                let mut first = true;
                for (_, v) in frame.low_level() {
                    if !first {
                        self.line.push(' ');
                    }
                    first = false;
                    let v = v + 0.0;
                    if v.fract() == 0.0 && v.abs() < 1.0e9 {
                        let _ = write!(self.line, "{}", v as i64);
                    } else {
                        let _ = write!(self.line, "{v}");
                    }
                }
                self.line.push('\n');
                self.out.write_all(self.line.as_bytes())
            }
        }
    }

    /// Writes one frame with more members in its jsonl object: `members` is JSON object
    /// members, each after a comma (`,"arkit":{…}`), put before the closing brace. The
    /// xface-frames form has no place for them and writes the frame alone.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame_with(&mut self, frame: &Frame, members: &str) -> io::Result<()> {
        if self.format != LiveFormat::Jsonl || members.is_empty() {
            return self.write_frame(frame);
        }
        let t = f64::from(frame.number) / self.fps;
        let mut line = serde_json::to_vec(&LiveFrame { frame, t })?;
        line.pop(); // the closing brace
        line.extend_from_slice(members.as_bytes());
        line.extend_from_slice(b"}\n");
        self.out.write_all(&line)
    }

    /// Writes an event object (jsonl only; the xface-frames form has no place for one, and
    /// it is skipped there).
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_event<T: Serialize>(&mut self, event: &T) -> io::Result<()> {
        if self.format == LiveFormat::Jsonl {
            serde_json::to_writer(&mut self.out, event)?;
            self.out.write_all(b"\n")?;
        }
        Ok(())
    }

    /// Flushes what was written, so that a reader on the other end of a pipe sees it.
    ///
    /// # Errors
    /// I/O errors.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// Gives the output back.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// What a live stream carries.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // frames are the common case; boxing them costs more
pub enum Item {
    /// A frame.
    Frame(Frame),
    /// An event object (jsonl), as parsed.
    Event(serde_json::Value),
}

/// A live stream that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// Reading failed.
    #[error("cannot read: {0}")]
    Io(#[from] io::Error),
    /// A line is not what the form allows.
    #[error("{line}:{column}: {message}")]
    Syntax {
        /// 1-based line.
        line: u64,
        /// 1-based column (characters).
        column: u64,
        /// What was wrong and what was expected.
        message: String,
    },
}

impl LiveError {
    fn at(line: u64, column: u64, message: impl Into<String>) -> LiveError {
        LiveError::Syntax {
            line,
            column,
            message: message.into(),
        }
    }
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FrameLine {
    frame: u32,
    #[serde(default)]
    t: Option<f64>,
    #[serde(default)]
    faps: std::collections::BTreeMap<FapKey, Finite>,
    #[serde(default)]
    viseme: Option<VisemeDoc>,
    #[serde(default)]
    expression: Option<ExpressionDoc>,
}

/// Reads a live stream item by item, in either form (told apart by the first character
/// that is not white space: `{` is jsonl).
#[derive(Debug)]
pub struct LiveReader<R: BufRead> {
    input: R,
    format: Option<LiveFormat>,
    line: u64,
    buf: Vec<u8>,
    /// xface-frames: the tokens of the current line not used yet, with their columns.
    tokens: Vec<(String, u64)>,
    next_frame: u32,
    fps: Option<f64>,
    failed: bool,
}

impl<R: BufRead> LiveReader<R> {
    /// A reader that finds the form from the first line.
    pub fn new(input: R) -> LiveReader<R> {
        LiveReader {
            input,
            format: None,
            line: 0,
            buf: Vec::new(),
            tokens: Vec::new(),
            next_frame: 0,
            fps: None,
            failed: false,
        }
    }

    /// A reader of a known form.
    pub fn with_format(input: R, format: LiveFormat) -> LiveReader<R> {
        LiveReader {
            format: Some(format),
            ..LiveReader::new(input)
        }
    }

    /// The form, once known.
    pub fn format(&self) -> Option<LiveFormat> {
        self.format
    }

    /// The frame rate, as far as the stream tells it: from the first jsonl frame after
    /// frame 0 (number / t), [`XFACE_FRAMES_FPS`] for xface-frames.
    pub fn fps(&self) -> Option<f64> {
        match self.format {
            Some(LiveFormat::XfaceFrames) => Some(XFACE_FRAMES_FPS),
            _ => self.fps,
        }
    }

    /// The next line without its end, or `None` at the end of input.
    fn next_line(&mut self) -> Result<Option<String>, LiveError> {
        self.buf.clear();
        let n = io::Read::take(self.input.by_ref(), MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut self.buf)?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        if self.buf.len() > MAX_LINE_BYTES {
            return Err(LiveError::at(
                self.line,
                1,
                format!("a line longer than {MAX_LINE_BYTES} bytes"),
            ));
        }
        while matches!(self.buf.last(), Some(b'\n' | b'\r')) {
            self.buf.pop();
        }
        String::from_utf8(std::mem::take(&mut self.buf))
            .map(Some)
            .map_err(|e| {
                let at = e.utf8_error().valid_up_to();
                let column =
                    String::from_utf8_lossy(&e.as_bytes()[..at]).chars().count() as u64 + 1;
                LiveError::at(self.line, column, "the line is not UTF-8")
            })
    }

    fn jsonl(&mut self, text: &str) -> Result<Item, LiveError> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            LiveError::at(
                self.line,
                e.column() as u64,
                super::json::strip_position(&e),
            )
        })?;
        let is_event = value.as_object().is_some_and(|m| m.contains_key("event"));
        if is_event {
            return Ok(Item::Event(value));
        }
        let f: FrameLine = serde_json::from_value(value).map_err(|e| {
            LiveError::at(
                self.line,
                1,
                format!(
                    "{}; a frame line is {{\"frame\":N,\"t\":seconds,\"faps\":{{...}}}}",
                    super::json::strip_position(&e)
                ),
            )
        })?;
        if let Some(t) = f.t
            && self.fps.is_none()
            && f.frame > 0
            && t.is_finite()
            && t > 0.0
        {
            let fps = f64::from(f.frame) / t;
            self.fps = crate::FrameRate::new(fps).ok().map(crate::FrameRate::get);
        }
        let mut frame = Frame::new(f.frame);
        for (FapKey(fap), Finite(v)) in f.faps {
            frame.put(fap, v);
        }
        frame.viseme = f.viseme.map(|v| v.0);
        frame.expression = f.expression.map(|e| e.0);
        Ok(Item::Frame(frame))
    }

    /// The next xface-frames token, with its line and column, or `None` at the end.
    fn token(&mut self) -> Result<Option<(String, u64, u64)>, LiveError> {
        while self.tokens.is_empty() {
            let Some(line) = self.next_line()? else {
                return Ok(None);
            };
            if line.trim_start().starts_with('#') {
                continue;
            }
            let mut current = String::new();
            let mut start = 1u64;
            for (column, c) in (1u64..).zip(line.chars()) {
                if c.is_whitespace() {
                    if !current.is_empty() {
                        self.tokens.push((std::mem::take(&mut current), start));
                    }
                } else {
                    if current.is_empty() {
                        start = column;
                    }
                    current.push(c);
                }
            }
            if !current.is_empty() {
                self.tokens.push((current, start));
            }
            self.tokens.reverse();
        }
        Ok(self.tokens.pop().map(|(t, c)| (t, self.line, c)))
    }

    fn xface_frame(&mut self) -> Result<Option<Item>, LiveError> {
        let mut mask = [false; FapId::COUNT];
        for (k, slot) in mask.iter_mut().enumerate() {
            let Some((tok, line, column)) = self.token()? else {
                if k == 0 {
                    return Ok(None);
                }
                return Err(LiveError::at(
                    self.line + 1,
                    1,
                    format!(
                        "the input ends inside a mask: {k} of {} mask values",
                        FapId::COUNT
                    ),
                ));
            };
            *slot = match tok.as_str() {
                "0" => false,
                "1" => true,
                _ => {
                    return Err(LiveError::at(
                        line,
                        column,
                        format!("mask value {} is `{tok}`; expected 0 or 1", k + 1),
                    ));
                }
            };
        }
        let mut frame = Frame::new(self.next_frame);
        for (k, _) in mask.iter().enumerate().filter(|(_, on)| **on) {
            let fap = FapId::from_index(k);
            let Some((tok, line, column)) = self.token()? else {
                return Err(LiveError::at(
                    self.line + 1,
                    1,
                    format!("the input ends before the value of FAP {}", fap.number()),
                ));
            };
            if fap.is_high_level() {
                // QFace reads no value for FAP 1 / FAP 2; a mask of 1 there is refused, so
                // that values do not shift.
                return Err(LiveError::at(
                    line,
                    column,
                    format!(
                        "FAP {} is masked, but the xface-frames form carries no FAP 1 or 2",
                        fap.number()
                    ),
                ));
            }
            let v: f32 = tok
                .parse()
                .ok()
                .filter(|v: &f32| v.is_finite())
                .ok_or_else(|| {
                    LiveError::at(
                        line,
                        column,
                        format!(
                            "the value of FAP {} is `{tok}`; expected a number",
                            fap.number()
                        ),
                    )
                })?;
            frame.put(fap, v);
        }
        self.next_frame = self.next_frame.saturating_add(1);
        Ok(Some(Item::Frame(frame)))
    }

    fn read_item(&mut self) -> Result<Option<Item>, LiveError> {
        if self.format == Some(LiveFormat::XfaceFrames) {
            return self.xface_frame();
        }
        loop {
            if self.format.is_none() {
                // Peek at the first character that is not white space.
                let buf = self.input.fill_buf()?;
                if buf.is_empty() {
                    return Ok(None);
                }
                match buf.iter().position(|b| !b.is_ascii_whitespace()) {
                    Some(i) => {
                        self.format = Some(if buf[i] == b'{' {
                            LiveFormat::Jsonl
                        } else {
                            LiveFormat::XfaceFrames
                        });
                        if self.format == Some(LiveFormat::XfaceFrames) {
                            return self.xface_frame();
                        }
                    }
                    None => {
                        let n = buf.len();
                        let lines = buf.iter().filter(|&&b| b == b'\n').count() as u64;
                        self.input.consume(n);
                        self.line += lines;
                        continue;
                    }
                }
            }
            let Some(line) = self.next_line()? else {
                return Ok(None);
            };
            let text = line.trim();
            if text.is_empty() {
                continue;
            }
            return self.jsonl(text).map(Some);
        }
    }
}

impl<R: BufRead> Iterator for LiveReader<R> {
    type Item = Result<Item, LiveError>;

    /// The next item; after an error, `None`.
    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let item = self.read_item().transpose();
        if matches!(item, Some(Err(_))) {
            self.failed = true;
        }
        item
    }
}

impl fmt::Display for LiveFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fap::Fap1;
    use proptest::prelude::*;

    fn frame(number: u32, values: &[(u8, f32)]) -> Frame {
        let mut f = Frame::new(number);
        for &(fap, v) in values {
            f.put(FapId::new(fap).expect("fap"), v);
        }
        f
    }

    fn read_all(bytes: &[u8]) -> Result<Vec<Item>, LiveError> {
        LiveReader::new(bytes).collect()
    }

    #[test]
    fn jsonl_lines_have_the_documented_shape() {
        let mut w = LiveWriter::new(Vec::new(), LiveFormat::Jsonl, 25.0);
        w.write_frame(&frame(3, &[(3, 120.0), (19, -2.5)]))
            .expect("write");
        w.write_event(&serde_json::json!({"event": "rest", "from": 1.0, "to": 2.0}))
            .expect("event");
        let text = String::from_utf8(w.into_inner()).expect("utf-8");
        assert_eq!(
            text,
            "{\"frame\":3,\"t\":0.12,\"faps\":{\"3\":120,\"19\":-2.5}}\n\
             {\"event\":\"rest\",\"from\":1.0,\"to\":2.0}\n"
        );
        let items = read_all(text.as_bytes()).expect("read");
        assert_eq!(items[0], Item::Frame(frame(3, &[(3, 120.0), (19, -2.5)])));
        assert!(matches!(&items[1], Item::Event(v) if v["event"] == "rest"));
    }

    #[test]
    fn xface_frames_are_mask_and_value_lines() {
        let mut w = LiveWriter::new(Vec::new(), LiveFormat::XfaceFrames, 25.0);
        let mut f = frame(0, &[(3, 120.0), (68, -1.0)]);
        f.viseme = Some(Fap1::Single(3.0));
        w.write_frame(&f).expect("write");
        let text = String::from_utf8(w.into_inner()).expect("utf-8");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        let mask: Vec<&str> = lines[0].split(' ').collect();
        assert_eq!(mask.len(), 68);
        assert_eq!((mask[0], mask[1], mask[2], mask[67]), ("0", "0", "1", "1"));
        assert_eq!(lines[1], "120 -1");
        // Values may be spread over lines, comments and blank lines skipped.
        let spread = format!("# a comment\n\n{}\n120\n  -1\n", lines[0]);
        let items = read_all(spread.as_bytes()).expect("read");
        assert_eq!(items, [Item::Frame(frame(0, &[(3, 120.0), (68, -1.0)]))]);
    }

    #[test]
    fn bad_lines_are_placed() {
        let e = read_all(b"{\"frame\":0,\"faps\":{}}\n{\"frame\":1,\"faps\":{\"2\":3}}\n")
            .expect_err("FAP 2");
        assert!(e.to_string().starts_with("2:1: "), "{e}");
        let e = read_all(b"{\"frame\":0,\n").expect_err("broken");
        assert!(e.to_string().starts_with("1:"), "{e}");
        let mut bad = vec!["0"; 68];
        bad[5] = "2";
        let e = read_all(format!("{}\n", bad.join(" ")).as_bytes()).expect_err("mask");
        assert!(e.to_string().starts_with("1:11: mask value 6"), "{e}");
        let mut m = vec!["0"; 68];
        m[3] = "1";
        let e = read_all(format!("{}\nx\n", m.join(" ")).as_bytes()).expect_err("value");
        assert!(e.to_string().starts_with("2:1: the value of FAP 4"), "{e}");
        let e = read_all(format!("{}\n", m.join(" ")).as_bytes()).expect_err("short");
        assert!(
            e.to_string().contains("ends before the value of FAP 4"),
            "{e}"
        );
        let e = read_all(b"0 0 1\n").expect_err("short mask");
        assert!(e.to_string().contains("3 of 68"), "{e}");
        let long = vec![b' '; MAX_LINE_BYTES + 10];
        let mut input = b"{\"frame\":0}\n".to_vec();
        input.extend_from_slice(&long);
        let e = read_all(&input).expect_err("long line");
        assert!(e.to_string().contains("longer than"), "{e}");
    }

    #[test]
    fn the_jsonl_frame_rate_is_read_from_the_times() {
        let mut r = LiveReader::new(
            &b"{\"frame\":0,\"t\":0,\"faps\":{}}\n{\"frame\":1,\"t\":0.04,\"faps\":{}}\n"[..],
        );
        assert!(r.next().is_some());
        assert_eq!(r.fps(), None);
        assert!(r.next().is_some());
        assert!((r.fps().expect("fps") - 25.0).abs() < 1e-9);
    }

    fn arb_frames() -> impl Strategy<Value = Vec<Frame>> {
        prop::collection::vec(
            prop::collection::vec((3u8..=68, -100_000i32..100_000, any::<bool>()), 0..12),
            0..8,
        )
        .prop_map(|frames| {
            frames
                .into_iter()
                .enumerate()
                .map(|(n, vals)| {
                    let mut f = Frame::new(n as u32);
                    for (fap, v, half) in vals {
                        let v = v as f32 + if half { 0.5 } else { 0.0 };
                        f.put(FapId::new(fap).expect("fap"), v);
                    }
                    f
                })
                .collect()
        })
    }

    proptest! {
        #[test]
        fn both_forms_round_trip(frames in arb_frames(), xface in any::<bool>()) {
            let format = if xface { LiveFormat::XfaceFrames } else { LiveFormat::Jsonl };
            let mut w = LiveWriter::new(Vec::new(), format, 25.0);
            for f in &frames {
                w.write_frame(f).expect("write");
            }
            let bytes = w.into_inner();
            let back = LiveReader::with_format(&bytes[..], format)
                .collect::<Result<Vec<_>, _>>()
                .expect("read");
            let want: Vec<Item> = frames.into_iter().map(Item::Frame).collect();
            prop_assert_eq!(back, want);
        }
    }
}
