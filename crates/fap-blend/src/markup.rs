//! A small, strict tokenizer for the SSML the generator reads.
//!
//! It accepts well-formed XML elements, comments, processing instructions, a DOCTYPE line
//! and the five predefined entities plus character references, and one thing XML does not:
//! the paper's literal `<expression="joy">`, a tag whose name is followed directly by
//! `=value` (reported as the attribute [`BARE_VALUE`]). Everything else that looks like
//! markup but is not (an unclosed tag, a bad attribute, an unknown entity) is an error with
//! its line and column: the tokenizer never guesses and never drops text silently.

use std::borrow::Cow;

use fap_format::Pos;

use crate::error::TextError;

/// The attribute name under which `<expression="joy">` reports its value.
pub const BARE_VALUE: &str = "";

/// Longest element or attribute name accepted, in bytes.
pub const MAX_NAME_LEN: usize = 64;

/// One token of the input.
#[derive(Clone, Debug, PartialEq)]
pub enum Token<'a> {
    /// `<name attr="v">` or, with `empty`, `<name/>`.
    Start {
        /// Element name.
        name: &'a str,
        /// Attributes in order, values with references resolved.
        attrs: Vec<(&'a str, String)>,
        /// `<name/>`.
        empty: bool,
        /// Where the `<` is.
        pos: Pos,
    },
    /// `</name>`.
    End {
        /// Element name.
        name: &'a str,
        /// Where the `<` is.
        pos: Pos,
    },
    /// Character data, references resolved.
    Text {
        /// The text.
        text: Cow<'a, str>,
        /// Where it starts.
        pos: Pos,
    },
}

/// The position after `c`, which is at `pos`.
pub fn step(mut pos: Pos, c: char) -> Pos {
    pos.offset += c.len_utf8() as u64;
    if c == '\n' {
        pos.line += 1;
        pos.column = 1;
    } else {
        pos.column += 1;
    }
    pos
}

/// The position after `text`, which starts at `pos`.
pub fn advance(pos: Pos, text: &str) -> Pos {
    text.chars().fold(pos, step)
}

/// The tokenizer: an iterator of tokens or one error (after which it stops).
pub struct Tokenizer<'a> {
    src: &'a str,
    at: Pos,
    failed: bool,
}

impl<'a> Tokenizer<'a> {
    /// A tokenizer over `src`.
    pub fn new(src: &'a str) -> Tokenizer<'a> {
        Tokenizer {
            src,
            at: Pos::new(1, 1, 0),
            failed: false,
        }
    }

    fn offset(&self) -> usize {
        self.at.offset as usize
    }

    fn pos(&self) -> Pos {
        self.at
    }

    fn rest(&self) -> &'a str {
        &self.src[self.offset()..]
    }

    /// Moves over `n` bytes (a char boundary), counting lines and columns.
    fn advance(&mut self, n: usize) {
        let start = self.offset();
        self.at = advance(self.at, &self.src[start..start + n]);
    }

    fn error(&mut self, pos: Pos, message: impl Into<String>) -> TextError {
        self.failed = true;
        TextError::new(pos, message)
    }

    fn skip_space(&mut self) {
        let n = self.rest().len() - self.rest().trim_start().len();
        self.advance(n);
    }

