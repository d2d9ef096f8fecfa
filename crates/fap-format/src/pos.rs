//! Positions in a text input.

use std::fmt;

/// A position in a text input: 1-based line and column (in characters), and the 0-based byte
/// offset. `Display` prints `line:column`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Pos {
    /// 1-based line number.
    pub line: u32,
    /// 1-based column, counted in characters.
    pub column: u32,
    /// 0-based byte offset from the start of the input.
    pub offset: u64,
}

impl Pos {
    /// A position from its parts.
    pub const fn new(line: u32, column: u32, offset: u64) -> Pos {
        Pos {
            line,
            column,
            offset,
        }
    }
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}
