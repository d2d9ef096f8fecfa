//! The streaming `.fap` reader.
//!
//! [`Reader`] (this module) reads lines and frames; its parts are split by what they read:
//! `header` (comments and the header line), `mask` and `values` (the two lines of each
//! frame), and `options` ([`ReadOptions`], [`ReadMode`]). [`read`] and [`read_with`] read a
//! whole [`Stream`].

mod header;
mod mask;
mod options;
mod values;

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use super::dialect::Dialect;
use super::error::{Diagnostic, Error, FormatError, LimitError, Severity, Warning};
use super::frame::{FapMask, Frame};
use super::frame_set::FrameSet;
use super::header::Header;
use super::lines::{LineSource, Next};
use super::number::{self, Tokens};
use super::stream::Stream;
use crate::pos::Pos;

pub use options::{ReadMode, ReadOptions};

/// How FAP 1 and FAP 2 are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum HighLevelForm {
    /// 4 and 6 tokens (Xface 1.0).
    Compound,
    /// One token each.
    Single,
}

/// Reads a FAP stream frame by frame, in constant memory.
///
/// [`Reader::new`] reads the leading comments and the header; iterating yields frames.
/// Warnings (and, in [`ReadMode::Lenient`], errors) are collected in [`Reader::diagnostics`].
///
/// The reader needs each mask and each value list on a line of its own, as every known
/// writer produces them. (Xface's own reader ignores line breaks altogether, which is why a
/// short or long value line silently shifts every later frame there; here it is an error.)
pub struct Reader<R> {
    src: LineSource<R>,
    opts: ReadOptions,
    header: Header,
    dialect: Dialect,
    /// Whether the dialect may still change (auto-detection before the first deciding frame).
    detecting: bool,
    high_level: Option<HighLevelForm>,
    diagnostics: Vec<Diagnostic>,
    seen: FrameSet,
    last_number: Option<u32>,
    pending_comments: Vec<String>,
    trailing_comments: Vec<String>,
    /// Reading has ended (input exhausted or an error returned).
    done: bool,
    errors: usize,
    warned_not_binary: bool,
    /// The last mask line in the canonical layout and its mask: consecutive frames usually
    /// repeat it, and a byte comparison is cheaper than decoding.
    last_mask_line: Vec<u8>,
    last_mask: FapMask,
}

impl<R: BufRead> Reader<R> {
    /// Reads the header with the default options (dialect detected, strict).
    ///
    /// # Errors
    /// An I/O error, a malformed header or a header beyond the limits.
    pub fn new(input: R) -> Result<Self, Error> {
        Reader::with_options(input, ReadOptions::default())
    }

    /// Reads the header with these options.
    ///
    /// # Errors
    /// An I/O error, a malformed header or a header beyond the limits. Header errors end
    /// reading in both modes: there is no frame to read without a valid header.
    pub fn with_options(input: R, opts: ReadOptions) -> Result<Self, Error> {
        let mut reader = Reader {
            src: LineSource::new(input, opts.limits.max_line_len),
            opts,
            header: Header::new(String::new(), 25.0, 0),
            dialect: opts.dialect.unwrap_or_default(),
            detecting: opts.dialect.is_none(),
            high_level: opts.dialect.map(|d| {
                if d.compound_high_level() {
                    HighLevelForm::Compound
                } else {
                    HighLevelForm::Single
                }
            }),
            diagnostics: Vec::new(),
            seen: FrameSet::default(),
            last_number: None,
            pending_comments: Vec::new(),
            trailing_comments: Vec::new(),
            done: false,
            errors: 0,
            warned_not_binary: false,
            last_mask_line: Vec::new(),
            last_mask: FapMask::EMPTY,
        };
        reader.read_header()?;
        Ok(reader)
    }

    /// The header.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// The dialect: the one given, or the one detected so far.
    pub fn dialect(&self) -> Dialect {
        self.dialect
    }

    /// Warnings so far, and in lenient mode errors too, in input order.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// Takes the diagnostics collected so far.
    pub fn take_diagnostics(&mut self) -> Vec<Diagnostic> {
        std::mem::take(&mut self.diagnostics)
    }

    /// The number of errors recorded (lenient mode) or returned (strict mode).
    pub fn error_count(&self) -> usize {
        self.errors
    }

    /// `#` lines after the last frame (complete once iteration has ended).
    pub fn trailing_comments(&self) -> &[String] {
        &self.trailing_comments
    }

    /// Gives the underlying reader back.
    pub fn into_inner(self) -> R {
        self.src.into_inner()
    }

