//! The `.fap` writer.

use std::io::Write;

use super::dialect::Dialect;
use super::error::{Error, UsageError};
use super::frame::{Fap1, Fap2, FapMask, Frame};
use super::header::{Header, is_forbidden_control, is_valid_version};
use super::number;
use super::reader::Stream;
use crate::tables::faps::FapId;

/// The line end written after each line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LineEnding {
    /// `\n`. Default.
    #[default]
    Lf,
    /// `\r\n`, as in Xface's Windows-written sample files.
    CrLf,
}

/// How values are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ValueFormat {
    /// Rounded to the nearest integer (halves away from zero). Every known reader loads
    /// integers, and Greta loads nothing else. Default.
    #[default]
    Integer,
    /// The shortest decimal that reads back as the same 32-bit float (`10`, `-154.8`).
    Shortest,
}

/// How to write a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct WriteOptions {
    /// The dialect. Default: [`Dialect::Xface`] (68-entry masks; FAP 1/2 as 4 and 6 tokens).
    pub dialect: Dialect,
    /// Line ends. Default: [`LineEnding::Lf`].
    pub line_ending: LineEnding,
    /// A space after every mask entry and value, as Xface's sample files have. Default: false.
    pub trailing_space: bool,
    /// Value formatting. Default: [`ValueFormat::Integer`].
    pub values: ValueFormat,
    /// Write `#` comment lines kept from the input. Xface 1.0 rejects comments anywhere but
    /// at the top, so frame comments make a file it cannot open. Default: false.
    pub comments: bool,
    /// Leave FAP 1 and FAP 2 out. Greta and VREng cannot read Xface's compound FAP 1/2.
    /// Default: false.
    pub drop_high_level: bool,
}

impl LineEnding {
    /// The bytes written.
    pub fn bytes(self) -> &'static [u8] {
        match self {
            LineEnding::Lf => b"\n",
            LineEnding::CrLf => b"\r\n",
        }
    }
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            dialect: Dialect::Xface,
            line_ending: LineEnding::Lf,
            trailing_space: false,
            values: ValueFormat::Integer,
            comments: false,
            drop_high_level: false,
        }
    }
}

impl WriteOptions {
    /// The defaults: output that Xface, Greta and VREng all load (for streams without FAP
    /// 1/2): 68-entry masks, integers, LF.
    pub fn new() -> WriteOptions {
        WriteOptions::default()
    }

    /// The layout of Xface's own sample files: CRLF, a space after every token, integers.
    /// Reading one of them and writing it with these options reproduces it byte for byte.
    pub fn xface_exact() -> WriteOptions {
        WriteOptions {
            line_ending: LineEnding::CrLf,
            trailing_space: true,
            ..WriteOptions::default()
        }
    }

    /// Sets the dialect.
    pub fn dialect(mut self, dialect: Dialect) -> WriteOptions {
        self.dialect = dialect;
        self
    }

    /// Sets the value format.
    pub fn values(mut self, values: ValueFormat) -> WriteOptions {
        self.values = values;
        self
    }

    /// Sets the line ending.
    pub fn line_ending(mut self, line_ending: LineEnding) -> WriteOptions {
        self.line_ending = line_ending;
        self
    }

    /// Sets whether every token is followed by a space.
    pub fn trailing_space(mut self, on: bool) -> WriteOptions {
        self.trailing_space = on;
        self
    }

    /// Sets whether comments are written.
    pub fn comments(mut self, on: bool) -> WriteOptions {
        self.comments = on;
        self
    }

    /// Sets whether FAP 1/2 are left out.
    pub fn drop_high_level(mut self, on: bool) -> WriteOptions {
        self.drop_high_level = on;
        self
    }
}

