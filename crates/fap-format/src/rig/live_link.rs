//! Live Link Face's CSV: a header `Timecode,BlendShapeCount,EyeBlinkLeft,…,TongueOut,
//! HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,
//! RightEyeRoll`, then a row a frame: the timecode `HH:MM:SS:FF.fff` (frames `FF` and their
//! fraction at [`TIMECODE_FPS`] a second, from any time of day), the count 61, the 52
//! weights and the 9 rotations (see [`super::Rotation`]).
//!
//! The writer writes that layout with 6 decimals. The reader takes the columns by name in
//! any order and in either spelling (`JawOpen`, `jawOpen`); a shape or rotation column that
//! is missing reads as 0 and is reported in [`LiveLinkReader::missing`]; an unknown column
//! is an error. Weights outside [0, 1] and rotations outside [-1, 1] are clamped and
//! counted ([`LiveLinkReader::clamped`]); a value that is not a finite number is an error.
//! Rows are read one at a time, each at most [`MAX_ROW_BYTES`]; they must come in time
//! order, less than [`MAX_STEP_S`] apart, and may cross midnight.

use std::io::{self, BufRead, Write};

use super::arkit::{ArkitFrame, ArkitShape};

/// The frame rate of Live Link Face's timecodes.
pub const TIMECODE_FPS: f64 = 60.0;

/// The longest row read, bytes.
pub const MAX_ROW_BYTES: usize = 64 * 1024;

/// The rotation columns, in Live Link Face's order.
pub const ROTATION_COLUMNS: [&str; 9] = [
    "HeadYaw",
    "HeadPitch",
    "HeadRoll",
    "LeftEyeYaw",
    "LeftEyePitch",
    "LeftEyeRoll",
    "RightEyeYaw",
    "RightEyePitch",
    "RightEyeRoll",
];

/// Two rows must be less than this far apart, seconds: timecodes are times of day, and a
/// step back of more than half a day is read as crossing midnight.
pub const MAX_STEP_S: f64 = 12.0 * 3600.0;

/// The value of `BlendShapeCount`: 52 shapes and 9 rotations.
pub const BLEND_SHAPE_COUNT: u32 = 61;

/// True if `bytes` start like a Live Link Face CSV (a `Timecode,` header, after an optional
/// byte-order mark).
pub fn looks_like_live_link(bytes: &[u8]) -> bool {
    let start = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    start.len() >= 9 && start[..9].eq_ignore_ascii_case(b"timecode,")
}

/// Writes Live Link Face CSV, a row at a time.
#[derive(Debug)]
pub struct LiveLinkWriter<W: Write> {
    out: W,
    line: String,
}

impl<W: Write> LiveLinkWriter<W> {
    /// Starts the CSV: writes the header.
    ///
    /// # Errors
    /// I/O errors.
    pub fn new(mut out: W) -> io::Result<LiveLinkWriter<W>> {
        let mut header = String::from("Timecode,BlendShapeCount");
        for s in ArkitShape::ALL {
            header.push(',');
            header.push_str(s.live_link_name());
        }
        for r in ROTATION_COLUMNS {
            header.push(',');
            header.push_str(r);
        }
        header.push('\n');
        out.write_all(header.as_bytes())?;
        Ok(LiveLinkWriter {
            out,
            line: String::new(),
        })
    }

    /// Writes the row of a frame at `t` seconds.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_row(&mut self, t: f64, frame: &ArkitFrame) -> io::Result<()> {
        use std::fmt::Write as _;
        self.line.clear();
        self.line.push_str(&format_timecode(t));
        let _ = write!(self.line, ",{BLEND_SHAPE_COUNT}");
        let rotations = frame
            .head
            .iter()
            .chain(&frame.left_eye)
            .chain(&frame.right_eye);
        for v in frame.weights.iter().chain(rotations) {
            // `+ 0.0` writes -0 as 0.
            let _ = write!(self.line, ",{:.6}", f64::from(*v) + 0.0);
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }

