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

/// Byte offset → [`Pos`] for one text: the line starts are found once (`memchr`), then
/// each lookup is a binary search and a count of the characters before the offset on its
/// line. The one index type of the text readers (`.fdp`, VRML, the model file, input
/// decoding).
#[derive(Clone, Debug)]
pub struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    /// The index of `text`.
    pub fn new(text: &str) -> LineIndex {
        let mut starts = vec![0];
        starts.extend(memchr::memchr_iter(b'\n', text.as_bytes()).map(|i| i + 1));
        LineIndex { starts }
    }

    /// The position of byte `offset` of `text` (the text the index was made from; an
    /// offset past its end is its end, and one inside a character counts that character).
    pub fn pos(&self, text: &str, offset: usize) -> Pos {
        let offset = offset.min(text.len());
        let line = self.starts.partition_point(|&s| s <= offset).max(1);
        let start = self.starts[line - 1];
        let column = text
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count())
            + 1;
        Pos::new(
            u32::try_from(line).unwrap_or(u32::MAX),
            u32::try_from(column).unwrap_or(u32::MAX),
            offset as u64,
        )
    }
}

/// The position of byte `offset` of `text`, for a single lookup.
pub fn position_of(text: &str, offset: usize) -> Pos {
    LineIndex::new(text).pos(text, offset)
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
    fn line_index_positions() {
        let text = "ab\n你好\n\nx";
        let index = LineIndex::new(text);
        let at = |o: usize| {
            let p = index.pos(text, o);
            (p.line, p.column)
        };
        assert_eq!(at(0), (1, 1));
        assert_eq!(at(2), (1, 3));
        assert_eq!(at(3), (2, 1));
        assert_eq!(at(6), (2, 2));
        assert_eq!(at(10), (3, 1));
        assert_eq!(at(11), (4, 1));
        assert_eq!(at(99), (4, 2));
        assert_eq!(position_of(text, 6), index.pos(text, 6));
    }

    #[test]
    fn binary_characters_are_found_with_their_place() {
        assert_eq!(find_binary("ab\tc\r\nok"), None);
        let (p, c) = find_binary("ab\n你\u{0}x").expect("a NUL");
        assert_eq!((p.line, p.column, p.offset, c), (2, 2, 6, '\0'));
        assert!(binary_message(c).starts_with("control character U+0000 (NUL)"));
        assert!(find_binary("\u{85}").is_some());
    }
}
