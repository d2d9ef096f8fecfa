//! Reading `.fdp` XML into the typed view, with quick-xml. Nothing is expanded: a DTD is an
//! error, and only the predefined entities and character references are resolved.

use std::borrow::Cow;
use std::ops::Range;

use quick_xml::events::{BytesStart, Event};

use super::error::{Error, LimitKind, StructureError};
use super::model::{Attr, Attrs, Bind, Entity, Fdp, IndexToken, Influence, Item, Mesh};
use crate::pos::Pos;

/// Bounds on `.fdp` input, checked before anything grows past them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct FdpLimits {
    /// The largest document, in bytes. Default: 64 MiB (Xface's alice.fdp is 24 KB).
    pub max_bytes: usize,
    /// The deepest element nesting. Default: 64.
    pub max_depth: usize,
    /// The most elements. Default: 1,000,000.
    pub max_elements: usize,
    /// The most vertex indices, over all items. Default: 10,000,000.
    pub max_indices: usize,
}

impl Default for FdpLimits {
    fn default() -> Self {
        FdpLimits {
            max_bytes: 64 << 20,
            max_depth: 64,
            max_elements: 1_000_000,
            max_indices: 10_000_000,
        }
    }
}

pub(crate) use crate::pos::LineIndex;

/// The position after `pos` and then `skipped`.
fn advance(pos: Pos, skipped: &str) -> Pos {
    let offset = pos.offset + skipped.len() as u64;
    match skipped.rfind('\n') {
        None => Pos::new(
            pos.line,
            pos.column
                .saturating_add(u32::try_from(skipped.chars().count()).unwrap_or(u32::MAX)),
            offset,
        ),
        Some(k) => {
            let lines = memchr::memchr_iter(b'\n', skipped.as_bytes()).count();
            let column = skipped[k + 1..].chars().count() + 1;
            Pos::new(
                pos.line
                    .saturating_add(u32::try_from(lines).unwrap_or(u32::MAX)),
                u32::try_from(column).unwrap_or(u32::MAX),
                offset,
            )
        }
    }
}

/// The offset of `part` inside `whole`, if `part` is a slice of it.
fn offset_in(whole: &str, part: &str) -> Option<usize> {
    let start = (part.as_ptr() as usize).checked_sub(whole.as_ptr() as usize)?;
    (start + part.len() <= whole.len()).then_some(start)
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    Other,
    Head,
    Source,
    Entity(usize),
    Fdp(usize),
    Indices(usize),
}

struct Parser<'a> {
    text: &'a str,
    lines: LineIndex,
    limits: FdpLimits,
    fdp: Fdp,
    stack: Vec<Ctx>,
    heads: Vec<Pos>,
    sources: Vec<Pos>,
    roots: usize,
    elements: usize,
    indices: usize,
}

