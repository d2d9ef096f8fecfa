//! How a stream is written: [`WriteOptions`], [`LineEnding`], [`ValueFormat`]. The writer
//! and the frame-line formatter both read them.

use super::dialect::Dialect;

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
