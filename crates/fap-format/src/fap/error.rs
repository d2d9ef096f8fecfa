//! Errors, warnings and diagnostics of the `.fap` reader and writer.

use std::io;

pub use crate::diagnostic::{Diagnostic, Severity};
use crate::pos::Pos;
use crate::tables::faps::FapId;

/// What went wrong reading or writing a FAP stream.
///
/// The variants say who is at fault: the reader below ([`Error::Io`]), the file
/// ([`Error::Format`]), a limit ([`Error::Limit`]) or the caller ([`Error::Usage`]).
/// Messages never name the file; callers add it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or writing the underlying stream failed.
    #[error("{0}")]
    Io(#[from] io::Error),
    /// The input is not a valid FAP stream.
    #[error("{pos}: {kind}")]
    Format {
        /// Where.
        pos: Pos,
        /// What.
        kind: FormatError,
    },
    /// The input exceeds a configured limit.
    #[error("{pos}: {kind}")]
    Limit {
        /// Where.
        pos: Pos,
        /// Which limit.
        kind: LimitError,
    },
    /// The caller asked for something the format cannot express.
    #[error("{0}")]
    Usage(UsageError),
}

impl Error {
    /// The position of the problem in the input, when there is one.
    pub fn pos(&self) -> Option<Pos> {
        match self {
            Error::Format { pos, .. } | Error::Limit { pos, .. } => Some(*pos),
            Error::Io(_) | Error::Usage(_) => None,
        }
    }

    /// A stable identifier for the kind of problem (e.g. `frame-out-of-range`).
    pub fn code(&self) -> &'static str {
        match self {
            Error::Io(_) => "io",
            Error::Format { kind, .. } => kind.code(),
            Error::Limit { kind, .. } => kind.code(),
            Error::Usage(_) => "usage",
        }
    }

    /// The message without the position.
    pub fn message(&self) -> String {
        match self {
            Error::Format { kind, .. } => kind.to_string(),
            Error::Limit { kind, .. } => kind.to_string(),
            other => other.to_string(),
        }
    }

    /// This error as a diagnostic (position 0:0 when it has none).
    pub fn to_diagnostic(&self) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            pos: self.pos().unwrap_or_default(),
            code: self.code(),
            message: self.message(),
        }
    }
}

/// Which FAP 1 / FAP 2 field a token was meant to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum HighLevelField {
    /// `viseme_select1`.
    VisemeSelect1,
    /// `viseme_select2`.
    VisemeSelect2,
    /// `viseme_blend`.
    VisemeBlend,
    /// `viseme_def`.
    VisemeDef,
    /// `expression_select1`.
    ExpressionSelect1,
    /// `expression_intensity1`.
    ExpressionIntensity1,
    /// `expression_select2`.
    ExpressionSelect2,
    /// `expression_intensity2`.
    ExpressionIntensity2,
    /// `init_face`.
    InitFace,
    /// `expression_def`.
    ExpressionDef,
}

impl HighLevelField {
    /// The standard's field name.
    pub const fn name(self) -> &'static str {
        match self {
            HighLevelField::VisemeSelect1 => "viseme_select1",
            HighLevelField::VisemeSelect2 => "viseme_select2",
            HighLevelField::VisemeBlend => "viseme_blend",
            HighLevelField::VisemeDef => "viseme_def",
            HighLevelField::ExpressionSelect1 => "expression_select1",
            HighLevelField::ExpressionIntensity1 => "expression_intensity1",
            HighLevelField::ExpressionSelect2 => "expression_select2",
            HighLevelField::ExpressionIntensity2 => "expression_intensity2",
            HighLevelField::InitFace => "init_face",
            HighLevelField::ExpressionDef => "expression_def",
        }
    }

    /// The largest valid value.
    pub const fn max(self) -> u8 {
        match self {
            HighLevelField::VisemeSelect1 | HighLevelField::VisemeSelect2 => 14,
            HighLevelField::VisemeBlend
            | HighLevelField::ExpressionIntensity1
            | HighLevelField::ExpressionIntensity2 => 63,
            HighLevelField::ExpressionSelect1 | HighLevelField::ExpressionSelect2 => 6,
            HighLevelField::VisemeDef
            | HighLevelField::InitFace
            | HighLevelField::ExpressionDef => 1,
        }
    }
}