    /// Flushes and gives the output back.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// `t` seconds as `HH:MM:SS:FF.fff` at [`TIMECODE_FPS`] (negative times as 0). A timecode is
/// a time of day: past 24 hours it starts again from 00, and the reader counts the day.
pub fn format_timecode(t: f64) -> String {
    let t = if t.is_finite() && t > 0.0 { t } else { 0.0 };
    // Thousandths of a frame, rounded once so that the parts carry.
    let ticks = (t * TIMECODE_FPS * 1000.0).round() as u64;
    let frames_per_second = TIMECODE_FPS as u64 * 1000;
    let (seconds, sub) = (ticks / frames_per_second, ticks % frames_per_second);
    format!(
        "{:02}:{:02}:{:02}:{:02}.{:03}",
        seconds / 3600 % 24,
        seconds / 60 % 60,
        seconds % 60,
        sub / 1000,
        sub % 1000
    )
}

/// Parses `HH:MM:SS:FF` with an optional fraction of a frame (`.fff`) into seconds of the
/// day; `None` if it is not one. A finer fraction is rounded to thousandths of a frame, the
/// resolution [`format_timecode`] writes, so that rows read as distinct stay distinct when
/// written back.
pub fn parse_timecode(text: &str) -> Option<f64> {
    let mut parts = text.trim().split(':');
    let (h, m, s, f) = (parts.next()?, parts.next()?, parts.next()?, parts.next()?);
    if parts.next().is_some() {
        return None;
    }
    let whole = |p: &str, max: u32| {
        (!p.is_empty() && p.len() <= 2 && p.bytes().all(|b| b.is_ascii_digit()))
            .then(|| p.parse::<u32>().ok())
            .flatten()
            .filter(|v| *v <= max)
    };
    let (h, m, s) = (whole(h, 23)?, whole(m, 59)?, whole(s, 59)?);
    let (ff, frac) = f.split_once('.').unwrap_or((f, ""));
    let ff = whole(ff, TIMECODE_FPS as u32 - 1)?;
    if frac.len() > 9 || !frac.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let frac = if frac.is_empty() {
        0.0
    } else {
        format!("0.{frac}").parse::<f64>().ok()?
    };
    let seconds = f64::from(h * 3600 + m * 60 + s);
    let thousandths = (frac * 1000.0).round();
    Some(seconds + (f64::from(ff) + thousandths / 1000.0) / TIMECODE_FPS)
}

/// A Live Link Face CSV that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum LiveLinkError {
    /// Reading failed.
    #[error("{0}")]
    Io(#[from] io::Error),
    /// The content is wrong at a line and column (1-based).
    #[error("{line}:{column}: {message}")]
    Invalid {
        /// The line.
        line: u64,
        /// The column (a byte offset + 1).
        column: usize,
        /// What is wrong and what was expected.
        message: String,
    },
}

/// A row of a Live Link Face CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveLinkRow {
    /// The row's line.
    pub line: u64,
    /// Its time, seconds after the first row's.
    pub t: f64,
    /// Its weights and rotations.
    pub frame: ArkitFrame,
}

/// What a column holds.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Column {
    Timecode,
    Count,
    Shape(usize),
    Rotation(usize),
}

/// Reads Live Link Face CSV a row at a time.
#[derive(Debug)]
pub struct LiveLinkReader<R: BufRead> {
    input: R,
    columns: Vec<Column>,
    line: u64,
    buf: Vec<u8>,
    first: Option<f64>,
    previous: Option<f64>,
    day_offset: f64,
    clamped: u64,
    missing: Vec<String>,
}

