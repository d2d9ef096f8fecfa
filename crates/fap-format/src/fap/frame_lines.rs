//! Frames to `.fap` lines: the part of the [`Writer`](super::Writer) that needs no output,
//! so that frames can be formatted on several threads and written in order.

use std::io::Write;

use super::error::{Error, UsageError};
use super::frame::{Fap1, Fap2, FapMask, Frame};
use super::header::is_forbidden_control;
use super::number;
use super::write_options::{ValueFormat, WriteOptions};
use crate::tables::faps::FapId;

/// Formats frames as the lines of a `.fap` stream with a given [`WriteOptions`] and
/// declared frame count, as [`Writer::write_frame`](super::Writer::write_frame) does:
/// the same checks, the same bytes. Take one from
/// [`Writer::frame_lines`](super::Writer::frame_lines) and give what it makes to
/// [`Writer::write_lines`](super::Writer::write_lines).
#[derive(Clone, Debug)]
pub struct FrameLines {
    opts: WriteOptions,
    declared: u64,
    /// The last mask line made (line end included) and what it says: the low-level mask,
    /// FAP 1 present, FAP 2 present. Streams repeat a few masks, so most mask lines are a
    /// copy of this one.
    last_mask: Option<(FapMask, bool, bool)>,
    mask_line: Vec<u8>,
}

impl FrameLines {
    /// A formatter for a stream written with `opts` that declares `declared` frames.
    pub fn new(opts: WriteOptions, declared: u64) -> FrameLines {
        FrameLines {
            opts,
            declared,
            last_mask: None,
            mask_line: Vec::with_capacity(256),
        }
    }

    /// The options the lines follow.
    pub fn options(&self) -> WriteOptions {
        self.opts
    }

    /// Appends a `#` comment line to `out`.
    ///
    /// # Errors
    /// [`UsageError::CommentLineBreak`] if `text` has a line break or a control character.
    pub fn push_comment(&self, text: &str, out: &mut Vec<u8>) -> Result<(), Error> {
        if text.contains(['\n', '\r']) || text.chars().any(is_forbidden_control) {
            return Err(Error::Usage(UsageError::CommentLineBreak));
        }
        out.push(b'#');
        out.extend_from_slice(text.as_bytes());
        self.end_line(out, false);
        Ok(())
    }

    /// Ends the line at the end of `out` (after removing its last space, for a line of
    /// `trailing` tokens, when the options want none).
    pub(crate) fn end_line(&self, out: &mut Vec<u8>, trailing: bool) {
        if trailing && !self.opts.trailing_space && out.last() == Some(&b' ') {
            out.pop();
        }
        out.extend_from_slice(self.opts.line_ending.bytes());
    }

    #[inline]
    fn push_value(&self, out: &mut Vec<u8>, v: f32) {
        // A small whole number prints as itself in either value format (-0 as 0).
        let small = v as i32;
        if small as f32 == v && small.abs() < 1_000_000 {
            number::push_int_space(out, i64::from(small));
            return;
        }
        // Below 2^24 every integer is an f32, so a whole f32 prints as that integer.
        const EXACT_INT: f32 = 16_777_216.0;
        // Rounded through f64, exactly: every f32 is an f64, every whole result below 2^24
        // is an f32, and from 2^23 on every f32 is whole already.
        let r = number::round_half_away(f64::from(v)) as f32;
        let whole = match self.opts.values {
            ValueFormat::Integer => Some(r),
            ValueFormat::Shortest => (v == r).then_some(v),
        };
        match whole {
            Some(r) if r.abs() < EXACT_INT => number::push_int_space(out, r as i64),
            // Adding 0.0 turns -0 into 0. `{:.0}` prints a whole f32 exactly.
            Some(r) => {
                let _ = write!(out, "{:.0} ", r + 0.0);
            }
            None => {
                let _ = write!(out, "{} ", v);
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

    /// Appends the lines of one frame to `out`: its comments (if enabled), mask line and
    /// value line. On an error `out` is left as it was.
    ///
    /// # Errors
    /// [`Error::Usage`] for a frame number outside the declared range, a value that is not
    /// finite, or FAP 1/2 in a form the dialect cannot write.
    pub fn push_frame(&mut self, frame: &Frame, out: &mut Vec<u8>) -> Result<(), Error> {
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
        if let Some(fap) = frame.first_non_finite() {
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
            let start = out.len();
            for c in &frame.comments {
                if let Err(e) = self.push_comment(c, out) {
                    out.truncate(start);
                    return Err(e);
                }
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
        out.extend_from_slice(&self.mask_line);

        number::push_int_space(out, i64::from(frame.number));
        match viseme {
            Some(Fap1::Viseme(v)) => {
                for f in v.fields() {
                    number::push_int_space(out, i64::from(f));
                }
            }
            Some(Fap1::Single(v)) => self.push_value(out, v),
            None => {}
        }
        match expression {
            Some(Fap2::Expression(e)) => {
                for f in e.fields() {
                    number::push_int_space(out, i64::from(f));
                }
            }
            Some(Fap2::Single(v)) => self.push_value(out, v),
            None => {}
        }
        // Most values are small integers: their forms are gathered in a buffer on the
        // stack, a word each, and appended at once.
        let mut buf = [0u8; 8 * FapId::COUNT];
        let mut len = 0;
        for v in frame.low_level_values() {
            match number::small_value_word(v) {
                Some((word, n)) if len + 8 <= buf.len() => {
                    buf[len..len + 8].copy_from_slice(&word.to_le_bytes());
                    len += n;
                }
                _ => {
                    out.extend_from_slice(&buf[..len]);
                    len = 0;
                    self.push_value(out, v);
                }
            }
        }
        out.extend_from_slice(&buf[..len]);
        self.end_line(out, true);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_that_cannot_be_written_leaves_the_lines_as_they_were() {
        let mut lines = FrameLines::new(WriteOptions::default().comments(true), 10);
        let mut out = b"kept\n".to_vec();
        let mut frame = Frame::new(3);
        frame.set(FapId::OPEN_JAW, f32::NAN).expect("low-level");
        assert!(lines.push_frame(&frame, &mut out).is_err());
        let mut frame = Frame::new(4);
        frame.comments = vec!["fine".into(), "broken\nline".into()];
        assert!(lines.push_frame(&frame, &mut out).is_err());
        assert!(
            lines.push_frame(&Frame::new(10), &mut out).is_err(),
            "out of range"
        );
        assert_eq!(out, b"kept\n");
        frame.comments.clear();
        lines.push_frame(&frame, &mut out).expect("writes");
        assert!(out.starts_with(b"kept\n0 0 0"));
    }
}