/// Why the input is not a valid FAP stream.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FormatError {
    /// There is no header line.
    #[error("the input has no header line; expected `VERSION NAME FPS NFRAMES`")]
    Empty,
    /// The bytes are not text.
    #[error("{0}; a FAP file is ASCII or UTF-8 text (is this a binary file?)")]
    NotText(&'static str),
    /// Lines end with a carriage return alone (classic Mac OS).
    #[error(
        "the lines end with CR alone (classic Mac OS); Xface, Greta and VREng read LF or CR LF line ends: convert them (tr '\\r' '\\n' < old.fap > new.fap)"
    )]
    CrLineEnds,
    /// The header line has too few fields.
    #[error("the header has {found} field(s); expected 4: VERSION NAME FPS NFRAMES")]
    HeaderFields {
        /// How many whitespace-separated fields there are.
        found: usize,
    },
    /// The version is not a number.
    #[error("the version `{0}` is not a number (expected e.g. 2.1)")]
    Version(String),
    /// The frame rate is not a number.
    #[error("the frame rate `{0}` is not a number")]
    Fps(String),
    /// The frame rate is zero, negative or not finite.
    #[error("the frame rate must be a positive number, found `{0}`")]
    FpsNotPositive(String),
    /// The declared frame count is not a whole number.
    #[error("the declared frame count `{0}` is not a whole number")]
    FrameCount(String),
    /// The declared frame count is negative.
    #[error("the declared frame count `{0}` is negative")]
    NegativeFrameCount(String),
    /// The header name has spaces, which the dialect's readers split into fields.
    #[error(
        "the name `{0}` contains spaces; Xface and VREng read it as several header fields (only Greta allows this)"
    )]
    NameHasSpaces(String),
    /// A mask entry is not an integer.
    #[error("mask entry {slot} (FAP {fap}) is `{token}`; expected 0 or 1")]
    MaskToken {
        /// 1-based position in the mask line.
        slot: usize,
        /// The FAP it stands for.
        fap: FapId,
        /// What was found.
        token: String,
    },
    /// The mask line has the wrong number of entries.
    #[error("the mask line has {found} entries; expected {expected}")]
    MaskLength {
        /// Entries found.
        found: usize,
        /// Entries the dialect needs.
        expected: String,
    },
    /// Greta's 69th mask entry is not 0.
    #[error("mask entry 69 (Greta's spare slot) is `{0}`; it stands for no FAP and must be 0")]
    SpareMaskSlot(String),
    /// A mask line ends the file.
    #[error("this mask line ends the file; expected a value line `FRAME VALUE...` after it")]
    MissingValueLine,
    /// The frame number is not an integer.
    #[error("the frame number `{0}` is not a whole number")]
    FrameNumber(String),
    /// The frame number is negative.
    #[error("the frame number {0} is negative")]
    NegativeFrameNumber(String),
    /// The frame number is outside the declared range.
    #[error(
        "frame number {written} is outside 0..{declared} (the header declares {declared} frames){hint}"
    )]
    FrameOutOfRange {
        /// The frame number (saturated at `u64::MAX`).
        number: u64,
        /// The frame number as written.
        written: String,
        /// The declared count.
        declared: u64,
        /// A hint for 1-based files.
        hint: &'static str,
    },
    /// The same frame number appears twice.
    #[error("frame {number} appears again; Xface would merge the two slot by slot")]
    RepeatedFrame {
        /// The frame number.
        number: u32,
    },
    /// The value line does not hold as many values as the mask promises.
    #[error(
        "the value line has {found} value(s) after the frame number; the mask needs {expected}{detail}"
    )]
    ValueCount {
        /// Values the mask needs.
        expected: usize,
        /// Values found.
        found: usize,
        /// What the count would mean in other dialects, if anything.
        detail: String,
    },
    /// A low-level value is not a number.
    #[error("the value of FAP {fap} ({name}) is `{token}`; expected a number", name = fap.name())]
    Value {
        /// The FAP.
        fap: FapId,
        /// What was found.
        token: String,
    },
    /// A value is infinite or NaN, or too large for a 32-bit float.
    #[error("the value of FAP {fap} ({name}) is `{token}`, which is not a finite 32-bit number", name = fap.name())]
    NonFinite {
        /// The FAP.
        fap: FapId,
        /// What was found.
        token: String,
    },
    /// A FAP 1 / FAP 2 field is not an integer in its range.
    #[error("{field} is `{token}`; expected a whole number from 0 to {max}", field = field.name(), max = field.max())]
    HighLevel {
        /// Which field.
        field: HighLevelField,
        /// What was found.
        token: String,
    },
}

