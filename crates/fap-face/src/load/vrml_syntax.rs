//! VRML97 syntax: a nom tokenizer and a recursive-descent parser into a generic node tree.
//!
//! The whole VRML97 statement grammar is read (nodes, `DEF`/`USE`, fields with single and
//! multiple values, `ROUTE`s), following the standard's lexical rules: commas are white
//! space and `#` starts a comment. `PROTO` and `EXTERNPROTO` are refused. Each value keeps
//! its byte offset for error positions.

use nom::branch::alt;
use nom::bytes::complete::{take_till, take_while, take_while1};
use nom::character::complete::char as ch;
use nom::combinator::{opt, recognize};
use nom::sequence::pair;
use nom::{IResult, Parser as _};
use std::rc::Rc;

use crate::error::Error;
use fap_format::Pos;

/// A token.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Tok<'a> {
    LBrace,
    RBrace,
    LBracket,
    RBracket,
    Ident(&'a str),
    Number(f64),
    Str(String),
}

/// Byte offset → position, for error messages ([`fap_format::pos::LineIndex`] over the
/// text).
pub(crate) struct Positions<'a> {
    text: &'a str,
    index: fap_format::pos::LineIndex,
}

impl<'a> Positions<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        Positions {
            text,
            index: fap_format::pos::LineIndex::new(text),
        }
    }

    pub(crate) fn pos(&self, offset: usize) -> Pos {
        self.index.pos(self.text, offset)
    }
}

fn is_separator(c: char) -> bool {
    c.is_whitespace() || c == ','
}

/// White space, commas and comments.
fn skip(input: &str) -> IResult<&str, ()> {
    let mut rest = input;
    loop {
        let (r, _) = take_while(is_separator)(rest)?;
        if let Some(after) = r.strip_prefix('#') {
            let (r2, _) = take_till(|c| c == '\n' || c == '\r')(after)?;
            rest = r2;
        } else {
            return Ok((r, ()));
        }
    }
}

fn is_ident_char(c: char) -> bool {
    !(c.is_control()
        || c.is_whitespace()
        || matches!(c, '"' | '#' | '\'' | ',' | '[' | '\\' | ']' | '{' | '}'))
}

fn ident(input: &str) -> IResult<&str, &str> {
    let first = |c: char| is_ident_char(c) && !c.is_ascii_digit() && !matches!(c, '+' | '-' | '.');
    recognize(pair(take_while1(first), take_while(is_ident_char))).parse(input)
}

fn digits(input: &str) -> IResult<&str, &str> {
    take_while1(|c: char| c.is_ascii_digit())(input)
}

/// `[+-] (digits [. digits?] | . digits) [(e|E) [+-] digits]`
fn number(input: &str) -> IResult<&str, &str> {
    let sign = || opt(alt((ch('+'), ch('-'))));
    let mantissa = alt((
        recognize(pair(digits, opt(pair(ch('.'), opt(digits))))),
        recognize(pair(ch('.'), digits)),
    ));
    let exponent = opt(recognize((alt((ch('e'), ch('E'))), sign(), digits)));
    recognize((sign(), mantissa, exponent)).parse(input)
}

fn string(input: &str) -> IResult<&str, String> {
    let (mut rest, _) = ch('"')(input)?;
    let mut out = String::new();
    loop {
        let mut chars = rest.char_indices();
        match chars.next() {
            None => {
                return Err(nom::Err::Error(nom::error::Error::new(
                    rest,
                    nom::error::ErrorKind::Char,
                )));
            }
            Some((_, '"')) => return Ok((&rest[1..], out)),
            Some((_, '\\')) => match chars.next() {
                Some((i, c)) => {
                    out.push(c);
                    rest = &rest[i + c.len_utf8()..];
                }
                None => {
                    return Err(nom::Err::Error(nom::error::Error::new(
                        rest,
                        nom::error::ErrorKind::Char,
                    )));
                }
            },
            Some((_, c)) => {
                out.push(c);
                rest = &rest[c.len_utf8()..];
            }
        }
    }
}