    fn name(&mut self) -> Result<&'a str, TextError> {
        let rest = self.rest();
        let len = rest
            .char_indices()
            .find(|&(i, c)| {
                !(c.is_alphanumeric() || c == '_' || c == ':' || (i > 0 && (c == '-' || c == '.')))
            })
            .map_or(rest.len(), |(i, _)| i);
        let pos = self.pos();
        if len == 0 {
            let found = describe(rest);
            return Err(self.error(pos, format!("expected a name, found {found}")));
        }
        if len > MAX_NAME_LEN {
            return Err(self.error(
                pos,
                format!("a name longer than {MAX_NAME_LEN} bytes is not accepted"),
            ));
        }
        self.advance(len);
        Ok(&rest[..len])
    }

    fn quoted(&mut self) -> Result<String, TextError> {
        let pos = self.pos();
        let quote = match self.rest().chars().next() {
            Some(q @ ('"' | '\'')) => q,
            _ => {
                let found = describe(self.rest());
                return Err(self.error(
                    pos,
                    format!("expected a quoted attribute value, found {found}"),
                ));
            }
        };
        self.advance(1);
        let body_pos = self.pos();
        let Some(end) = self.rest().find(quote) else {
            return Err(self.error(pos, "this attribute value is never closed"));
        };
        let raw = &self.rest()[..end];
        if raw.contains('<') {
            return Err(self.error(
                pos,
                "this attribute value is never closed (a `<` comes before its quote)",
            ));
        }
        let value = resolve(raw, body_pos).inspect_err(|_| self.failed = true)?;
        self.advance(end + 1);
        Ok(value.into_owned())
    }

    fn tag(&mut self) -> Result<Option<Token<'a>>, TextError> {
        let start = self.pos();
        let rest = self.rest();
        if rest.starts_with("<!--") {
            let Some(end) = rest.find("-->") else {
                return Err(self.error(start, "this comment is never closed (expected `-->`)"));
            };
            self.advance(end + 3);
            return Ok(None);
        }
        if rest.starts_with("<?") {
            let Some(end) = rest.find("?>") else {
                return Err(self.error(start, "this processing instruction is never closed"));
            };
            self.advance(end + 2);
            return Ok(None);
        }
        if rest.starts_with("<!DOCTYPE") || rest.starts_with("<!doctype") {
            if rest[..rest.find('>').unwrap_or(rest.len())].contains('[') {
                return Err(self.error(
                    start,
                    "a DOCTYPE with an internal subset is not accepted (entities are not expanded)",
                ));
            }
            let Some(end) = rest.find('>') else {
                return Err(self.error(start, "this DOCTYPE is never closed"));
            };
            self.advance(end + 1);
            return Ok(None);
        }
        if rest.starts_with("<![CDATA[") {
            let Some(end) = rest.find("]]>") else {
                return Err(self.error(start, "this CDATA section is never closed"));
            };
            let text = &rest[9..end];
            self.advance(end + 3);
            return Ok(Some(Token::Text {
                text: Cow::Borrowed(text),
                pos: start,
            }));
        }
        self.advance(1);
        if self.rest().starts_with('/') {
            self.advance(1);
            let name = self.name()?;
            self.skip_space();
            let pos = self.pos();
            if !self.rest().starts_with('>') {
                let found = describe(self.rest());
                return Err(self.error(
                    pos,
                    format!("expected `>` to end `</{name}`, found {found}"),
                ));
            }
            self.advance(1);
            return Ok(Some(Token::End { name, pos: start }));
        }
        let name = self.name()?;
        let mut attrs: Vec<(&'a str, String)> = Vec::new();
        if self.rest().starts_with('=') {
            // The paper's literal `<expression="joy">`.
            self.advance(1);
            attrs.push((BARE_VALUE, self.quoted()?));
        }
        loop {
            let before = self.offset();
            self.skip_space();
            let pos = self.pos();
            let rest = self.rest();
            if rest.starts_with("/>") {
                self.advance(2);
                return Ok(Some(Token::Start {
                    name,
                    attrs,
                    empty: true,
                    pos: start,
                }));
            }
            if rest.starts_with('>') {
                self.advance(1);
                return Ok(Some(Token::Start {
                    name,
                    attrs,
                    empty: false,
                    pos: start,
                }));
            }
            if rest.is_empty() || rest.starts_with('<') {
                return Err(self.error(
                    start,
                    format!("the tag `<{name}` is never closed (expected `>`)"),
                ));
            }
            if self.offset() == before {
                let found = describe(rest);
                return Err(self.error(
                    pos,
                    format!("expected a space, `>` or `/>` in `<{name}`, found {found}"),
                ));
            }
            let attr = self.name()?;
            self.skip_space();
            let eq = self.pos();
            if !self.rest().starts_with('=') {
                let found = describe(self.rest());
                return Err(self.error(
                    eq,
                    format!("expected `=` after the attribute `{attr}`, found {found}"),
                ));
            }
            self.advance(1);
            self.skip_space();
            let value = self.quoted()?;
            if attrs.iter().any(|(a, _)| *a == attr) {
                return Err(self.error(pos, format!("the attribute `{attr}` is given twice")));
            }
            attrs.push((attr, value));
        }
    }
}

impl<'a> Iterator for Tokenizer<'a> {
    type Item = Result<Token<'a>, TextError>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.failed && self.offset() < self.src.len() {
            let rest = self.rest();
            if rest.starts_with('<') {
                match self.tag() {
                    Ok(Some(t)) => return Some(Ok(t)),
                    Ok(None) => continue,
                    Err(e) => return Some(Err(e)),
                }
            }
            let pos = self.pos();
            let len = rest.find('<').unwrap_or(rest.len());
            let raw = &rest[..len];
            let text = match resolve(raw, pos) {
                Ok(t) => t,
                Err(e) => {
                    self.failed = true;
                    return Some(Err(e));
                }
            };
            self.advance(len);
            return Some(Ok(Token::Text { text, pos }));
        }
        None
    }
}

/// A short description of what comes next, for messages.
fn describe(rest: &str) -> String {
    match rest.chars().next() {
        None => "the end of the input".to_owned(),
        Some(c) if c.is_whitespace() => "a space".to_owned(),
        Some(c) => format!("`{c}`"),
    }
}