    /// Reads the next frame into `frame`, reusing its storage. Returns `Ok(false)` at the end.
    ///
    /// # Errors
    /// In strict mode the first error of any kind; in lenient mode only I/O and limit
    /// errors. After an error every call returns `Ok(false)`.
    pub fn read_frame_into(&mut self, frame: &mut Frame) -> Result<bool, Error> {
        if self.done {
            return Ok(false);
        }
        match self.read_frame_inner(frame) {
            Ok(more) => {
                if !more {
                    self.done = true;
                }
                Ok(more)
            }
            Err(e) => {
                self.done = true;
                if !matches!(e, Error::Io(_)) {
                    self.errors += 1;
                }
                Err(e)
            }
        }
    }

    fn pos_at(&self, byte: usize) -> Pos {
        self.pos_in(self.src.line(), byte)
    }

    fn pos_in(&self, line: &[u8], byte: usize) -> Pos {
        let byte = byte.min(line.len());
        let prefix = &line[..byte];
        let column = if prefix.is_ascii() {
            byte
        } else {
            String::from_utf8_lossy(prefix).chars().count()
        };
        Pos::new(
            self.src.line_number(),
            u32::try_from(column).unwrap_or(u32::MAX).saturating_add(1),
            self.src.offset() + byte as u64,
        )
    }

    fn warn(&mut self, byte: usize, warning: Warning) {
        let pos = self.pos_at(byte);
        self.diagnostics.push(warning.at(pos));
    }

    fn warn_in(&mut self, line: &[u8], byte: usize, warning: Warning) {
        let pos = self.pos_in(line, byte);
        self.diagnostics.push(warning.at(pos));
    }

    /// Records or returns a format error. In lenient mode returns `Ok(())` after recording.
    fn fail(&mut self, byte: usize, kind: FormatError) -> Result<(), Error> {
        let pos = self.pos_at(byte);
        self.fail_at(pos, kind)
    }

    fn fail_in(&mut self, line: &[u8], byte: usize, kind: FormatError) -> Result<(), Error> {
        let pos = self.pos_in(line, byte);
        self.fail_at(pos, kind)
    }

    fn fail_at(&mut self, pos: Pos, kind: FormatError) -> Result<(), Error> {
        let error = Error::Format { pos, kind };
        match self.opts.mode {
            ReadMode::Strict => Err(error),
            ReadMode::Lenient => {
                self.errors += 1;
                self.diagnostics.push(error.to_diagnostic());
                Ok(())
            }
        }
    }

    fn limit(&self, byte: usize, kind: LimitError) -> Error {
        Error::Limit {
            pos: self.pos_at(byte),
            kind,
        }
    }

    fn limit_in(&self, line: &[u8], byte: usize, kind: LimitError) -> Error {
        Error::Limit {
            pos: self.pos_in(line, byte),
            kind,
        }
    }

    /// Reads the next line; `Ok(None)` at the end of input.
    fn next_line(&mut self) -> Result<Option<()>, Error> {
        match self.src.next_line()? {
            Next::Line => Ok(Some(())),
            Next::Eof => Ok(None),
            Next::TooLong => {
                let pos = Pos::new(self.src.line_number(), 1, self.src.offset());
                Err(Error::Limit {
                    pos,
                    kind: LimitError::LineTooLong {
                        max: self.opts.limits.max_line_len,
                    },
                })
            }
        }
    }

    /// What the current line is: blank, a comment, or content.
    fn classify(&self) -> LineKind {
        let line = self.src.line();
        match line.iter().position(|&b| !number::is_space(b)) {
            None => LineKind::Blank,
            Some(i) if line[i] == b'#' => LineKind::Comment { indented: i > 0 },
            Some(_) => LineKind::Content,
        }
    }

    fn read_frame_inner(&mut self, frame: &mut Frame) -> Result<bool, Error> {
        loop {
            // Find the mask line.
            loop {
                if self.next_line()?.is_none() {
                    self.finish_stream();
                    return Ok(false);
                }
                match self.classify() {
                    LineKind::Blank => {}
                    LineKind::Comment { .. } => {
                        if self.xface_family() || self.dialect == Dialect::Greta {
                            self.warn(0, Warning::CommentNotAtTop);
                        }
                        self.push_comment(true)?;
                    }
                    LineKind::Content => break,
                }
            }
            frame.clear();
            let mask_pos = self.pos_at(0);
            let mask_ok = self.parse_mask(frame)?;
            // The value line.
            loop {
                if self.next_line()?.is_none() {
                    if mask_ok.is_some() {
                        self.fail_at(mask_pos, FormatError::MissingValueLine)?;
                    }
                    self.finish_stream();
                    return Ok(false);
                }
                match self.classify() {
                    LineKind::Blank => {}
                    LineKind::Comment { .. } => {
                        self.warn(0, Warning::CommentNotAtTop);
                        self.push_comment(true)?;
                    }
                    LineKind::Content => break,
                }
            }
            let Some(mask) = mask_ok else {
                // A bad mask: the value line that follows cannot be read; skip it.
                self.pending_comments.clear();
                continue;
            };
            if self.parse_values(frame, mask)? {
                frame.comments = std::mem::take(&mut self.pending_comments);
                return Ok(true);
            }
            self.pending_comments.clear();
        }
    }