/// Writes a FAP stream frame by frame: [`Writer::new`] writes the header, then
/// [`Writer::write_frame`] each frame, then [`Writer::finish`] checks the count and flushes.
///
/// Lines are gathered and handed to the output about 64 KB at a time, so a writer dropped
/// without [`Writer::finish`] may not have written its last frames.
pub struct Writer<W: Write> {
    out: W,
    opts: WriteOptions,
    declared: u64,
    written: u64,
    /// Finished lines not yet handed to `out`, then the line being built.
    line: Vec<u8>,
    /// The last mask line written (line end included) and what it says: the low-level
    /// mask, FAP 1 present, FAP 2 present. Streams repeat a few masks, so most mask lines
    /// are a copy of this one.
    last_mask: Option<(FapMask, bool, bool)>,
    mask_line: Vec<u8>,
}

/// `line` is handed to the output once it holds this many bytes: few, large writes.
const FLUSH_AT: usize = 64 * 1024;

impl<W: Write> Writer<W> {
    /// Writes the header (and its comments, if enabled).
    ///
    /// # Errors
    /// [`Error::Usage`] for a header the format cannot hold (empty name, a name with spaces
    /// outside Greta, a line break, a frame rate that is not positive); I/O errors.
    pub fn new(out: W, header: &Header, opts: WriteOptions) -> Result<Writer<W>, Error> {
        let bad = |what: &str| Err(Error::Usage(UsageError::Header(what.to_owned())));
        let name = &header.name;
        let is_space = number::is_space;
        if name.is_empty()
            || name.bytes().next().is_some_and(is_space)
            || name.bytes().last().is_some_and(is_space)
        {
            return bad("name must not be empty or start or end with white space");
        }
        if name.chars().any(is_forbidden_control) || name.contains(['\n', '\r']) {
            return bad("name must not contain control characters or line breaks");
        }
        let limits = super::limits::Limits::default();
        if header.declared_frames > limits.max_frames {
            return bad(&format!(
                "declares {} frames; readers take at most {}",
                header.declared_frames, limits.max_frames
            ));
        }
        if header.comments.len() > limits.max_comments {
            return bad(&format!(
                "has {} comment lines; readers take at most {} in a row",
                header.comments.len(),
                limits.max_comments
            ));
        }
        let max_name = limits.max_name_len;
        if name.len() > max_name {
            return bad(&format!(
                "name is {} bytes long; readers take at most {max_name} (Xface's buffer holds 255 with its terminator)",
                name.len()
            ));
        }
        if name.bytes().any(is_space) && opts.dialect != Dialect::Greta {
            return bad("name contains spaces, which only the Greta dialect allows");
        }
        if !is_valid_version(&header.version) {
            return bad("version must be a number such as 2.1");
        }
        if !(header.fps.is_finite() && header.fps > 0.0) {
            return bad("frame rate must be a positive number");
        }
        let mut w = Writer {
            out,
            opts,
            declared: header.declared_frames,
            written: 0,
            line: Vec::with_capacity(FLUSH_AT + 4096),
            last_mask: None,
            mask_line: Vec::with_capacity(256),
        };
        if opts.comments {
            for c in &header.comments {
                w.comment(c)?;
            }
        }
        let line = format!(
            "{} {} {} {}",
            header.version, header.name, header.fps, header.declared_frames
        );
        w.line.extend_from_slice(line.as_bytes());
        w.end_line(false)?;
        Ok(w)
    }

    /// Writes a `#` comment line.
    ///
    /// # Errors
    /// [`UsageError::CommentLineBreak`] if `text` has a line break; I/O errors.
    pub fn comment(&mut self, text: &str) -> Result<(), Error> {
        if text.contains(['\n', '\r']) || text.chars().any(is_forbidden_control) {
            return Err(Error::Usage(UsageError::CommentLineBreak));
        }
        self.line.push(b'#');
        self.line.extend_from_slice(text.as_bytes());
        self.end_line(false)
    }

