//! The streaming `.fap` reader.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use super::dialect::Dialect;
use super::error::{Diagnostic, Error, FormatError, HighLevelField, LimitError, Severity, Warning};
use super::frame::{ExpressionFields, Fap1, Fap2, FapMask, Frame, VisemeFields};
use super::frame_set::FrameSet;
use super::header::Header;
use super::limits::Limits;
use super::lines::{LineSource, Next};
use super::number::{self, BadValue, Int, Tokens};
use crate::pos::Pos;
use crate::tables::faps::FapId;

/// What the reader does with an invalid frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ReadMode {
    /// Stop at the first error: the iterator yields it and then ends. Default.
    #[default]
    Strict,
    /// Record each error as a [`Diagnostic`], skip the frame it is in, and go on; the
    /// iterator yields only I/O and limit errors, which end reading.
    Lenient,
}

/// How to read a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct ReadOptions {
    /// The dialect, or `None` to detect it from the content. Default: `None`.
    ///
    /// Detection: a header name with spaces means Greta; version `2.0` means VREng; a
    /// 69-entry mask means Greta; FAP 1/2 written as one number each means the older
    /// Xface/Crystal form; otherwise Xface 1.0.
    pub dialect: Option<Dialect>,
    /// Strict or lenient. Default: [`ReadMode::Strict`].
    pub mode: ReadMode,
    /// Input limits. Default: [`Limits::default`].
    pub limits: Limits,
}

impl ReadOptions {
    /// The defaults: detect the dialect, strict, default limits.
    pub fn new() -> ReadOptions {
        ReadOptions::default()
    }

    /// Sets the dialect (`None` detects it).
    pub fn dialect(mut self, dialect: Option<Dialect>) -> ReadOptions {
        self.dialect = dialect;
        self
    }

    /// Sets the mode.
    pub fn mode(mut self, mode: ReadMode) -> ReadOptions {
        self.mode = mode;
        self
    }