impl<R: BufRead> LiveLinkReader<R> {
    /// Reads and checks the header.
    ///
    /// # Errors
    /// The header is not Live Link Face's: no `Timecode` column first, a column named
    /// twice, or a column that is neither a shape nor a rotation.
    pub fn new(mut input: R) -> Result<LiveLinkReader<R>, LiveLinkError> {
        let mut buf = Vec::new();
        let invalid = |column: usize, message: String| LiveLinkError::Invalid {
            line: 1,
            column,
            message,
        };
        if !read_row(&mut input, &mut buf)? {
            return Err(invalid(
                1,
                "the file is empty; expected a `Timecode,BlendShapeCount,…` header".into(),
            ));
        }
        let text = std::str::from_utf8(&buf)
            .map_err(|e| invalid(e.valid_up_to() + 1, "the header is not UTF-8 text".into()))?;
        let bom = usize::from(text.starts_with('\u{feff}')) * 3;
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut columns = Vec::new();
        let mut seen_shapes = [false; ArkitShape::COUNT];
        let mut seen_rotations = [false; 9];
        let mut offset = bom;
        for (i, raw) in text.split(',').enumerate() {
            let column = offset + 1;
            offset += raw.len() + 1;
            let name = raw.trim();
            let c = if name.eq_ignore_ascii_case("timecode") {
                Column::Timecode
            } else if name.eq_ignore_ascii_case("blendshapecount") {
                Column::Count
            } else if let Some(s) = ArkitShape::from_name(name) {
                Column::Shape(s.index())
            } else if let Some(r) = ROTATION_COLUMNS
                .iter()
                .position(|r| r.eq_ignore_ascii_case(name))
            {
                Column::Rotation(r)
            } else {
                return Err(invalid(
                    column,
                    format!(
                        "unknown column `{}`: expected Timecode, BlendShapeCount, one of ARKit's 52 shapes (JawOpen, MouthSmileLeft, …) or a rotation (HeadYaw, …, RightEyeRoll)",
                        name.escape_debug()
                    ),
                ));
            };
            if i == 0 && c != Column::Timecode {
                return Err(invalid(
                    column,
                    "the first column must be `Timecode`".into(),
                ));
            }
            let twice = match c {
                Column::Timecode => i != 0,
                Column::Count => columns.contains(&Column::Count),
                Column::Shape(s) => std::mem::replace(&mut seen_shapes[s], true),
                Column::Rotation(r) => std::mem::replace(&mut seen_rotations[r], true),
            };
            if twice {
                return Err(invalid(
                    column,
                    format!("the column `{name}` is given twice"),
                ));
            }
            columns.push(c);
        }
        let missing = ArkitShape::ALL
            .iter()
            .filter(|s| !seen_shapes[s.index()])
            .map(|s| s.live_link_name().to_owned())
            .chain(
                ROTATION_COLUMNS
                    .iter()
                    .zip(seen_rotations)
                    .filter(|(_, seen)| !seen)
                    .map(|(r, _)| (*r).to_owned()),
            )
            .collect();
        Ok(LiveLinkReader {
            input,
            columns,
            line: 1,
            buf,
            first: None,
            previous: None,
            day_offset: 0.0,
            clamped: 0,
            missing,
        })
    }

    /// The shape and rotation columns the header lacks (read as 0).
    pub fn missing(&self) -> &[String] {
        &self.missing
    }

    /// How many values were clamped so far.
    pub fn clamped(&self) -> u64 {
        self.clamped
    }

    /// The next row, or `None` at the end. Blank lines are skipped.
    ///
    /// # Errors
    /// A row with the wrong number of fields, a bad timecode or one that does not come after
    /// the row before (a step back across midnight is taken as the next day), a
    /// `BlendShapeCount` that is not a whole number, a value that is not a finite number,
    /// a row longer than [`MAX_ROW_BYTES`], or an I/O error.
    pub fn next_row(&mut self) -> Result<Option<LiveLinkRow>, LiveLinkError> {
        loop {
            self.line += 1;
            if !read_row(&mut self.input, &mut self.buf).map_err(|e| self.at(1, e.to_string()))? {
                return Ok(None);
            }
            if self.buf.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            return self.parse_row().map(Some);
        }
    }

    fn at(&self, column: usize, message: String) -> LiveLinkError {
        LiveLinkError::Invalid {
            line: self.line,
            column,
            message,
        }
    }

