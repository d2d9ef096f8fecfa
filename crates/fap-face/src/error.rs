//! Errors of mesh, texture and face loading. Messages never name the file; callers add it.

use fap_format::Pos;

/// Why a mesh, texture or face could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The mesh text is malformed.
    #[error("{pos}: {message}")]
    Syntax {
        /// Where.
        pos: Pos,
        /// What was expected.
        message: String,
    },
    /// A well-formed file whose content is invalid (an index past the vertex list...).
    #[error("{pos}: {message}")]
    Invalid {
        /// Where.
        pos: Pos,
        /// What.
        message: String,
    },
    /// A feature this reader does not support (VRML PROTO, VRML 1.0...).
    #[error("{pos}: {message}")]
    Unsupported {
        /// Where.
        pos: Pos,
        /// What.
        message: String,
    },
    /// A limit was exceeded.
    #[error("{pos}: {message}")]
    Limit {
        /// Where.
        pos: Pos,
        /// Which limit.
        message: String,
    },
    /// The OBJ reader failed (tobj reports no position).
    #[error("{0}")]
    Obj(String),
    /// A texture could not be decoded.
    #[error("{0}")]
    Texture(String),
    /// The face definition could not be read.
    #[error("{0}")]
    Fdp(#[from] fap_format::fdp::Error),
    /// A mesh the face definition needs could not be loaded.
    #[error("{file}: {source}")]
    Mesh {
        /// The mesh file, as named in the face definition.
        file: String,
        /// Why.
        source: Box<Error>,
    },
}

impl Error {
    /// True if a file could not be read (an I/O error, not invalid content), here or in
    /// the face definition or mesh it came from.
    pub fn is_io(&self) -> bool {
        match self {
            Error::Io(_) | Error::Fdp(fap_format::fdp::Error::Io(_)) => true,
            Error::Mesh { source, .. } => source.is_io(),
            _ => false,
        }
    }

    /// The position, when there is one.
    pub fn pos(&self) -> Option<Pos> {
        match self {
            Error::Syntax { pos, .. }
            | Error::Invalid { pos, .. }
            | Error::Unsupported { pos, .. }
            | Error::Limit { pos, .. } => Some(*pos),
            Error::Fdp(e) => e.pos(),
            _ => None,
        }
    }
}