    /// Sets the limits.
    pub fn limits(mut self, limits: Limits) -> ReadOptions {
        self.limits = limits;
        self
    }
}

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

    fn comment_text(&mut self) -> Result<String, Error> {
        let line = self.src.line();
        let start = line.iter().position(|&b| b == b'#').map_or(0, |i| i + 1);
        if let Some(at) = line.iter().position(|&b| b == 0) {
            return Err(Error::Format {
                pos: self.pos_at(at),
                kind: FormatError::NotText("the input contains NUL bytes"),
            });
        }
        let text = match std::str::from_utf8(&line[start..]) {
            Ok(t) => t.to_owned(),
            Err(e) => {
                let at = start + e.valid_up_to();
                return Err(Error::Format {
                    pos: self.pos_at(at),
                    kind: FormatError::NotText("a comment is not valid UTF-8"),
                });
            }
        };
        Ok(text)
    }

    fn push_comment(&mut self, into_trailing: bool) -> Result<(), Error> {
        let text = self.comment_text()?;
        let list = if into_trailing {
            &mut self.pending_comments
        } else {
            &mut self.header.comments
        };
        if list.len() >= self.opts.limits.max_comments {
            return Err(self.limit(
                0,
                LimitError::TooManyComments {
                    max: self.opts.limits.max_comments,
                },
            ));
        }
        list.push(text);
        Ok(())
    }

    fn read_header(&mut self) -> Result<(), Error> {
        let mut seen_blank = false;
        loop {
            if self.next_line()?.is_none() {
                return Err(Error::Format {
                    pos: Pos::new(self.src.line_number().max(1), 1, self.src.offset()),
                    kind: FormatError::Empty,
                });
            }
            if self.src.line().contains(&0) {
                let at = self.src.line().iter().position(|&b| b == 0).unwrap_or(0);
                return Err(Error::Format {
                    pos: self.pos_at(at),
                    kind: FormatError::NotText("the input contains NUL bytes"),
                });
            }
            match self.classify() {
                LineKind::Blank => seen_blank = true,
                LineKind::Comment { indented } => {
                    if (indented || seen_blank) && self.xface_family() {
                        self.warn(0, Warning::CommentNotAtTop);
                    }
                    self.push_comment(false)?;
                }
                LineKind::Content => break,
            }
        }
        // A CR inside the line, not before its LF: the file's lines end with CR alone.
        let line = self.src.line();
        if let Some(at) = line
            .iter()
            .position(|&b| b == b'\r')
            .filter(|&at| line[at + 1..].iter().any(|&b| b != b'\r'))
        {
            return Err(Error::Format {
                pos: self.pos_at(at),
                kind: FormatError::CrLineEnds,
            });
        }
        self.parse_header_line()
    }

    fn xface_family(&self) -> bool {
        matches!(self.dialect, Dialect::Xface | Dialect::XfaceOld)
    }

    fn parse_header_line(&mut self) -> Result<(), Error> {
        let line = self.src.line();
        let text = match std::str::from_utf8(line) {
            Ok(t) => t,
            Err(e) => {
                let at = e.valid_up_to();
                return Err(Error::Format {
                    pos: self.pos_at(at),
                    kind: FormatError::NotText("the header is not valid UTF-8"),
                });
            }
        };
        let fields: Vec<(usize, &str)> = Tokens::new(line)
            .map(|(i, t)| (i, std::str::from_utf8(t).unwrap_or("")))
            .collect();
        let header_err = |this: &Self, at: usize, kind| Error::Format {
            pos: this.pos_at(at),
            kind,
        };
        if fields.len() < 4 {
            return Err(header_err(
                self,
                0,
                FormatError::HeaderFields {
                    found: fields.len(),
                },
            ));
        }
        let (v_at, version) = fields[0];
        let (fps_at, fps_text) = fields[fields.len() - 2];
        let (n_at, count_text) = fields[fields.len() - 1];
        let name_start = fields[1].0;
        let (last_at, last_tok) = fields[fields.len() - 3];
        let name = text[name_start..last_at + last_tok.len()].to_owned();
        let fps_text = fps_text.to_owned();
        let count_text = count_text.to_owned();
        let version = version.to_owned();

        if !super::header::is_valid_version(&version) {
            return Err(header_err(self, v_at, FormatError::Version(version)));
        }
        if name.len() > self.opts.limits.max_name_len {
            return Err(self.limit(
                name_start,
                LimitError::NameTooLong {
                    len: name.len(),
                    max: self.opts.limits.max_name_len,
                },
            ));
        }
        if name.bytes().any(number::is_space) {
            if self.detecting {
                self.dialect = Dialect::Greta;
                self.high_level = Some(HighLevelForm::Single);
            } else if self.dialect != Dialect::Greta {
                return Err(header_err(
                    self,
                    name_start,
                    FormatError::NameHasSpaces(name),
                ));
            }
        }
        if self.detecting && version == "2.0" && self.dialect == Dialect::Xface {
            self.dialect = Dialect::Vreng;
            self.high_level = Some(HighLevelForm::Single);
        }
        let fps = match fps_text.parse::<f64>() {
            Ok(v)
                if fps_text.bytes().any(|b| b.is_ascii_digit())
                    && !fps_text
                        .bytes()
                        .any(|b| b.is_ascii_alphabetic() && b != b'e' && b != b'E') =>
            {
                v
            }
            _ => return Err(header_err(self, fps_at, FormatError::Fps(fps_text))),
        };
        if !(fps.is_finite() && fps > 0.0) {
            return Err(header_err(
                self,
                fps_at,
                FormatError::FpsNotPositive(fps_text),
            ));
        }
        let declared = match number::parse_int(count_text.as_bytes()) {
            Int::Value(v) if v < 0 => {
                return Err(header_err(
                    self,
                    n_at,
                    FormatError::NegativeFrameCount(count_text),
                ));
            }
            Int::Value(v) => v.unsigned_abs(),
            Int::Overflow { negative: true } => {
                return Err(header_err(
                    self,
                    n_at,
                    FormatError::NegativeFrameCount(count_text),
                ));
            }
            Int::Overflow { negative: false } => u64::MAX,
            Int::NotAnInteger => {
                return Err(header_err(self, n_at, FormatError::FrameCount(count_text)));
            }
        };
        if declared > self.opts.limits.max_frames {
            return Err(self.limit(
                n_at,
                LimitError::TooManyFrames {
                    what: "the declared frame count",
                    value: count_text,
                    max: self.opts.limits.max_frames,
                },
            ));
        }
        if fps.fract() != 0.0 && self.xface_family() {
            self.warn(fps_at, Warning::FractionalFps(fps, fps.trunc() as i64));
        }
        if version != "2.0" && version != "2.1" {
            self.warn(v_at, Warning::UnusualVersion(version.clone()));
        }
        self.header.version = version;
        self.header.name = name;
        self.header.fps = fps;
        self.header.declared_frames = declared;
        Ok(())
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

    /// Parses the current line as a mask. `Ok(None)` when it is invalid (lenient mode).
    fn parse_mask(&mut self, frame: &mut Frame) -> Result<Option<FapMask>, Error> {
        frame.viseme = None;
        frame.expression = None;
        // Fast paths: the same line as the last canonical mask, or the canonical layout
        // every known writer produces.
        let line = self.src.line();
        if !self.last_mask_line.is_empty() && line == &self.last_mask_line[..] {
            return Ok(Some(self.last_mask));
        }
        let n = self.dialect.mask_len();
        if let Some(bits) = number::canonical_mask(line, n)
            && bits >> FapId::COUNT == 0
        {
            let mask = FapMask::from_bits(bits);
            self.last_mask_line.clear();
            self.last_mask_line.extend_from_slice(line);
            self.last_mask = mask;
            return Ok(Some(mask));
        }
        let line = self.src.line();
        let mut mask = FapMask::EMPTY;
        let mut count = 0usize;
        let mut bad: Option<(usize, FormatError)> = None;
        let mut not_binary: Option<(usize, FapId, i64)> = None;
        let mut spare: Option<(usize, String)> = None;
        for (at, tok) in Tokens::new(line) {
            count += 1;
            // Fast path: "0" and "1".
            let value = match tok {
                b"0" => 0,
                b"1" => 1,
                _ => match number::parse_int(tok) {
                    Int::Value(v) => v,
                    _ => {
                        if bad.is_none() {
                            let fap = FapId::new(u8::try_from(count).unwrap_or(u8::MAX))
                                .unwrap_or(FapId::from_index(FapId::COUNT - 1));
                            bad = Some((
                                at,
                                FormatError::MaskToken {
                                    slot: count,
                                    fap,
                                    token: lossy(tok),
                                },
                            ));
                        }
                        continue;
                    }
                },
            };
            if count > FapId::COUNT {
                if count == 69 && value != 0 {
                    spare = Some((at, lossy(tok)));
                }
                continue;
            }
            if value != 0 {
                let fap = FapId::from_index(count - 1);
                mask.insert(fap);
                if value != 1 && not_binary.is_none() {
                    not_binary = Some((at, fap, value));
                }
            }
        }
        if let Some((at, kind)) = bad {
            self.fail(at, kind)?;
            return Ok(None);
        }
        let expected = self.dialect.mask_len();
        if count != expected {
            if self.detecting && count == 69 && self.seen.len() == 0 {
                self.last_mask_line.clear();
                self.dialect = Dialect::Greta;
                self.high_level = Some(HighLevelForm::Single);
            } else {
                let expected = if self.detecting && self.seen.len() == 0 {
                    "68 (69 in Greta files)".to_owned()
                } else {
                    format!("{expected} ({} dialect)", self.dialect)
                };
                self.fail(
                    0,
                    FormatError::MaskLength {
                        found: count,
                        expected,
                    },
                )?;
                return Ok(None);
            }
        }
        if let Some((at, token)) = spare {
            self.fail(at, FormatError::SpareMaskSlot(token))?;
            return Ok(None);
        }
        if let Some((at, fap, value)) = not_binary
            && !self.warned_not_binary
        {
            self.warned_not_binary = true;
            self.warn(at, Warning::MaskNotBinary { fap, value });
        }
        Ok(Some(mask))
    }

    /// Parses the current line as the value line for `mask`. `Ok(false)` when it is invalid
    /// (lenient mode).
    fn parse_values(&mut self, frame: &mut Frame, mask: FapMask) -> Result<bool, Error> {
        let line = self.src.take_line();
        let result = self.parse_values_in(&line, frame, mask);
        self.src.restore_line(line);
        result
    }

    fn parse_values_in(
        &mut self,
        line: &[u8],
        frame: &mut Frame,
        mask: FapMask,
    ) -> Result<bool, Error> {
        let has_v = mask.contains(FapId::VISEME);
        let has_e = mask.contains(FapId::EXPRESSION);
        // Fast path: a line of plain integers for a mask without FAP 1/2, in range. Anything
        // else (including every error) goes through the general path below.
        if !(has_v || has_e) {
            let mut ints = [0i32; FapId::COUNT + 2];
            if let Some(count) = number::plain_integers(line, &mut ints)
                && count == mask.len() + 1
                && let Ok(number) = u32::try_from(ints[0])
            {
                let declared = self.header.declared_frames;
                let one_based_ok =
                    self.dialect.allows_one_based_frames() && u64::from(number) == declared;
                if u64::from(number) < declared || one_based_ok {
                    frame.set_all(mask, &ints[1..count]);
                    return self.accept_frame(line, frame, number, one_based_ok);
                }
            }
        }
        let found = number::count_tokens(line).saturating_sub(1);
        let low = mask.len() - usize::from(has_v) - usize::from(has_e);
        let compound = low + if has_v { 4 } else { 0 } + if has_e { 6 } else { 0 };
        let single = low + usize::from(has_v) + usize::from(has_e);
        let form = match self.high_level {
            _ if !(has_v || has_e) => HighLevelForm::Single,
            Some(form) if !self.detecting => form,
            _ => {
                // Decide from this line (auto-detection; single and compound differ here).
                if found == compound {
                    HighLevelForm::Compound
                } else if found == single {
                    HighLevelForm::Single
                } else {
                    self.high_level.unwrap_or(HighLevelForm::Compound)
                }
            }
        };
        let expected = if form == HighLevelForm::Compound {
            compound
        } else {
            single
        };
        if found != expected {
            let detail = if (has_v || has_e) && found == single && form == HighLevelForm::Compound {
                " (it fits FAP 1/2 written as one number each: try --dialect xface-old)".to_owned()
            } else if (has_v || has_e) && found == compound && form == HighLevelForm::Single {
                " (it fits FAP 1/2 written as 4 and 6 numbers: try --dialect xface)".to_owned()
            } else if found < expected {
                " (a short line: Xface would take the missing values from the next line)".to_owned()
            } else {
                " (a long line: Xface would read the extra values as the next mask)".to_owned()
            };
            let at = if found > expected {
                nth_token_start(line, expected + 1)
            } else {
                line.len()
            };
            self.fail_in(
                line,
                at,
                FormatError::ValueCount {
                    expected,
                    found,
                    detail,
                },
            )?;
            return Ok(false);
        }
        if (has_v || has_e) && self.detecting {
            // The first frame with FAP 1/2 settles the dialect.
            if form == HighLevelForm::Single && self.dialect == Dialect::Xface {
                self.dialect = Dialect::XfaceOld;
            }
            self.high_level = Some(form);
            self.detecting = false;
        }

        let line_len = line.len();
        let mut toks = Tokens::new(line);
        let (num_at, num_tok) = toks.next().unwrap_or((line_len, b""));
        let number = match number::parse_int(num_tok) {
            Int::Value(v) if v < 0 => {
                let kind = FormatError::NegativeFrameNumber(lossy(num_tok));
                self.fail_in(line, num_at, kind)?;
                return Ok(false);
            }
            Int::Value(v) => v.unsigned_abs(),
            Int::Overflow { negative: false } => u64::MAX,
            Int::Overflow { negative: true } => {
                let kind = FormatError::NegativeFrameNumber(lossy(num_tok));
                self.fail_in(line, num_at, kind)?;
                return Ok(false);
            }
            Int::NotAnInteger => {
                let kind = FormatError::FrameNumber(lossy(num_tok));
                self.fail_in(line, num_at, kind)?;
                return Ok(false);
            }
        };
        let declared = self.header.declared_frames;
        let one_based_ok = self.dialect.allows_one_based_frames() && number == declared;
        if number >= declared && !one_based_ok {
            let hint = if number == declared && number > 0 {
                "; VREng numbers frames from 1: try --dialect vreng"
            } else {
                ""
            };
            self.fail_in(
                line,
                num_at,
                FormatError::FrameOutOfRange {
                    number,
                    written: lossy(num_tok),
                    declared,
                    hint,
                },
            )?;
            return Ok(false);
        }
        // number <= declared <= max_frames; with limits above u32::MAX it may still not fit.
        let Ok(number) = u32::try_from(number) else {
            return Err(self.limit_in(
                line,
                num_at,
                LimitError::TooManyFrames {
                    what: "frame number",
                    value: lossy(num_tok),
                    max: u64::from(u32::MAX),
                },
            ));
        };

        let mut values_ok = true;
        for fap in mask.iter() {
            match fap.number() {
                1 => match form {
                    HighLevelForm::Compound => {
                        let s1 = self.field(line, &mut toks, HighLevelField::VisemeSelect1)?;
                        let s2 = self.field(line, &mut toks, HighLevelField::VisemeSelect2)?;
                        let blend = self.field(line, &mut toks, HighLevelField::VisemeBlend)?;
                        let def = self.field(line, &mut toks, HighLevelField::VisemeDef)?;
                        match (s1, s2, blend, def) {
                            (Some(select1), Some(select2), Some(blend), Some(def)) => {
                                frame.viseme = Some(Fap1::Viseme(VisemeFields::from_fields([
                                    select1, select2, blend, def,
                                ])));
                            }
                            _ => values_ok = false,
                        }
                    }
                    HighLevelForm::Single => match self.value(line, &mut toks, fap)? {
                        Some(v) => frame.viseme = Some(Fap1::Single(v)),
                        None => values_ok = false,
                    },
                },
                2 => match form {
                    HighLevelForm::Compound => {
                        let mut f = [0u8; 6];
                        let fields = [
                            HighLevelField::ExpressionSelect1,
                            HighLevelField::ExpressionIntensity1,
                            HighLevelField::ExpressionSelect2,
                            HighLevelField::ExpressionIntensity2,
                            HighLevelField::InitFace,
                            HighLevelField::ExpressionDef,
                        ];
                        let mut all = true;
                        for (slot, field) in f.iter_mut().zip(fields) {
                            match self.field(line, &mut toks, field)? {
                                Some(v) => *slot = v,
                                None => all = false,
                            }
                        }
                        if all {
                            frame.expression =
                                Some(Fap2::Expression(ExpressionFields::from_fields(f)));
                        } else {
                            values_ok = false;
                        }
                    }
                    HighLevelForm::Single => match self.value(line, &mut toks, fap)? {
                        Some(v) => frame.expression = Some(Fap2::Single(v)),
                        None => values_ok = false,
                    },
                },
                _ => match self.value(line, &mut toks, fap)? {
                    Some(v) => frame.put(fap, v),
                    None => values_ok = false,
                },
            }
        }
        if !values_ok {
            return Ok(false);
        }

        self.accept_frame(line, frame, number, one_based_ok)
    }

    /// The checks that involve earlier frames, then the frame is read.
    fn accept_frame(
        &mut self,
        line: &[u8],
        frame: &mut Frame,
        number: u32,
        one_based_ok: bool,
    ) -> Result<bool, Error> {
        let num_at = || nth_token_start(line, 0);
        if !self.seen.insert(number) {
            self.fail_in(line, num_at(), FormatError::RepeatedFrame { number })?;
            return Ok(false);
        }
        if let Some(prev) = self.last_number
            && number < prev
        {
            self.warn_in(
                line,
                num_at(),
                Warning::OutOfOrder {
                    number,
                    previous: prev,
                },
            );
        }
        if one_based_ok && self.dialect != Dialect::Vreng {
            self.warn_in(line, num_at(), Warning::OneBasedFrames(u64::from(number)));
        }
        self.last_number = Some(number);
        frame.number = number;
        Ok(true)
    }

    /// Reads one low-level (or single-token FAP 1/2) value. `Ok(None)` if invalid (lenient).
    fn value<'a>(
        &mut self,
        line: &[u8],
        toks: &mut impl Iterator<Item = (usize, &'a [u8])>,
        fap: FapId,
    ) -> Result<Option<f32>, Error> {
        let Some((at, tok)) = toks.next() else {
            return Ok(None);
        };
        match number::parse_value(tok) {
            Ok(v) => {
                if self.dialect == Dialect::Greta && v.fract() != 0.0 {
                    self.warn_in(line, at, Warning::FractionInGreta { fap, value: v });
                }
                Ok(Some(v))
            }
            Err(BadValue::NotNumber) => {
                self.fail_in(
                    line,
                    at,
                    FormatError::Value {
                        fap,
                        token: lossy(tok),
                    },
                )?;
                Ok(None)
            }
            Err(BadValue::NonFinite) => {
                self.fail_in(
                    line,
                    at,
                    FormatError::NonFinite {
                        fap,
                        token: lossy(tok),
                    },
                )?;
                Ok(None)
            }
        }
    }

    /// Reads one FAP 1/2 field. `Ok(None)` if invalid (lenient).
    fn field<'a>(
        &mut self,
        line: &[u8],
        toks: &mut impl Iterator<Item = (usize, &'a [u8])>,
        field: HighLevelField,
    ) -> Result<Option<u8>, Error> {
        let Some((at, tok)) = toks.next() else {
            return Ok(None);
        };
        match number::parse_int(tok) {
            Int::Value(v) if (0..=i64::from(field.max())).contains(&v) => Ok(u8::try_from(v).ok()),
            _ => {
                self.fail_in(
                    line,
                    at,
                    FormatError::HighLevel {
                        field,
                        token: lossy(tok),
                    },
                )?;
                Ok(None)
            }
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

/// A whole stream, read into memory.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Stream {
    /// The header.
    pub header: Header,
    /// The frames in file order.
    pub frames: Vec<Frame>,
    /// `#` lines after the last frame, without the `#`.
    pub trailing_comments: Vec<String>,
}

impl Default for Header {
    fn default() -> Self {
        Header::new("stream", 25.0, 0)
    }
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

    /// The duration in seconds: frame count / fps.
    pub fn duration_s(&self) -> f64 {
        self.frames.len() as f64 / self.header.fps
    }

    /// True when every low-level value is a whole number.
    pub fn is_integral(&self) -> bool {
        self.frames.iter().all(Frame::is_integral)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_tokens_show_control_characters_escaped() {
        assert_eq!(lossy(b"1\x002"), "1\\u{0}2");
        assert_eq!(lossy(b"abc"), "abc");
        assert_eq!(lossy(&[b'x'; 50]).chars().count(), 41);
    }
}
