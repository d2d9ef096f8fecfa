//! Errors of the text front end and the model.

use std::fmt;

use fap_format::Pos;

/// Malformed input text, markup or pinyin, at a line and column.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct TextError {
    /// Where (1-based line and column, in characters).
    pub pos: Pos,
    /// What was wrong, and what was expected.
    pub message: String,
}

impl TextError {
    /// An error at `pos`.
    pub fn new(pos: Pos, message: impl Into<String>) -> TextError {
        TextError {
            pos,
            message: message.into(),
        }
    }
}

impl fmt::Display for TextError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.pos, self.message)
    }
}

/// Something in the text that was read with a documented fallback.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextWarning {
    /// Where.
    pub pos: Pos,
    /// A short stable code (`latin`, `unknown-char`, `unknown-element`, ...).
    pub code: &'static str,
    /// What happened.
    pub message: String,
}

impl fmt::Display for TextWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.pos, self.message)
    }
}