    fn end_line(&mut self, trailing: bool) -> Result<(), Error> {
        if trailing && !self.opts.trailing_space && self.line.last() == Some(&b' ') {
            self.line.pop();
        }
        self.line.extend_from_slice(self.opts.line_ending.bytes());
        if self.line.len() >= FLUSH_AT {
            self.flush_lines()?;
        }
        Ok(())
    }

    /// Hands the finished lines to the output.
    fn flush_lines(&mut self) -> Result<(), Error> {
        self.out.write_all(&self.line)?;
        self.line.clear();
        Ok(())
    }

    fn push_value(&mut self, v: f32) {
        // Below 2^24 every integer is an f32, so a whole f32 prints as that integer.
        const EXACT_INT: f32 = 16_777_216.0;
        let r = round_half_away(v);
        let whole = match self.opts.values {
            ValueFormat::Integer => Some(r),
            ValueFormat::Shortest => (v == r).then_some(v),
        };
        match whole {
            Some(r) if r.abs() < EXACT_INT => number::push_int_space(&mut self.line, r as i64),
            // Adding 0.0 turns -0 into 0. `{:.0}` prints a whole f32 exactly.
            Some(r) => {
                let _ = write!(self.line, "{:.0} ", r + 0.0);
            }
            None => {
                let _ = write!(self.line, "{} ", v);
            }
        }
    }

    /// Renders the mask line of `(low-level mask, FAP 1 present, FAP 2 present)` into
    /// `mask_line`, line end included, and remembers it.
    fn render_mask_line(&mut self, key: (FapMask, bool, bool)) {
        let (low, viseme, expression) = key;
        let m = &mut self.mask_line;
        m.clear();
        let flag = |on: bool| if on { b'1' } else { b'0' };
        m.extend_from_slice(&[flag(viseme), b' ', flag(expression), b' ']);
        for fap in FapId::low_level() {
            m.extend_from_slice(&[flag(low.contains(fap)), b' ']);
        }
        if self.opts.dialect.mask_len() == 69 {
            m.extend_from_slice(b"0 ");
        }
        if !self.opts.trailing_space {
            m.pop();
        }
        m.extend_from_slice(self.opts.line_ending.bytes());
        self.last_mask = Some(key);
    }