impl FormatError {
    /// A stable identifier for this kind of problem.
    pub fn code(&self) -> &'static str {
        match self {
            FormatError::Empty => "empty",
            FormatError::NotText(_) => "not-text",
            FormatError::CrLineEnds => "cr-line-ends",
            FormatError::HeaderFields { .. } => "header-fields",
            FormatError::Version(_) => "bad-version",
            FormatError::Fps(_) => "bad-fps",
            FormatError::FpsNotPositive(_) => "fps-not-positive",
            FormatError::FrameCount(_) => "bad-frame-count",
            FormatError::NegativeFrameCount(_) => "negative-frame-count",
            FormatError::NameHasSpaces(_) => "name-has-spaces",
            FormatError::MaskToken { .. } => "bad-mask-entry",
            FormatError::MaskLength { .. } => "mask-length",
            FormatError::SpareMaskSlot(_) => "spare-mask-slot",
            FormatError::MissingValueLine => "missing-value-line",
            FormatError::FrameNumber(_) => "bad-frame-number",
            FormatError::NegativeFrameNumber(_) => "negative-frame-number",
            FormatError::FrameOutOfRange { .. } => "frame-out-of-range",
            FormatError::RepeatedFrame { .. } => "repeated-frame",
            FormatError::ValueCount { .. } => "value-count",
            FormatError::Value { .. } => "bad-value",
            FormatError::NonFinite { .. } => "non-finite-value",
            FormatError::HighLevel { .. } => "bad-high-level-field",
        }
    }
}

/// Which limit the input exceeds (see [`super::Limits`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LimitError {
    /// A line is longer than `max_line_len`.
    #[error("a line is longer than {max} bytes (limit max_line_len)")]
    LineTooLong {
        /// The limit.
        max: usize,
    },
    /// The header name is longer than `max_name_len`.
    #[error(
        "the name is {len} bytes long; the limit is {max} (Xface overflows its 255-byte buffer)"
    )]
    NameTooLong {
        /// Its length.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// The declared frame count or a frame number exceeds `max_frames`.
    #[error("{what} {value} exceeds the limit of {max} frames")]
    TooManyFrames {
        /// "the declared frame count" or "frame number".
        what: &'static str,
        /// The value.
        value: String,
        /// The limit.
        max: u64,
    },
    /// More consecutive comment lines than `max_comments`.
    #[error("more than {max} comment lines in a row (limit max_comments)")]
    TooManyComments {
        /// The limit.
        max: usize,
    },
}

impl LimitError {
    /// A stable identifier for this limit.
    pub fn code(&self) -> &'static str {
        match self {
            LimitError::LineTooLong { .. } => "line-too-long",
            LimitError::NameTooLong { .. } => "name-too-long",
            LimitError::TooManyFrames { .. } => "too-many-frames",
            LimitError::TooManyComments { .. } => "too-many-comments",
        }
    }
}

