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

/// The first character of `text` that no text format read here allows — a control
/// character other than tab, line feed and carriage return (a NUL from a binary file, say)
/// — with its position, so that a reader can report binary input as binary instead of
/// quoting raw bytes back.
pub fn find_binary(text: &str) -> Option<(Pos, char)> {
    let (mut line, mut column) = (1u32, 1u32);
    for (offset, c) in text.char_indices() {
        if c.is_control() && !matches!(c, '\t' | '\n' | '\r') {
            return Some((Pos::new(line, column, offset as u64), c));
        }
        if c == '\n' {
            line = line.saturating_add(1);
            column = 1;
        } else {
            column = column.saturating_add(1);
        }
    }
    None
}

/// The message for a character [`find_binary`] found.
pub fn binary_message(c: char) -> String {
    let name = match c {
        '\0' => " (NUL)",
        '\u{1b}' => " (ESC)",
        '\u{7f}' => " (DEL)",
        _ => "",
    };
    format!(
        "control character U+{:04X}{name}: this looks like binary data, not text",
        u32::from(c)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_characters_are_found_with_their_place() {
        assert_eq!(find_binary("ab\tc\r\nok"), None);
        let (p, c) = find_binary("ab\n你\u{0}x").expect("a NUL");
        assert_eq!((p.line, p.column, p.offset, c), (2, 2, 6, '\0'));
        assert!(binary_message(c).starts_with("control character U+0000 (NUL)"));
        assert!(find_binary("\u{85}").is_some());
    }
}
