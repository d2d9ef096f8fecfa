//! The `.fdp` face-definition XML of Xface: a lossless document with a typed view,
//! value-level editing, a canonical writer and validation.
//!
//! [`Document::parse`] keeps the source text; [`Document::fdp`] is the typed view (every
//! attribute with its text and position). Writing an unedited document gives back the
//! source byte for byte, in either XFaceEd style (Xerces: sorted attributes, blank lines;
//! TinyXML: insertion order, 4-space indent, ` />`). Editing a value replaces that value's
//! text and nothing else. [`write_canonical`] writes a new file in the Xerces style that
//! Xface 1.0's XFaceEd produces.
//!
//! The `fap` attribute of `<influence>` is Xface's 0-based slot; [`Influence::fap`] gives the
//! MPEG-4 FAP number (slot + 1), and the editing and canonical writing functions take FAP
//! numbers and convert at the boundary.

mod builder;
mod canonical;
mod error;
mod model;
mod parse;
mod validate;

use std::fmt;
use std::ops::Range;

pub use builder::{FdpBuilder, PointSpec};
pub use canonical::{XFACEED_TITLE, write_canonical};
pub use error::{EditError, Error, LimitKind, StructureError};
pub use model::{
    Attr, Attrs, Bind, Entity, Fdp, Head, IndexToken, Influence, InfluenceType, Item, Mesh,
};
pub use parse::FdpLimits;
pub use validate::{MeshInfo, validate, validate_with_meshes};

use crate::cfloat::format_exact_g6 as format_g6;
use crate::pos::Pos;
use crate::tables::fapu::FapuKind;

/// An `.fdp` document: its source text, the typed view, and pending edits.
#[derive(Clone, Debug)]
pub struct Document {
    source: String,
    fdp: Fdp,
    lines: parse::LineIndex,
    /// Replacements of source ranges, kept sorted and disjoint.
    edits: Vec<(Range<usize>, String)>,
}

/// `Some("UTF-16LE")` or `Some("UTF-16BE")` if `bytes` look like UTF-16 text: a byte-order
/// mark, or an XML start (`<`) with a NUL byte beside it.
pub fn utf16(bytes: &[u8]) -> Option<&'static str> {
    match bytes {
        [0xFF, 0xFE, ..] | [b'<', 0, ..] => Some("UTF-16LE"),
        [0xFE, 0xFF, ..] | [0, b'<', ..] => Some("UTF-16BE"),
        _ => None,
    }
}

/// True if `bytes` look like an `.fdp` (XML) document: UTF-16 text ([`utf16`]), or a `<`
/// as the first byte that is not white space after an optional UTF-8 byte-order mark.
pub fn looks_like_fdp(bytes: &[u8]) -> bool {
    if utf16(bytes).is_some() {
        return true;
    }
    let start = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(bytes);
    start.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'<')
}

impl Document {
    /// Parses a document with the default limits.
    ///
    /// # Errors
    /// Ill-formed XML, a DTD, anything Xface would reject (no or two `<head>`/`<source>`,
    /// a version other than 0.2, an `<fdp>` without `name`, an `<influence>` without
    /// `weight`, `fap` or `type`), or a limit.
    pub fn parse(text: &str) -> Result<Document, Error> {
        Document::parse_with(text, FdpLimits::default())
    }

    /// Parses a document with these limits.
    ///
    /// # Errors
    /// As [`Document::parse`].
    pub fn parse_with(text: &str, limits: FdpLimits) -> Result<Document, Error> {
        let (fdp, lines) = parse::parse(text, limits)?;
        Ok(Document {
            source: text.to_owned(),
            fdp,
            lines,
            edits: Vec::new(),
        })
    }

    /// Reads and parses a file.
    ///
    /// # Errors
    /// I/O errors, invalid UTF-8 (as a syntax error), and as [`Document::parse`].
    pub fn open(path: impl AsRef<std::path::Path>) -> Result<Document, Error> {
        Document::open_with(path, FdpLimits::default())
    }