/// The caller asked the writer for something the chosen dialect cannot express.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UsageError {
    /// FAP 1/2 is in a form the target dialect cannot write.
    #[error(
        "frame {frame}: FAP {fap} is {form}, which the {dialect} dialect cannot write; drop FAP 1/2 or choose {other}"
    )]
    HighLevelForm {
        /// The frame number.
        frame: u32,
        /// 1 or 2.
        fap: u8,
        /// What the frame holds.
        form: &'static str,
        /// The target dialect.
        dialect: &'static str,
        /// A dialect that can write it.
        other: &'static str,
    },
    /// The header cannot be written as a header line.
    #[error("the header {0}")]
    Header(String),
    /// A value is infinite or NaN.
    #[error("frame {frame}: FAP {fap} is not finite")]
    NonFinite {
        /// The frame number.
        frame: u32,
        /// The FAP.
        fap: FapId,
    },
    /// A frame number is outside the declared range.
    #[error("frame number {frame} is outside 0..{declared} declared in the header")]
    FrameOutOfRange {
        /// The frame number.
        frame: u32,
        /// The declared count.
        declared: u64,
    },
    /// The number of frames written differs from the header's count.
    #[error("the header declares {declared} frames but {written} were written")]
    FrameCount {
        /// Declared.
        declared: u64,
        /// Written.
        written: u64,
    },
    /// A comment contains a line break, which would end the comment line.
    #[error("a comment contains a line break or a control character")]
    CommentLineBreak,
}

/// Something valid that another reader may read differently.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Warning {
    /// A `#` line that Xface 1.0 would reject.
    #[error(
        "comment line after the start of the file; Xface 1.0 only skips `#` lines at the very top and fails to open this file"
    )]
    CommentNotAtTop,
    /// A mask entry other than 0 and 1.
    #[error(
        "mask entry for FAP {fap} is {value}; read as present (Xface treats any non-zero value so), but writers use 0 and 1"
    )]
    MaskNotBinary {
        /// The FAP.
        fap: FapId,
        /// The value found.
        value: i64,
    },
    /// Frames are not in ascending order.
    #[error("frame {number} comes after frame {previous}; frames are out of order")]
    OutOfOrder {
        /// This frame.
        number: u32,
        /// The one before.
        previous: u32,
    },
    /// Fewer frames than declared.
    #[error(
        "the header declares {declared} frames but the file has {found}; Xface plays the missing ones as the neutral face"
    )]
    FewerFrames {
        /// Declared.
        declared: u64,
        /// Found.
        found: u64,
    },
    /// A fractional frame rate.
    #[error("the frame rate {0} is not a whole number; Xface truncates it to {1}")]
    FractionalFps(f64, i64),
    /// A non-integer value in a dialect whose readers take integers only.
    #[error("the value of FAP {fap} is {value}; Greta reads integers only and stops at it")]
    FractionInGreta {
        /// The FAP.
        fap: FapId,
        /// The value.
        value: f32,
    },
    /// A version other than 2.0 and 2.1.
    #[error("version {0} is unusual: VREng reads only 2.0 and 2.1 (Xface does not check)")]
    UnusualVersion(String),
    /// The frames are numbered from 1.
    #[error(
        "frame {0} equals the declared count: the file numbers its frames from 1 (VREng style); Xface writes past its frame table here"
    )]
    OneBasedFrames(u64),
}

impl Warning {
    /// A stable identifier for this kind of warning.
    pub fn code(&self) -> &'static str {
        match self {
            Warning::CommentNotAtTop => "comment-not-at-top",
            Warning::MaskNotBinary { .. } => "mask-not-binary",
            Warning::OutOfOrder { .. } => "out-of-order",
            Warning::FewerFrames { .. } => "fewer-frames",
            Warning::FractionalFps(..) => "fractional-fps",
            Warning::FractionInGreta { .. } => "fraction-in-greta",
            Warning::UnusualVersion(_) => "unusual-version",
            Warning::OneBasedFrames(_) => "one-based-frames",
        }
    }

    /// This warning at `pos` as a diagnostic.
    pub fn at(&self, pos: Pos) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            pos,
            code: self.code(),
            message: self.to_string(),
        }
    }
}