/// A character XML 1.0 allows in a document (its `Char` production).
fn is_xml_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..)
}

/// Resolves entity and character references in `raw` (which starts at `pos`).
fn resolve(raw: &str, pos: Pos) -> Result<Cow<'_, str>, TextError> {
    if !raw.contains('&') {
        return Ok(Cow::Borrowed(raw));
    }
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let here = advance(pos, &raw[..raw.len() - rest.len() + i]);
        let after = &rest[i + 1..];
        // A character reference may be long (`&#99999999999;`): it is then out of range,
        // which is said as such.
        let numeric = |e: usize| {
            after.starts_with('#')
                && e <= 40
                && after[1..e].bytes().all(|b| b.is_ascii_alphanumeric())
        };
        let Some(end) = after.find(';').filter(|&e| e <= 10 || numeric(e)) else {
            return Err(TextError::new(
                here,
                "a `&` must start a reference such as `&amp;` (write `&amp;` for a literal &)",
            ));
        };
        let name = &after[..end];
        let c = match name {
            "amp" => Some('&'),
            "lt" => Some('<'),
            "gt" => Some('>'),
            "quot" => Some('"'),
            "apos" => Some('\''),
            _ => {
                let code = if let Some(hex) = name.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()
                } else if let Some(dec) = name.strip_prefix('#') {
                    dec.parse().ok()
                } else {
                    None
                };
                if name.starts_with('#') {
                    let Some(c) = code.and_then(char::from_u32).filter(|&c| is_xml_char(c)) else {
                        return Err(TextError::new(
                            here,
                            format!(
                                "`&{name};` is not a character XML allows (&#x9;, &#xA;, &#xD;, and &#x20; to &#x10FFFF; but for &#xFFFE;, &#xFFFF; and the surrogates)"
                            ),
                        ));
                    };
                    Some(c)
                } else {
                    None
                }
            }
        };
        let Some(c) = c else {
            return Err(TextError::new(
                here,
                format!(
                    "unknown reference `&{name};` (only the five XML entities and &#N; are read)"
                ),
            ));
        };
        out.push(c);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Ok(Cow::Owned(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tokens(src: &str) -> Result<Vec<Token<'_>>, TextError> {
        Tokenizer::new(src).collect()
    }

    #[test]
    fn the_papers_literal_form_and_the_well_formed_one() {
        let t = tokens("真是<expression=\"joy\"> 太高兴了.</expression>").expect("valid");
        assert!(
            matches!(&t[1], Token::Start { name: "expression", attrs, .. } if attrs == &[(BARE_VALUE, "joy".to_owned())])
        );
        assert!(matches!(
            &t[3],
            Token::End {
                name: "expression",
                ..
            }
        ));
        let t = tokens("<expression type='joy' intensity=\"0.8\"/>").expect("valid");
        assert!(matches!(&t[0], Token::Start { empty: true, attrs, .. } if attrs.len() == 2));
    }

    #[test]
    fn character_references_out_of_range_are_named_so() {
        for bad in [
            "&#0;",
            "&#99999999999;",
            "&#x110000;",
            "&#xFFFE;",
            "&#xD800;",
        ] {
            let e = tokens(&format!("a{bad}")).expect_err(bad);
            assert!(
                e.message.contains("is not a character XML allows"),
                "{bad}: {}",
                e.message
            );
            assert_eq!((e.pos.line, e.pos.column), (1, 2), "{bad}");
        }
        assert!(tokens("&#x4F60;&#9;&#x10FFFF;").is_ok());
    }

    #[test]
    fn references_comments_and_positions() {
        let t = tokens("<?xml version=\"1.0\"?>\n<!-- c -->a &amp; b&#x4F60;").expect("valid");
        assert!(matches!(&t[0], Token::Text { text, .. } if text == "\n"));
        match &t[1] {
            Token::Text { text, pos } => {
                assert_eq!(text, "a & b你");
                assert_eq!((pos.line, pos.column), (2, 11));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn errors_name_the_place() {
        let e = tokens("ab\n<expression type=\"joy\"").expect_err("unclosed");
        assert_eq!((e.pos.line, e.pos.column), (2, 1));
        let e = tokens("a &nbsp; b").expect_err("entity");
        assert_eq!((e.pos.line, e.pos.column), (1, 3));
        let e = tokens("<break time=300ms/>").expect_err("unquoted");
        assert_eq!((e.pos.line, e.pos.column), (1, 13));
        let e = tokens("<a x=\"1\" x=\"2\">").expect_err("twice");
        assert!(e.message.contains("twice"), "{e}");
        let e = tokens("<!DOCTYPE x [<!ENTITY a \"b\">]>").expect_err("subset");
        assert!(e.message.contains("internal subset"));
        assert!(tokens("a < b").is_err());
        assert!(tokens("<!-- open").is_err());
    }
}