/// Splits `text` (after its `#VRML V2.0` header line) into tokens with byte offsets.
pub(crate) fn tokenize<'a>(
    text: &'a str,
    pos: &Positions<'_>,
    max_tokens: usize,
) -> Result<Vec<(Tok<'a>, usize)>, Error> {
    if let Some((at, c)) = fap_format::pos::find_binary(text) {
        return Err(Error::Syntax {
            pos: pos.pos(at.offset as usize),
            message: fap_format::pos::binary_message(c),
        });
    }
    let mut out = Vec::new();
    let mut rest = text;
    let offset = |r: &str| text.len() - r.len();
    loop {
        let (r, ()) = skip(rest).map_err(|_| Error::Syntax {
            pos: pos.pos(offset(rest)),
            message: "unreadable input".to_owned(),
        })?;
        rest = r;
        let at = offset(rest);
        let Some(c) = rest.chars().next() else {
            return Ok(out);
        };
        if out.len() >= max_tokens {
            return Err(Error::Limit {
                pos: pos.pos(at),
                message: format!("more than {max_tokens} tokens (limit max_tokens)"),
            });
        }
        let (r, tok) = match c {
            '{' => (&rest[1..], Tok::LBrace),
            '}' => (&rest[1..], Tok::RBrace),
            '[' => (&rest[1..], Tok::LBracket),
            ']' => (&rest[1..], Tok::RBracket),
            '"' => {
                let (r, s) = string(rest).map_err(|_| Error::Syntax {
                    pos: pos.pos(at),
                    message: "a string that is never closed; expected `\"`".to_owned(),
                })?;
                (r, Tok::Str(s))
            }
            c if c.is_ascii_digit() || matches!(c, '+' | '-' | '.') => {
                if let Some(hex) = rest.strip_prefix("0x").or_else(|| rest.strip_prefix("0X")) {
                    let end = hex
                        .find(|c: char| !c.is_ascii_hexdigit())
                        .unwrap_or(hex.len());
                    let v = u64::from_str_radix(&hex[..end], 16).map_err(|_| Error::Syntax {
                        pos: pos.pos(at),
                        message: "a hexadecimal number without digits".to_owned(),
                    })?;
                    (&hex[end..], Tok::Number(v as f64))
                } else {
                    let (r, text) = number(rest).map_err(|_| Error::Syntax {
                        pos: pos.pos(at),
                        message: format!("`{}` is not a number", word(rest)),
                    })?;
                    if r.chars()
                        .next()
                        .is_some_and(|c| is_ident_char(c) && !matches!(c, '+' | '-'))
                    {
                        return Err(Error::Syntax {
                            pos: pos.pos(at),
                            message: format!("`{}` is not a number", word(rest)),
                        });
                    }
                    let v: f64 = text.parse().map_err(|_| Error::Syntax {
                        pos: pos.pos(at),
                        message: format!("`{text}` is not a number"),
                    })?;
                    // Coordinates are kept as 32-bit floats: a larger number would become
                    // infinite and the mesh undrawable.
                    if !(v.is_finite() && v.abs() <= f64::from(f32::MAX)) {
                        return Err(Error::Invalid {
                            pos: pos.pos(at),
                            message: format!(
                                "`{text}` is out of range: numbers must be finite and within ±3.4e38"
                            ),
                        });
                    }
                    (r, Tok::Number(v))
                }
            }
            _ => {
                let (r, id) = ident(rest).map_err(|_| Error::Syntax {
                    pos: pos.pos(at),
                    message: format!("unexpected character `{c}`"),
                })?;
                (r, Tok::Ident(id))
            }
        };
        out.push((tok, at));
        rest = r;
    }
}

fn word(s: &str) -> &str {
    let end = s
        .find(|c: char| is_separator(c) || matches!(c, '[' | ']' | '{' | '}'))
        .unwrap_or(s.len())
        .min(40);
    let mut end = end;
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    &s[..end]
}

/// A field value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value {
    /// One node (`SFNode`), or `NULL`. Shared: a `USE` is the `DEF`'s node itself.
    Node(Option<Rc<Node>>),
    /// Nodes in brackets (`MFNode`).
    Nodes(Vec<Rc<Node>>),
    /// Numbers, with their byte offsets (`SFFloat`, `MFVec3f`, `MFInt32`...).
    Numbers(Vec<f64>, Vec<usize>),
    /// Strings (`SFString`, `MFString`).
    Strings(Vec<String>),
    /// Booleans.
    Bools(Vec<bool>),
}