    /// Reads and parses a file with these limits. The file is read only up to
    /// `limits.max_bytes`: a larger one is refused before it is held in memory.
    ///
    /// # Errors
    /// As [`Document::open`].
    pub fn open_with(
        path: impl AsRef<std::path::Path>,
        limits: FdpLimits,
    ) -> Result<Document, Error> {
        use std::io::Read;
        let mut bytes = Vec::new();
        std::fs::File::open(path)?
            .take(limits.max_bytes as u64 + 1)
            .read_to_end(&mut bytes)?;
        if bytes.len() > limits.max_bytes {
            return Err(Error::Limit {
                pos: Pos::new(1, 1, 0),
                kind: LimitKind::Bytes(limits.max_bytes),
            });
        }
        if let Some(encoding) = utf16(&bytes) {
            return Err(Error::Syntax {
                pos: Pos::new(1, 1, 0),
                message: format!(
                    "the file is {encoding}; face definitions are read as UTF-8, as Xface reads them (convert it, e.g. iconv -f UTF-16 -t UTF-8)"
                ),
            });
        }
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let prefix = String::from_utf8_lossy(&e.as_bytes()[..at]).into_owned();
            let lines = parse::LineIndex::new(&prefix);
            Error::Syntax {
                pos: lines.pos(&prefix, at),
                message: "the file is not valid UTF-8".to_owned(),
            }
        })?;
        Document::parse_with(&text, limits)
    }

    /// A document made in code: `fdp` in the canonical layout (as [`write_canonical`]
    /// writes it) with `title` as the file's first comment in place of XFaceEd's
    /// ([`XFACEED_TITLE`]), and the typed view of that text, every position included: what
    /// [`Document::parse`] of the text would give, built without parsing it.
    ///
    /// # Errors
    /// [`Error::Syntax`] if `title` cannot be an XML comment (it holds `--` or ends with
    /// `-`).
    pub fn from_fdp(fdp: &Fdp, title: &str) -> Result<Document, Error> {
        if title.contains("--") || title.ends_with('-') {
            return Err(Error::Syntax {
                pos: Pos::new(4, 7, 0),
                message: format!(
                    "the title {title:?} cannot be an XML comment (it holds \"--\" or ends with \"-\")"
                ),
            });
        }
        let (source, fdp) = canonical::canonical(fdp, title);
        Ok(Document {
            lines: parse::LineIndex::new(&source),
            source,
            fdp,
            edits: Vec::new(),
        })
    }

    /// The typed view (reflecting edits).
    pub fn fdp(&self) -> &Fdp {
        &self.fdp
    }

    /// The source text as parsed (without edits).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The line and column of a byte offset in the source.
    pub fn pos_at(&self, offset: usize) -> Pos {
        self.lines.pos(&self.source, offset)
    }

    /// True when nothing was edited.
    pub fn is_unedited(&self) -> bool {
        self.edits.is_empty()
    }

    fn replace(&mut self, span: Range<usize>, text: String) {
        match self
            .edits
            .binary_search_by_key(&span.start, |(r, _)| r.start)
        {
            Ok(i) => self.edits[i] = (span, text),
            Err(i) => self.edits.insert(i, (span, text)),
        }
    }

    fn set_attr(
        &mut self,
        locate: impl FnOnce(&mut Fdp) -> Option<&mut Attr>,
        what: String,
        value: String,
    ) -> Result<(), EditError> {
        let attr = locate(&mut self.fdp).ok_or(EditError::NotFound(what))?;
        attr.value = value.clone();
        let span = attr.span.clone();
        self.replace(span, escape_attr(&value));
        Ok(())
    }

    fn set_influence_attr(
        &mut self,
        item: usize,
        influence: usize,
        name: &str,
        value: String,
    ) -> Result<(), EditError> {
        self.set_attr(
            |f| {
                f.items
                    .get_mut(item)?
                    .influences
                    .get_mut(influence)?
                    .attrs
                    .get_mut(name)
            },
            format!("influence {influence} of item {item}"),
            value,
        )
    }

    /// Sets the weight of influence `influence` of item `item` (0-based, document order).
    ///
    /// # Errors
    /// [`EditError::NotFound`] if there is no such influence.
    pub fn set_influence_weight(
        &mut self,
        item: usize,
        influence: usize,
        weight: f32,
    ) -> Result<(), EditError> {
        self.set_influence_attr(item, influence, "weight", format_g6(weight))
    }

    /// Sets the FAP of an influence, by MPEG-4 number (written as the 0-based slot).
    ///
    /// # Errors
    /// [`EditError::NotFound`] if there is no such influence.
    pub fn set_influence_fap(
        &mut self,
        item: usize,
        influence: usize,
        fap: crate::FapId,
    ) -> Result<(), EditError> {
        self.set_influence_attr(item, influence, "fap", fap.index().to_string())
    }

    /// Sets one FAPU distance (`<fapu>` must have that attribute already).
    ///
    /// # Errors
    /// [`EditError::NotFound`] if `<fapu>` or the attribute is missing, or for AU (not in
    /// the file).
    pub fn set_fapu(&mut self, kind: FapuKind, value: f32) -> Result<(), EditError> {
        let name = match kind {
            FapuKind::Irisd => "IRISD0",
            FapuKind::Es => "ES0",
            FapuKind::Ens => "ENS0",
            FapuKind::Mns => "MNS0",
            FapuKind::Mw => "MW0",
            FapuKind::Au => {
                return Err(EditError::NotFound(
                    "an AU attribute (AU is fixed at 1e-5)".to_owned(),
                ));
            }
        };
        self.set_attr(
            |f| f.head.fapu.as_mut()?.get_mut(name),
            format!("<fapu {name}>"),
            format_g6(value),
        )
    }

    /// Sets the control vertex of an item.
    ///
    /// # Errors
    /// [`EditError::NotFound`] if the item or its `index` attribute is missing.
    pub fn set_item_index(&mut self, item: usize, index: u32) -> Result<(), EditError> {
        self.set_attr(
            |f| f.items.get_mut(item)?.attrs.get_mut("index"),
            format!("the index of item {item}"),
            index.to_string(),
        )
    }

    /// Replaces the text of an item's first `<indices>` element with `indices`, sorted and
    /// without duplicates, each followed by a space (as XFaceEd writes them).
    ///
    /// # Errors
    /// [`EditError::NotFound`] if the item has no `<indices>` text.
    pub fn set_indices(&mut self, item: usize, indices: &[u32]) -> Result<(), EditError> {
        let mut sorted = indices.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        let entry = self
            .fdp
            .items
            .get_mut(item)
            .ok_or_else(|| EditError::NotFound(format!("item {item}")))?;
        let span = entry
            .indices_span
            .clone()
            .ok_or_else(|| EditError::NotFound(format!("the <indices> text of item {item}")))?;
        let text: String = sorted.iter().map(|i| format!("{i} ")).collect();
        let pos = entry.indices.first().map(|t| t.pos).unwrap_or_default();
        entry.indices = sorted
            .iter()
            .map(|&i| IndexToken {
                text: i.to_string(),
                value: Some(i),
                pos,
            })
            .collect();
        self.replace(span, text);
        Ok(())
    }
}

/// The document as text: the source with the edits applied. Unedited, it is the source.
impl fmt::Display for Document {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut at = 0;
        for (span, text) in &self.edits {
            f.write_str(&self.source[at..span.start])?;
            f.write_str(text)?;
            at = span.end;
        }
        f.write_str(&self.source[at..])
    }
}

/// Escapes an attribute value for either quote style.
pub(crate) fn escape_attr(value: &str) -> String {
    let mut out = String::with_capacity(value.len());
    for c in value.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}