    fn parse_row(&mut self) -> Result<LiveLinkRow, LiveLinkError> {
        let buf = std::mem::take(&mut self.buf);
        let result = self.parse_fields(&buf);
        self.buf = buf;
        result
    }

    fn parse_fields(&mut self, buf: &[u8]) -> Result<LiveLinkRow, LiveLinkError> {
        let text = std::str::from_utf8(buf)
            .map_err(|e| self.at(e.valid_up_to() + 1, "the row is not UTF-8 text".into()))?;
        let count = text.split(',').count();
        if count != self.columns.len() {
            return Err(self.at(
                1,
                format!(
                    "the row has {count} fields; the header names {} columns",
                    self.columns.len()
                ),
            ));
        }
        let mut frame = ArkitFrame::default();
        let mut t = None;
        let mut offset = 0;
        for (field, column) in text.split(',').zip(self.columns.clone()) {
            let col = offset + 1;
            offset += field.len() + 1;
            let value = field.trim();
            match column {
                Column::Timecode => {
                    t = Some(parse_timecode(value).ok_or_else(|| {
                        self.at(
                            col,
                            format!(
                                "`{}` is not a timecode HH:MM:SS:FF.fff (frames 00 to 59)",
                                value.escape_debug()
                            ),
                        )
                    })?);
                }
                Column::Count => {
                    if value.parse::<u32>().is_err() {
                        return Err(self.at(
                            col,
                            format!(
                                "BlendShapeCount `{}` is not a whole number",
                                value.escape_debug()
                            ),
                        ));
                    }
                }
                Column::Shape(s) => frame.weights[s] = self.number(value, col, 0.0)?,
                Column::Rotation(r) => {
                    let v = self.number(value, col, -1.0)?;
                    match r / 3 {
                        0 => frame.head[r % 3] = v,
                        1 => frame.left_eye[r % 3] = v,
                        _ => frame.right_eye[r % 3] = v,
                    }
                }
            }
        }
        // The header has a Timecode column, so every row of the right length has one.
        let day_t = t.unwrap_or(0.0);
        let mut absolute = day_t + self.day_offset;
        if let Some(prev) = self.previous {
            if absolute <= prev && prev - absolute > MAX_STEP_S {
                // Across midnight.
                self.day_offset += 86_400.0;
                absolute += 86_400.0;
            }
            if absolute <= prev {
                return Err(self.at(
                    1,
                    format!(
                        "the timecode goes back or stands still ({} after {}); rows must come in time order",
                        format_timecode(day_t),
                        format_timecode(prev % 86_400.0)
                    ),
                ));
            }
            if absolute - prev >= MAX_STEP_S {
                // A step of half a day or more could as well be one back; no capture has one.
                return Err(self.at(
                    1,
                    format!(
                        "the timecode jumps from {} to {}, half a day or more; rows must be less than 12 hours apart",
                        format_timecode(prev % 86_400.0),
                        format_timecode(day_t)
                    ),
                ));
            }
        }
        self.previous = Some(absolute);
        let first = *self.first.get_or_insert(absolute);
        Ok(LiveLinkRow {
            line: self.line,
            t: absolute - first,
            frame,
        })
    }

    /// A value in [`low`, 1], clamped and counted.
    fn number(&mut self, text: &str, column: usize, low: f32) -> Result<f32, LiveLinkError> {
        let v: f32 = text
            .parse()
            .ok()
            .filter(|v: &f32| v.is_finite())
            .ok_or_else(|| {
                self.at(
                    column,
                    format!("`{}` is not a finite number", text.escape_debug()),
                )
            })?;
        let c = v.clamp(low, 1.0);
        if c != v {
            self.clamped += 1;
        }
        Ok(c)
    }
}