    fn finish_stream(&mut self) {
        self.trailing_comments = std::mem::take(&mut self.pending_comments);
        let found = self.seen.len();
        if found < self.header.declared_frames && self.errors == 0 {
            let pos = Pos::new(self.src.line_number(), 1, self.src.offset());
            self.diagnostics.push(
                Warning::FewerFrames {
                    declared: self.header.declared_frames,
                    found,
                }
                .at(pos),
            );
        }
    }
}

impl Reader<BufReader<File>> {
    /// Opens a file and reads its header with these options.
    ///
    /// # Errors
    /// As [`Reader::with_options`], plus failing to open the file.
    pub fn open(path: impl AsRef<Path>, opts: ReadOptions) -> Result<Self, Error> {
        let file = File::open(path)?;
        Reader::with_options(BufReader::with_capacity(64 * 1024, file), opts)
    }
}

impl<R: BufRead> Iterator for Reader<R> {
    type Item = Result<Frame, Error>;

    fn next(&mut self) -> Option<Self::Item> {
        let mut frame = Frame::new(0);
        match self.read_frame_into(&mut frame) {
            Ok(true) => Some(Ok(frame)),
            Ok(false) => None,
            Err(e) => Some(Err(e)),
        }
    }
}

enum LineKind {
    Blank,
    Comment { indented: bool },
    Content,
}

fn nth_token_start(line: &[u8], n: usize) -> usize {
    Tokens::new(line).nth(n).map_or(line.len(), |(i, _)| i)
}

/// A token as it can be quoted in a message: at most 40 characters, control characters
/// (a NUL from a binary file, say) written as `\u{0}` rather than passed on raw.
fn lossy(tok: &[u8]) -> String {
    const MAX: usize = 40;
    let text = String::from_utf8_lossy(tok);
    let mut out = String::with_capacity(text.len().min(4 * MAX));
    for (k, c) in text.chars().enumerate() {
        if k == MAX {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.push_str(&format!("\\u{{{:x}}}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    out
}

/// A stream together with what reading it found.
#[derive(Debug)]
pub struct Loaded {
    /// The stream (in lenient mode, without the frames that had errors).
    pub stream: Stream,
    /// The dialect read (given or detected).
    pub dialect: Dialect,
    /// Warnings, and in lenient mode errors, in input order.
    pub diagnostics: Vec<Diagnostic>,
}

impl Loaded {
    /// True if any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics
            .iter()
            .any(|d| d.severity == Severity::Error)
    }
}

/// Reads a whole stream strictly, detecting the dialect.
///
/// # Errors
/// The first error in the input.
pub fn read<R: BufRead>(input: R) -> Result<Stream, Error> {
    read_with(input, ReadOptions::default()).map(|l| l.stream)
}

/// Reads a whole stream with these options.
///
/// # Errors
/// Strict mode: the first error. Lenient mode: I/O and limit errors only; format errors are
/// in [`Loaded::diagnostics`].
pub fn read_with<R: BufRead>(input: R, opts: ReadOptions) -> Result<Loaded, Error> {
    let mut reader = Reader::with_options(input, opts)?;
    let mut frames = Vec::new();
    let mut frame = Frame::new(0);
    while reader.read_frame_into(&mut frame)? {
        frames.push(std::mem::take(&mut frame));
    }
    let diagnostics = reader.take_diagnostics();
    Ok(Loaded {
        stream: Stream {
            header: reader.header.clone(),
            frames,
            trailing_comments: reader.trailing_comments.clone(),
        },
        dialect: reader.dialect,
        diagnostics,
    })
}

impl Stream {
    /// Reads a file strictly, detecting the dialect.
    ///
    /// # Errors
    /// Opening or reading the file, or the first error in it.
    pub fn open(path: impl AsRef<Path>) -> Result<Stream, Error> {
        let file = File::open(path)?;
        read(BufReader::new(file))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_tokens_show_control_characters_escaped() {
        assert_eq!(lossy(b"1\x002"), "1\\u{0}2");
        assert_eq!(lossy(b"abc"), "abc");
        // A long token is cut to its first 40 characters and an ellipsis.
        assert_eq!(lossy(&[b'x'; 50]).chars().count(), 41);
    }
}
