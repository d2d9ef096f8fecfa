//! Errors of the `.fdp` reader.

use crate::pos::Pos;

/// Why a document could not be read. Messages never name the file; callers add it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading the file failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The text is not well-formed XML.
    #[error("{pos}: {message}")]
    Syntax {
        /// Where.
        pos: Pos,
        /// What the XML parser said.
        message: String,
    },
    /// Well-formed XML, but not an FDP document Xface would load.
    #[error("{pos}: {kind}")]
    Structure {
        /// Where.
        pos: Pos,
        /// What.
        kind: StructureError,
    },
    /// A limit was exceeded.
    #[error("{pos}: {kind}")]
    Limit {
        /// Where.
        pos: Pos,
        /// Which limit.
        kind: LimitKind,
    },
}

impl Error {
    /// The position, when there is one.
    pub fn pos(&self) -> Option<Pos> {
        match self {
            Error::Io(_) => None,
            Error::Syntax { pos, .. } | Error::Structure { pos, .. } | Error::Limit { pos, .. } => {
                Some(*pos)
            }
        }
    }

    /// A stable identifier.
    pub fn code(&self) -> &'static str {
        match self {
            Error::Io(_) => "io",
            Error::Syntax { .. } => "xml-syntax",
            Error::Structure { kind, .. } => kind.code(),
            Error::Limit { .. } => "limit",
        }
    }

    /// The message without the position.
    pub fn message(&self) -> String {
        match self {
            Error::Io(e) => e.to_string(),
            Error::Syntax { message, .. } => message.clone(),
            Error::Structure { kind, .. } => kind.to_string(),
            Error::Limit { kind, .. } => kind.to_string(),
        }
    }
}

/// What makes a well-formed document unloadable (Xface rejects, or crashes on, each).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum StructureError {
    /// No root element.
    #[error("the document has no root element; expected <xfdp>")]
    NoRoot,
    /// A required element is missing.
    #[error("there is no <{0}> element; Xface needs exactly one")]
    Missing(&'static str),
    /// A required-once element appears twice.
    #[error("a second <{0}> element; Xface needs exactly one")]
    Duplicate(&'static str),
    /// `<file version>` is not `0.2`.
    #[error("the file version is `{0}`; Xface loads only version 0.2")]
    Version(String),
    /// A required attribute is missing.
    #[error("<{element}> has no `{attribute}` attribute (Xface {effect})", effect = if *element == "fdp" { "skips such items" } else { "crashes on this" })]
    MissingAttribute {
        /// The element.
        element: &'static str,
        /// The attribute.
        attribute: &'static str,
    },
    /// A DTD.
    #[error("a DOCTYPE declaration; DTDs are not allowed (no entities are expanded)")]
    Doctype,
    /// An entity reference inside `<indices>`.
    #[error("an entity reference inside <indices>; expected vertex numbers only")]
    EntityInIndices,
}

impl StructureError {
    /// A stable identifier.
    pub fn code(&self) -> &'static str {
        match self {
            StructureError::NoRoot => "no-root",
            StructureError::Missing(_) => "missing-element",
            StructureError::Duplicate(_) => "duplicate-element",
            StructureError::Version(_) => "bad-version",
            StructureError::MissingAttribute { .. } => "missing-attribute",
            StructureError::Doctype => "doctype",
            StructureError::EntityInIndices => "entity-in-indices",
        }
    }
}

/// Which limit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum LimitKind {
    /// Document size.
    #[error("the document is larger than {0} bytes (limit max_bytes)")]
    Bytes(usize),
    /// Nesting depth.
    #[error("elements are nested deeper than {0} (limit max_depth)")]
    Depth(usize),
    /// Element count.
    #[error("more than {0} elements (limit max_elements)")]
    Elements(usize),
    /// Index count.
    #[error("more than {0} vertex indices (limit max_indices)")]
    Indices(usize),
}

/// An edit that cannot be made.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EditError {
    /// No such item, influence or attribute.
    #[error("{0} does not exist in the document")]
    NotFound(String),
}