/// A node: its type, `DEF` name, fields, and position.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Node {
    pub(crate) kind: String,
    pub(crate) def: Option<String>,
    pub(crate) fields: Vec<(String, Value)>,
    pub(crate) offset: usize,
    /// The node's size with every `USE` in it expanded: its nodes and values.
    pub(crate) weight: u64,
}

impl Value {
    /// The size with every `USE` expanded (see [`Node::weight`]).
    fn weight(&self) -> u64 {
        match self {
            Value::Node(n) => n.as_ref().map_or(0, |n| n.weight),
            Value::Nodes(list) => list.iter().fold(0u64, |w, n| w.saturating_add(n.weight)),
            Value::Numbers(v, _) => v.len() as u64,
            Value::Strings(v) => v.len() as u64,
            Value::Bools(v) => v.len() as u64,
        }
    }
}

impl Node {
    pub(crate) fn field(&self, name: &str) -> Option<&Value> {
        self.fields.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

pub(crate) struct Parser<'t, 'a> {
    toks: &'t [(Tok<'a>, usize)],
    at: usize,
    pos: &'t Positions<'t>,
    end: usize,
    max_depth: usize,
    /// The largest size a node or the scene may have with its `USE`s expanded.
    max_expanded: u64,
    /// DEF name → node, for USE.
    defs: std::collections::HashMap<String, Rc<Node>>,
}