/// Reads one line (without its end) into `buf`, at most [`MAX_ROW_BYTES`]; false at the end.
fn read_row<R: BufRead>(input: &mut R, buf: &mut Vec<u8>) -> io::Result<bool> {
    buf.clear();
    let mut any = false;
    loop {
        let chunk = match input.fill_buf() {
            Ok(c) => c,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if chunk.is_empty() {
            break;
        }
        any = true;
        let (take, done) = match memchr::memchr(b'\n', chunk) {
            Some(i) => (i + 1, true),
            None => (chunk.len(), false),
        };
        if buf.len() + take > MAX_ROW_BYTES + 2 {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!("a row is longer than {MAX_ROW_BYTES} bytes"),
            ));
        }
        buf.extend_from_slice(&chunk[..take]);
        input.consume(take);
        if done {
            break;
        }
    }
    while matches!(buf.last(), Some(b'\n' | b'\r')) {
        buf.pop();
    }
    Ok(any)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_finer_fraction_reads_at_the_written_resolution() {
        // Found by the rig_live_link fuzz target: two rows 1e-5 frames apart read as distinct
        // but were written back as the same timecode, which the reader refuses.
        let a = parse_timecode("00:00:00:04.800").expect("a timecode");
        let b = parse_timecode("00:00:00:04.80001").expect("a timecode");
        assert_eq!(a, b);
        assert_eq!(format_timecode(b), "00:00:00:04.800");
        let c = parse_timecode("00:00:00:04.8006").expect("a timecode");
        assert_eq!(format_timecode(c), "00:00:00:04.801");
    }

    #[test]
    fn timecodes_round_trip() {
        assert_eq!(format_timecode(0.0), "00:00:00:00.000");
        assert_eq!(format_timecode(1.0 / 25.0), "00:00:00:02.400");
        assert_eq!(format_timecode(3661.5), "01:01:01:30.000");
        for t in [0.0, 0.04, 12.345, 3599.99, 86_000.0] {
            let back = parse_timecode(&format_timecode(t)).expect("a timecode");
            assert!((back - t).abs() < 1e-4, "{t} -> {back}");
        }
        assert_eq!(parse_timecode("16:41:20:05"), Some(60080.0 + 5.0 / 60.0));
        for bad in [
            "",
            "1:2:3",
            "00:00:00:60.000",
            "24:00:00:00",
            "00:00:00:00.x",
            "0:0:0:0:0",
        ] {
            assert_eq!(parse_timecode(bad), None, "{bad}");
        }
    }

    #[test]
    fn written_rows_read_back_to_six_decimals() {
        let mut frame = ArkitFrame::default();
        frame.set_weight(ArkitShape::JawOpen, 0.123_456_7);
        frame.head = [0.1, -0.2, 0.3];
        frame.right_eye = [0.05, 0.0, 0.0];
        let mut w = LiveLinkWriter::new(Vec::new()).expect("header");
        w.write_row(0.0, &frame).expect("row");
        w.write_row(1.0 / 60.0, &ArkitFrame::default())
            .expect("row");
        let text = w.finish().expect("done");
        let mut r = LiveLinkReader::new(&text[..]).expect("header");
        assert!(r.missing().is_empty());
        let row = r.next_row().expect("row").expect("a row");
        assert_eq!(row.t, 0.0);
        assert!((row.frame.weight(ArkitShape::JawOpen) - 0.123_457).abs() < 1e-6);
        assert_eq!(row.frame.head, [0.1, -0.2, 0.3]);
        let second = r.next_row().expect("row").expect("a row");
        assert!((second.t - 1.0 / 60.0).abs() < 1e-6);
        assert!(r.next_row().expect("end").is_none());
    }

    #[test]
    fn reordered_and_partial_headers_read_by_name() {
        let text = "Timecode,jawOpen,BlendShapeCount,EyeBlinkLeft\n10:00:00:00.000,0.5,61,1.5\n10:00:00:01.000,-0.1,61,0\n";
        let mut r = LiveLinkReader::new(text.as_bytes()).expect("header");
        assert_eq!(r.missing().len(), 52 - 2 + 9);
        let row = r.next_row().expect("row").expect("row");
        assert_eq!(row.frame.weight(ArkitShape::JawOpen), 0.5);
        assert_eq!(row.frame.weight(ArkitShape::EyeBlinkLeft), 1.0);
        r.next_row().expect("row").expect("row");
        assert_eq!(r.clamped(), 2);
    }

    #[test]
    fn a_jump_of_half_a_day_is_refused() {
        // Found by the rig_live_link fuzz target: 01:00 to 21:00 was read as 20 hours on,
        // which, written back as times of day, reads as 4 hours back across midnight.
        let text = "Timecode,JawOpen\n01:00:00:00,0\n21:00:00:00,0\n";
        let mut r = LiveLinkReader::new(text.as_bytes()).expect("header");
        r.next_row().expect("row");
        let e = r.next_row().expect_err("a jump").to_string();
        assert!(
            e.starts_with("3:1: the timecode jumps from 01:00:00:00.000"),
            "{e}"
        );
    }

    #[test]
    fn a_recording_longer_than_a_day_reads_back_in_order() {
        // Found by the rig_live_link fuzz target: the writer gave hour 24, which no
        // timecode has.
        assert_eq!(format_timecode(86_401.0), "00:00:01:00.000");
        let mut w = LiveLinkWriter::new(Vec::new()).expect("header");
        for t in [86_399.9, 86_400.1, 86_400.2] {
            w.write_row(t, &ArkitFrame::default()).expect("row");
        }
        let text = w.finish().expect("done");
        let mut r = LiveLinkReader::new(&text[..]).expect("header");
        let mut times = Vec::new();
        while let Some(row) = r.next_row().expect("rows read back") {
            times.push(row.t);
        }
        assert_eq!(times.len(), 3);
        assert!(
            (times[1] - 0.2).abs() < 1e-3 && (times[2] - 0.3).abs() < 1e-3,
            "{times:?}"
        );
    }

    #[test]
    fn midnight_is_crossed_and_going_back_is_refused() {
        let text = "Timecode,JawOpen\n23:59:59:59.000,0\n00:00:00:00.000,0\n00:00:00:00.000,0\n";
        let mut r = LiveLinkReader::new(text.as_bytes()).expect("header");
        r.next_row().expect("row");
        let second = r.next_row().expect("row").expect("row");
        assert!((second.t - 1.0 / 60.0).abs() < 1e-6);
        let e = r.next_row().expect_err("stands still").to_string();
        assert!(e.starts_with("4:1: the timecode goes back"), "{e}");
    }

    #[test]
    fn bad_input_is_named_by_line_and_column() {
        for (text, want) in [
            ("", "1:1: the file is empty"),
            (
                "JawOpen,Timecode\n",
                "1:1: the first column must be `Timecode`",
            ),
            ("Timecode,JawOpne\n", "1:10: unknown column `JawOpne`"),
            (
                "Timecode,JawOpen,jawopen\n",
                "1:18: the column `jawopen` is given twice",
            ),
            (
                "Timecode,JawOpen\nnoon,0\n",
                "2:1: `noon` is not a timecode",
            ),
            (
                "Timecode,JawOpen\n00:00:00:00,NaN\n",
                "2:13: `NaN` is not a finite number",
            ),
            (
                "Timecode,JawOpen\n00:00:00:00,1,2\n",
                "2:1: the row has 3 fields",
            ),
            (
                "Timecode,BlendShapeCount\n00:00:00:00,x\n",
                "2:13: BlendShapeCount `x`",
            ),
        ] {
            let result = LiveLinkReader::new(text.as_bytes()).and_then(|mut r| {
                while r.next_row()?.is_some() {}
                Ok(())
            });
            let e = result.expect_err(text).to_string();
            assert!(e.starts_with(want), "{e} (wanted {want})");
        }
    }

    #[test]
    fn a_long_row_is_refused_without_holding_it() {
        let mut text = b"Timecode,JawOpen\n".to_vec();
        text.extend(std::iter::repeat_n(b'0', MAX_ROW_BYTES * 2));
        let mut r = LiveLinkReader::new(&text[..]).expect("header");
        let e = r.next_row().expect_err("too long").to_string();
        assert!(e.contains("longer than"), "{e}");
    }
}