/// Parses `text` into its typed view.
pub(crate) fn parse(text: &str, limits: FdpLimits) -> Result<(Fdp, LineIndex), Error> {
    let lines = LineIndex::new(text);
    if text.len() > limits.max_bytes {
        return Err(Error::Limit {
            pos: Pos::new(1, 1, 0),
            kind: LimitKind::Bytes(limits.max_bytes),
        });
    }
    // XML 1.0 allows no control characters but tab, line feed and carriage return.
    if let Some(at) = text
        .bytes()
        .position(|b| b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r'))
    {
        return Err(Error::Syntax {
            pos: lines.pos(text, at),
            message: format!(
                "the control character U+{:04X} is not allowed in XML (binary data?)",
                text.as_bytes()[at]
            ),
        });
    }
    let mut p = Parser {
        text,
        lines,
        limits,
        fdp: Fdp::default(),
        stack: Vec::new(),
        heads: Vec::new(),
        sources: Vec::new(),
        roots: 0,
        elements: 0,
        indices: 0,
    };
    p.run()?;
    let end = p.pos(text.len());
    match (p.heads.as_slice(), p.sources.as_slice()) {
        (_, _) if p.roots == 0 => Err(Error::Structure {
            pos: end,
            kind: StructureError::NoRoot,
        }),
        ([], _) => Err(Error::Structure {
            pos: end,
            kind: StructureError::Missing("head"),
        }),
        ([_, second, ..], _) => Err(Error::Structure {
            pos: *second,
            kind: StructureError::Duplicate("head"),
        }),
        (_, []) => Err(Error::Structure {
            pos: end,
            kind: StructureError::Missing("source"),
        }),
        (_, [_, second, ..]) => Err(Error::Structure {
            pos: *second,
            kind: StructureError::Duplicate("source"),
        }),
        _ => Ok((p.fdp, p.lines)),
    }
}

impl<'a> Parser<'a> {
    fn pos(&self, offset: usize) -> Pos {
        self.lines.pos(self.text, offset)
    }

    fn run(&mut self) -> Result<(), Error> {
        let mut reader = quick_xml::Reader::from_str(self.text);
        reader.config_mut().trim_text(false);
        reader.config_mut().check_end_names = true;
        loop {
            let at = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
            let event = reader.read_event().map_err(|e| {
                let off = usize::try_from(reader.error_position()).unwrap_or(at);
                Error::Syntax {
                    pos: self.pos(off),
                    message: e.to_string(),
                }
            })?;
            match event {
                Event::Start(e) => {
                    let ctx = self.element(&e, at)?;
                    if self.stack.len() >= self.limits.max_depth {
                        return Err(Error::Limit {
                            pos: self.pos(at),
                            kind: LimitKind::Depth(self.limits.max_depth),
                        });
                    }
                    self.stack.push(ctx);
                }
                Event::Empty(e) => {
                    self.element(&e, at)?;
                }
                Event::End(_) => {
                    self.stack.pop();
                }
                Event::Text(t) => {
                    if let Some(Ctx::Indices(item)) = self.stack.last().copied() {
                        let raw: &str = &t;
                        let start = offset_in(self.text, raw).unwrap_or(at);
                        self.indices_text(item, raw, start)?;
                    } else if self.stack.is_empty() && !t.trim().is_empty() {
                        return Err(Error::Syntax {
                            pos: self.pos(at),
                            message: "text outside the root element".to_owned(),
                        });
                    }
                }
                Event::GeneralRef(_) => {
                    if let Some(Ctx::Indices(_)) = self.stack.last() {
                        return Err(Error::Structure {
                            pos: self.pos(at),
                            kind: StructureError::EntityInIndices,
                        });
                    }
                }
                Event::DocType(_) => {
                    return Err(Error::Structure {
                        pos: self.pos(at),
                        kind: StructureError::Doctype,
                    });
                }
                Event::CData(_) | Event::Comment(_) | Event::Decl(_) | Event::PI(_) => {}
                Event::Eof => {
                    if !self.stack.is_empty() {
                        return Err(Error::Syntax {
                            pos: self.pos(self.text.len()),
                            message: "the document ends inside an element".to_owned(),
                        });
                    }
                    return Ok(());
                }
            }
        }
    }

    /// The nearest enclosing context of interest.
    fn within(&self) -> Ctx {
        self.stack
            .iter()
            .rev()
            .copied()
            .find(|c| *c != Ctx::Other)
            .unwrap_or(Ctx::Other)
    }

    fn attrs(&self, e: &BytesStart<'_>, at: usize) -> Result<Attrs, Error> {
        let mut list = Vec::new();
        for attr in e.attributes() {
            let attr = attr.map_err(|err| Error::Syntax {
                pos: self.pos(at),
                message: err.to_string(),
            })?;
            let raw: &str = &attr.value;
            let start = match &attr.value {
                Cow::Borrowed(b) => offset_in(self.text, b).unwrap_or(at),
                Cow::Owned(_) => at,
            };
            let value = attr
                .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                .map_err(|err| Error::Syntax {
                    pos: self.pos(start),
                    message: err.to_string(),
                })?
                .into_owned();
            let name = attr.key.as_ref().to_owned();
            list.push(Attr {
                name,
                value,
                span: start..start + raw.len(),
                pos: self.pos(start),
            });
        }
        Ok(Attrs {
            pos: self.pos(at),
            list,
        })
    }

    /// Handles an element start (or empty element); returns the context its children see.
    fn element(&mut self, e: &BytesStart<'_>, at: usize) -> Result<Ctx, Error> {
        self.elements += 1;
        if self.elements > self.limits.max_elements {
            return Err(Error::Limit {
                pos: self.pos(at),
                kind: LimitKind::Elements(self.limits.max_elements),
            });
        }
        if self.stack.is_empty() {
            self.roots += 1;
            if self.roots > 1 {
                return Err(Error::Syntax {
                    pos: self.pos(at),
                    message: "a second root element".to_owned(),
                });
            }
        }
        let name = e.name();
        let name: &str = name.as_ref();
        let within = self.within();
        let ctx = match (name, within) {
            ("head", _) => {
                self.heads.push(self.pos(at));
                self.fdp.head.pos = self.pos(at);
                Ctx::Head
            }
            ("source", _) => {
                self.sources.push(self.pos(at));
                self.fdp.source_pos = self.pos(at);
                Ctx::Source
            }
            ("file" | "model" | "fapu" | "translation" | "rotation", Ctx::Head) => {
                let attrs = self.attrs(e, at)?;
                if name == "file" {
                    match attrs.get("version") {
                        None => {
                            return Err(Error::Structure {
                                pos: attrs.pos,
                                kind: StructureError::MissingAttribute {
                                    element: "file",
                                    attribute: "version",
                                },
                            });
                        }
                        Some(v) if v.value != "0.2" => {
                            return Err(Error::Structure {
                                pos: v.pos,
                                kind: StructureError::Version(v.value.clone()),
                            });
                        }
                        Some(_) => {}
                    }
                }
                // A repeated element wins on its last occurrence, as in Xface.
                let head = &mut self.fdp.head;
                let slot = match name {
                    "file" => &mut head.file,
                    "model" => &mut head.model,
                    "fapu" => &mut head.fapu,
                    "translation" => &mut head.translation,
                    _ => &mut head.rotation,
                };
                *slot = Some(attrs);
                Ctx::Other
            }
            ("entity", Ctx::Source) => {
                let attrs = self.attrs(e, at)?;
                self.fdp.entities.push(Entity {
                    attrs,
                    ..Entity::default()
                });
                Ctx::Entity(self.fdp.entities.len() - 1)
            }
            ("mesh", Ctx::Entity(i)) => {
                let attrs = self.attrs(e, at)?;
                self.fdp.entities[i].meshes.push(Mesh { attrs });
                Ctx::Other
            }
            ("bind", Ctx::Entity(i)) => {
                let attrs = self.attrs(e, at)?;
                self.fdp.entities[i].binds.push(Bind { attrs });
                Ctx::Other
            }
            ("fdp", _) => {
                let attrs = self.attrs(e, at)?;
                if attrs.get("name").is_none() {
                    return Err(Error::Structure {
                        pos: attrs.pos,
                        kind: StructureError::MissingAttribute {
                            element: "fdp",
                            attribute: "name",
                        },
                    });
                }
                self.fdp.items.push(Item {
                    attrs,
                    ..Item::default()
                });
                Ctx::Fdp(self.fdp.items.len() - 1)
            }
            ("indices", Ctx::Fdp(i)) => Ctx::Indices(i),
            ("influence", Ctx::Fdp(i)) => {
                let attrs = self.attrs(e, at)?;
                for required in ["weight", "fap", "type"] {
                    if attrs.get(required).is_none() {
                        return Err(Error::Structure {
                            pos: attrs.pos,
                            kind: StructureError::MissingAttribute {
                                element: "influence",
                                attribute: required,
                            },
                        });
                    }
                }
                self.fdp.items[i].influences.push(Influence { attrs });
                Ctx::Other
            }
            _ => Ctx::Other,
        };
        Ok(ctx)
    }

    fn indices_text(&mut self, item: usize, raw: &str, start: usize) -> Result<(), Error> {
        let span: Range<usize> = start..start + raw.len();
        let entry = &mut self.fdp.items[item];
        if entry.indices_span.is_none() {
            entry.indices_span = Some(span);
        }
        let bytes = raw.as_bytes();
        let mut i = 0;
        // The position of `raw[at]`, carried along (a token's position from its line's start
        // would make long lines quadratic).
        let mut at = 0;
        let mut pos = self.lines.pos(self.text, start);
        while i < bytes.len() {
            while i < bytes.len() && bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            let s = i;
            while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            if s == i {
                break;
            }
            self.indices += 1;
            if self.indices > self.limits.max_indices {
                return Err(Error::Limit {
                    pos: self.pos(start + s),
                    kind: LimitKind::Indices(self.limits.max_indices),
                });
            }
            pos = advance(pos, &raw[at..s]);
            at = s;
            let text = &raw[s..i];
            let token = IndexToken {
                text: text.to_owned(),
                value: text.parse::<u32>().ok(),
                pos,
            };
            self.fdp.items[item].indices.push(token);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn carried_positions_equal_computed_ones() {
        let text = "<a>0 1\n  22 é3\r\n\n 4   5</a>";
        let idx = LineIndex::new(text);
        let mut pos = idx.pos(text, 3);
        let mut last = 3;
        for (k, _) in text.char_indices().filter(|(k, _)| *k >= 3) {
            pos = advance(pos, &text[last..k]);
            last = k;
            assert_eq!(pos, idx.pos(text, k), "offset {k}");
        }
    }

    #[test]
    fn line_index_positions() {
        let text = "ab\ncé\n\nx";
        let idx = LineIndex::new(text);
        assert_eq!(idx.pos(text, 0), Pos::new(1, 1, 0));
        assert_eq!(idx.pos(text, 3), Pos::new(2, 1, 3));
        assert_eq!(
            idx.pos(text, 6),
            Pos::new(2, 3, 6),
            "columns count characters"
        );
        assert_eq!(idx.pos(text, 8), Pos::new(4, 1, 8));
    }
}