impl<'t, 'a> Parser<'t, 'a> {
    pub(crate) fn new(
        toks: &'t [(Tok<'a>, usize)],
        pos: &'t Positions<'t>,
        end: usize,
        max_depth: usize,
        max_expanded: u64,
    ) -> Self {
        Parser {
            toks,
            at: 0,
            pos,
            end,
            max_depth,
            max_expanded,
            defs: Default::default(),
        }
    }

    fn too_big(&self, offset: usize, weight: u64) -> Error {
        Error::Limit {
            pos: self.pos.pos(offset),
            message: format!(
                "with DEF/USE reuse expanded, the scene holds {weight} or more nodes and values, more than {} (limit max_tokens)",
                self.max_expanded
            ),
        }
    }

    fn peek(&self) -> Option<&Tok<'a>> {
        self.toks.get(self.at).map(|(t, _)| t)
    }

    fn offset(&self) -> usize {
        self.toks.get(self.at).map_or(self.end, |(_, o)| *o)
    }

    fn err(&self, message: impl Into<String>) -> Error {
        Error::Syntax {
            pos: self.pos.pos(self.offset()),
            message: message.into(),
        }
    }

    fn describe(&self) -> String {
        match self.peek() {
            None => "the end of the file".to_owned(),
            Some(Tok::LBrace) => "`{`".to_owned(),
            Some(Tok::RBrace) => "`}`".to_owned(),
            Some(Tok::LBracket) => "`[`".to_owned(),
            Some(Tok::RBracket) => "`]`".to_owned(),
            Some(Tok::Ident(s)) => format!("`{s}`"),
            Some(Tok::Number(n)) => format!("the number {n}"),
            Some(Tok::Str(s)) => format!("the string \"{s}\""),
        }
    }

    fn ident(&mut self, what: &str) -> Result<&'a str, Error> {
        match self.peek() {
            Some(Tok::Ident(s)) => {
                let s = *s;
                self.at += 1;
                Ok(s)
            }
            _ => Err(self.err(format!("expected {what}, found {}", self.describe()))),
        }
    }

    fn expect(&mut self, tok: Tok<'static>, what: &str) -> Result<(), Error> {
        if self.peek() == Some(&tok) {
            self.at += 1;
            Ok(())
        } else {
            Err(self.err(format!("expected {what}, found {}", self.describe())))
        }
    }

    /// The top-level statements: nodes (ROUTEs are skipped).
    pub(crate) fn scene(&mut self) -> Result<Vec<Rc<Node>>, Error> {
        let mut nodes: Vec<Rc<Node>> = Vec::new();
        let mut total = 0u64;
        while let Some(t) = self.peek() {
            match t {
                Tok::Ident("ROUTE") => {
                    self.at += 1;
                    self.ident("a field after ROUTE")?;
                    self.ident("TO")?;
                    self.ident("a field after TO")?;
                }
                _ => {
                    let offset = self.offset();
                    if let Some(n) = self.node(0)? {
                        total = total.saturating_add(n.weight);
                        if total > self.max_expanded {
                            return Err(self.too_big(offset, total));
                        }
                        nodes.push(n);
                    }
                }
            }
        }
        Ok(nodes)
    }

    /// `[DEF name] Type { fields }`, `USE name` or `NULL`.
    fn node(&mut self, depth: usize) -> Result<Option<Rc<Node>>, Error> {
        if depth >= self.max_depth {
            return Err(Error::Limit {
                pos: self.pos.pos(self.offset()),
                message: format!(
                    "nodes nested deeper than {} (limit max_depth)",
                    self.max_depth
                ),
            });
        }
        let offset = self.offset();
        let word = self.ident("a node (e.g. Transform, Shape, IndexedFaceSet)")?;
        match word {
            "NULL" => return Ok(None),
            "USE" => {
                let name = self.ident("a name after USE")?;
                return match self.defs.get(name) {
                    Some(n) => Ok(Some(Rc::clone(n))),
                    None => Err(Error::Invalid {
                        pos: self.pos.pos(offset),
                        message: format!("USE {name}: no node was defined with DEF {name} before"),
                    }),
                };
            }
            "PROTO" | "EXTERNPROTO" => {
                return Err(Error::Unsupported {
                    pos: self.pos.pos(offset),
                    message: format!("{word} is not supported; expected plain VRML97 nodes"),
                });
            }
            _ => {}
        }
        let (def, kind) = if word == "DEF" {
            let name = self.ident("a name after DEF")?;
            (
                Some(name.to_owned()),
                self.ident("a node type after the DEF name")?,
            )
        } else {
            (None, word)
        };
        self.expect(Tok::LBrace, &format!("`{{` after {kind}"))?;
        let mut fields = Vec::new();
        loop {
            match self.peek() {
                Some(Tok::RBrace) => {
                    self.at += 1;
                    break;
                }
                Some(Tok::Ident(_)) => {
                    let name = self.ident("a field name")?;
                    if matches!(name, "ROUTE") {
                        return Err(self.err("ROUTE inside a node"));
                    }
                    let value = self.value(depth)?;
                    fields.push((name.to_owned(), value));
                }
                _ => {
                    return Err(self.err(format!(
                        "expected a field name or `}}` closing {kind}, found {}",
                        self.describe()
                    )));
                }
            }
        }
        let weight = fields
            .iter()
            .fold(1u64, |w, (_, v)| w.saturating_add(v.weight()));
        if weight > self.max_expanded {
            return Err(self.too_big(offset, weight));
        }
        let node = Rc::new(Node {
            kind: kind.to_owned(),
            def: def.clone(),
            fields,
            offset,
            weight,
        });
        if let Some(d) = def {
            self.defs.insert(d, Rc::clone(&node));
        }
        Ok(Some(node))
    }

    fn value(&mut self, depth: usize) -> Result<Value, Error> {
        match self.peek() {
            Some(Tok::LBracket) => {
                self.at += 1;
                self.list(depth)
            }
            Some(Tok::Ident("TRUE" | "FALSE")) => {
                let v = matches!(self.peek(), Some(Tok::Ident("TRUE")));
                self.at += 1;
                Ok(Value::Bools(vec![v]))
            }
            Some(Tok::Ident(_)) => Ok(Value::Node(self.node(depth + 1)?)),
            Some(Tok::Str(s)) => {
                let s = s.clone();
                self.at += 1;
                Ok(Value::Strings(vec![s]))
            }
            Some(Tok::Number(_)) => {
                let (mut nums, mut offs) = (Vec::new(), Vec::new());
                while let Some(Tok::Number(n)) = self.peek() {
                    nums.push(*n);
                    offs.push(self.offset());
                    self.at += 1;
                }
                Ok(Value::Numbers(nums, offs))
            }
            _ => Err(self.err(format!("expected a field value, found {}", self.describe()))),
        }
    }

    fn list(&mut self, depth: usize) -> Result<Value, Error> {
        match self.peek() {
            Some(Tok::RBracket) => {
                self.at += 1;
                Ok(Value::Numbers(Vec::new(), Vec::new()))
            }
            Some(Tok::Number(_)) => {
                let (mut nums, mut offs) = (Vec::new(), Vec::new());
                loop {
                    match self.peek() {
                        Some(Tok::Number(n)) => {
                            nums.push(*n);
                            offs.push(self.offset());
                            self.at += 1;
                        }
                        Some(Tok::RBracket) => {
                            self.at += 1;
                            return Ok(Value::Numbers(nums, offs));
                        }
                        _ => {
                            return Err(self.err(format!(
                                "expected a number or `]`, found {}",
                                self.describe()
                            )));
                        }
                    }
                }
            }
            Some(Tok::Str(_)) => {
                let mut out = Vec::new();
                loop {
                    match self.peek().cloned() {
                        Some(Tok::Str(s)) => {
                            out.push(s);
                            self.at += 1;
                        }
                        Some(Tok::RBracket) => {
                            self.at += 1;
                            return Ok(Value::Strings(out));
                        }
                        _ => {
                            return Err(self.err(format!(
                                "expected a string or `]`, found {}",
                                self.describe()
                            )));
                        }
                    }
                }
            }
            Some(Tok::Ident("TRUE" | "FALSE")) => {
                let mut out = Vec::new();
                loop {
                    match self.peek() {
                        Some(Tok::Ident(b @ ("TRUE" | "FALSE"))) => {
                            out.push(*b == "TRUE");
                            self.at += 1;
                        }
                        Some(Tok::RBracket) => {
                            self.at += 1;
                            return Ok(Value::Bools(out));
                        }
                        _ => {
                            return Err(self.err(format!(
                                "expected TRUE, FALSE or `]`, found {}",
                                self.describe()
                            )));
                        }
                    }
                }
            }
            Some(Tok::Ident(_)) => {
                let mut out = Vec::new();
                loop {
                    match self.peek() {
                        Some(Tok::RBracket) => {
                            self.at += 1;
                            return Ok(Value::Nodes(out));
                        }
                        Some(Tok::Ident(_)) => {
                            if let Some(n) = self.node(depth + 1)? {
                                out.push(n);
                            }
                        }
                        _ => {
                            return Err(self.err(format!(
                                "expected a node or `]`, found {}",
                                self.describe()
                            )));
                        }
                    }
                }
            }
            _ => Err(self.err(format!("expected values or `]`, found {}", self.describe()))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(text: &str) -> Vec<Tok<'_>> {
        let pos = Positions::new(text);
        tokenize(text, &pos, 1000)
            .expect("tokens")
            .into_iter()
            .map(|(t, _)| t)
            .collect()
    }

    #[test]
    fn lexical_rules() {
        assert_eq!(
            toks("DEF a-B Shape { x 1, -2.5e1 .5 # comment\n \"s\\\"q\" ] 0x1F }"),
            vec![
                Tok::Ident("DEF"),
                Tok::Ident("a-B"),
                Tok::Ident("Shape"),
                Tok::LBrace,
                Tok::Ident("x"),
                Tok::Number(1.0),
                Tok::Number(-25.0),
                Tok::Number(0.5),
                Tok::Str("s\"q".to_owned()),
                Tok::RBracket,
                Tok::Number(31.0),
                Tok::RBrace
            ]
        );
    }

    #[test]
    fn errors_have_positions() {
        let text = "Shape {\n  x 1.2.3\n}";
        let pos = Positions::new(text);
        let e = tokenize(text, &pos, 100).expect_err("bad number");
        assert_eq!(e.pos().map(|p| (p.line, p.column)), Some((2, 5)));
        let text = "Shape {\n  geometry IndexedFaceSet { coordIndex [ 0 1 2 ] \n";
        let pos = Positions::new(text);
        let t = tokenize(text, &pos, 100).expect("tokens");
        let e = Parser::new(&t, &pos, text.len(), 16, 1000)
            .scene()
            .expect_err("unclosed");
        assert!(
            e.to_string().contains(
                "expected a field name or `}` closing IndexedFaceSet, found the end of the file"
            ),
            "{e}"
        );
    }
}