    /// Writes one frame: its comments (if enabled), mask line and value line.
    ///
    /// # Errors
    /// [`Error::Usage`] for a frame number outside the declared range, a value that is not
    /// finite, or FAP 1/2 in a form the dialect cannot write; I/O errors.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), Error> {
        let dialect = self.opts.dialect;
        let max = if dialect.allows_one_based_frames() {
            self.declared
        } else {
            self.declared.saturating_sub(1)
        };
        if u64::from(frame.number) > max || self.declared == 0 {
            return Err(Error::Usage(UsageError::FrameOutOfRange {
                frame: frame.number,
                declared: self.declared,
            }));
        }
        if let Some((fap, _)) = frame.low_level().find(|(_, v)| !v.is_finite()) {
            return Err(Error::Usage(UsageError::NonFinite {
                frame: frame.number,
                fap,
            }));
        }
        let (viseme, expression) = if self.opts.drop_high_level {
            (None, None)
        } else {
            (frame.viseme, frame.expression)
        };
        let compound = dialect.compound_high_level();
        let form_error = |fap: u8, form: &'static str| {
            let other = if compound { "xface-old" } else { "xface" };
            Error::Usage(UsageError::HighLevelForm {
                frame: frame.number,
                fap,
                form,
                dialect: dialect.name(),
                other,
            })
        };
        match viseme {
            Some(Fap1::Single(_)) if compound => return Err(form_error(1, "a single number")),
            Some(Fap1::Viseme(_)) if !compound => {
                return Err(form_error(1, "the four viseme fields"));
            }
            Some(Fap1::Single(v)) if !v.is_finite() => {
                return Err(Error::Usage(UsageError::NonFinite {
                    frame: frame.number,
                    fap: FapId::VISEME,
                }));
            }
            _ => {}
        }
        match expression {
            Some(Fap2::Single(_)) if compound => return Err(form_error(2, "a single number")),
            Some(Fap2::Expression(_)) if !compound => {
                return Err(form_error(2, "the six expression fields"));
            }
            Some(Fap2::Single(v)) if !v.is_finite() => {
                return Err(Error::Usage(UsageError::NonFinite {
                    frame: frame.number,
                    fap: FapId::EXPRESSION,
                }));
            }
            _ => {}
        }

        if self.opts.comments {
            let max = super::limits::Limits::default().max_comments;
            if frame.comments.len() > max {
                return Err(Error::Usage(UsageError::Header(format!(
                    "frame {} has {} comment lines; readers take at most {max} in a row",
                    frame.number,
                    frame.comments.len()
                ))));
            }
            for c in &frame.comments {
                self.comment(c)?;
            }
        }
        let key = (
            frame.low_level_mask(),
            viseme.is_some(),
            expression.is_some(),
        );
        if self.last_mask != Some(key) {
            self.render_mask_line(key);
        }
        self.line.extend_from_slice(&self.mask_line);

        number::push_int_space(&mut self.line, i64::from(frame.number));
        match viseme {
            Some(Fap1::Viseme(v)) => {
                for f in v.fields() {
                    number::push_int_space(&mut self.line, i64::from(f));
                }
            }
            Some(Fap1::Single(v)) => self.push_value(v),
            None => {}
        }
        match expression {
            Some(Fap2::Expression(e)) => {
                for f in e.fields() {
                    number::push_int_space(&mut self.line, i64::from(f));
                }
            }
            Some(Fap2::Single(v)) => self.push_value(v),
            None => {}
        }
        for (_, v) in frame.low_level() {
            self.push_value(v);
        }
        self.end_line(true)?;
        self.written += 1;
        Ok(())
    }

    /// Checks that as many frames were written as the header declares, flushes, and gives
    /// the output back.
    ///
    /// # Errors
    /// [`UsageError::FrameCount`] when the count differs; I/O errors.
    pub fn finish(mut self) -> Result<W, Error> {
        if self.written != self.declared {
            return Err(Error::Usage(UsageError::FrameCount {
                declared: self.declared,
                written: self.written,
            }));
        }
        self.flush_lines()?;
        self.out.flush()?;
        Ok(self.out)
    }
}

/// Writes a whole stream (trailing comments too, if enabled).
///
/// # Errors
/// As [`Writer::new`], [`Writer::write_frame`] and [`Writer::finish`].
pub fn write<W: Write>(out: W, stream: &Stream, opts: &WriteOptions) -> Result<W, Error> {
    let mut w = Writer::new(out, &stream.header, *opts)?;
    for frame in &stream.frames {
        w.write_frame(frame)?;
    }
    if opts.comments {
        for c in &stream.trailing_comments {
            w.comment(c)?;
        }
    }
    w.finish()
}

/// `v.round()` for an `f32`, through [`super::number::round_half_away`]: exact, since every
/// `f32` is an `f64` and every whole result below 2^24 is an `f32`.
#[inline]
fn round_half_away(v: f32) -> f32 {
    super::number::round_half_away(f64::from(v)) as f32
}

#[cfg(test)]
mod round_tests {
    use super::round_half_away;

    #[test]
    fn rounds_as_the_library_does() {
        let mut v = -70_000.0f32;
        while v < 70_000.0 {
            for x in [v, v + 0.5, v + 0.499_999_97, v + 0.25, -v - 0.5] {
                assert_eq!(round_half_away(x).to_bits(), x.round().to_bits(), "{x}");
            }
            v += 0.75;
        }
        for x in [
            0.0,
            -0.0,
            -0.4,
            0.49999997,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            1e30,
            -1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ] {
            assert_eq!(round_half_away(x).to_bits(), x.round().to_bits(), "{x}");
        }
        assert!(round_half_away(f32::NAN).is_nan());
    }
}
