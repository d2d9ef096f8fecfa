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
    /// A mesh could not be read or made (OBJ support left out, an unknown mesh format, a
    /// mesh whose indices point nowhere).
    #[error("{message}")]
    Obj {
        /// What failed, ending with the cause's own message when there is a cause.
        message: String,
        /// The cause (the mesh's index error), when there is one.
        #[source]
        source: Option<Cause>,
    },
    /// A texture could not be decoded.
    #[error("{message}")]
    Texture {
        /// What failed, ending with the cause's own message when there is a cause.
        message: String,
        /// The cause (the image decoder's error), when there is one.
        #[source]
        source: Option<Cause>,
    },
    /// The face definition could not be read.
    #[error("{0}")]
    Fdp(#[from] fap_format::fdp::Error),
    /// A glTF head could not be loaded.
    #[cfg(feature = "gltf")]
    #[error("{0}")]
    Gltf(#[from] crate::load::gltf::GlbError),
    /// A mesh the face definition needs could not be loaded.
    #[error("{file}: {source}")]
    Mesh {
        /// The mesh file, as named in the face definition.
        file: String,
        /// Why.
        source: Box<Error>,
    },
}

/// The error of another library that an [`Error`] keeps as its source.
pub type Cause = Box<dyn std::error::Error + Send + Sync + 'static>;

impl Error {
    /// An OBJ error with `message` and no cause.
    pub(crate) fn obj(message: impl Into<String>) -> Error {
        Error::Obj {
            message: message.into(),
            source: None,
        }
    }

    /// An OBJ error: `context`, then the cause's message; the cause is kept as the source.
    #[cfg(feature = "obj")]
    pub(crate) fn obj_caused(
        context: &str,
        cause: impl std::error::Error + Send + Sync + 'static,
    ) -> Error {
        Error::Obj {
            message: format!("{context}{cause}"),
            source: Some(Box::new(cause)),
        }
    }

    /// A texture error with `message` and no cause.
    #[cfg(not(feature = "textures"))]
    pub(crate) fn texture(message: impl Into<String>) -> Error {
        Error::Texture {
            message: message.into(),
            source: None,
        }
    }

    /// A texture error: `context`, then the cause's message; the cause is kept as the
    /// source.
    #[cfg(feature = "textures")]
    pub(crate) fn texture_caused(
        context: &str,
        cause: impl std::error::Error + Send + Sync + 'static,
    ) -> Error {
        Error::Texture {
            message: format!("{context}{cause}"),
            source: Some(Box::new(cause)),
        }
    }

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
