//! The `.fap` writer.

use std::io::Write;

use super::dialect::Dialect;
use super::error::{Error, UsageError};
use super::frame::Frame;
use super::frame_lines::FrameLines;
use super::header::{Header, is_forbidden_control, is_valid_version};
use super::number;
use super::stream::Stream;
use super::write_options::WriteOptions;

/// Writes a FAP stream frame by frame: [`Writer::new`] writes the header, then
/// [`Writer::write_frame`] each frame, then [`Writer::finish`] checks the count and flushes.
///
/// Lines are gathered and handed to the output about 64 KB at a time, so a writer dropped
/// without [`Writer::finish`] may not have written its last frames.
pub struct Writer<W: Write> {
    out: W,
    declared: u64,
    written: u64,
    /// Lines not yet handed to `out`.
    line: Vec<u8>,
    lines: FrameLines,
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
            declared: header.declared_frames,
            written: 0,
            line: Vec::with_capacity(FLUSH_AT + 4096),
            lines: FrameLines::new(opts, header.declared_frames),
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
        w.lines.end_line(&mut w.line, false);
        w.flush_if_full()?;
        Ok(w)
    }

    /// Writes a `#` comment line.
    ///
    /// # Errors
    /// [`UsageError::CommentLineBreak`] if `text` has a line break; I/O errors.
    pub fn comment(&mut self, text: &str) -> Result<(), Error> {
        self.lines.push_comment(text, &mut self.line)?;
        self.flush_if_full()
    }

    /// Hands the lines to the output once there are enough of them.
    fn flush_if_full(&mut self) -> Result<(), Error> {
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

    /// Writes one frame: its comments (if enabled), mask line and value line.
    ///
    /// # Errors
    /// [`Error::Usage`] for a frame number outside the declared range, a value that is not
    /// finite, or FAP 1/2 in a form the dialect cannot write; I/O errors.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), Error> {
        self.lines.push_frame(frame, &mut self.line)?;
        self.written += 1;
        self.flush_if_full()
    }

    /// A formatter that makes the lines this writer would write for each frame, to be
    /// used on another thread and its lines given to [`Writer::write_lines`].
    pub fn frame_lines(&self) -> FrameLines {
        FrameLines::new(self.lines.options(), self.declared)
    }

    /// Writes lines made by a formatter from [`Writer::frame_lines`] that hold `frames`
    /// frames (counted for [`Writer::finish`]). The lines are written as given.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_lines(&mut self, lines: &[u8], frames: u64) -> Result<(), Error> {
        self.written = self.written.saturating_add(frames);
        if self.line.len() + lines.len() < FLUSH_AT {
            self.line.extend_from_slice(lines);
            return Ok(());
        }
        self.flush_lines()?;
        self.out.write_all(lines)?;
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
