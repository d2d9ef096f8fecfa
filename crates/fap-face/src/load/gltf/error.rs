//! Why a glTF head could not be loaded.

/// What is wrong with a glTF file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Kind {
    /// The file ends before what its header or a chunk declares.
    Truncated,
    /// Not a GLB file: the first four bytes are not `glTF` (and it is not glTF JSON).
    Magic,
    /// The JSON is malformed, or not a glTF document.
    Json,
    /// The document breaks a rule of glTF 2.0 (an index out of range, a bad value).
    Invalid,
    /// An accessor, buffer view or buffer reaches past the bytes really there.
    Range,
    /// The primitives of a mesh have different numbers of morph targets.
    TargetCount,
    /// A position, morph target or transform is not finite.
    NonFinite,
    /// The head has no morph target at all: nothing could drive it.
    NoTargets,
    /// Valid glTF this reader does not read (external files, a component type for
    /// positions other than float...).
    Unsupported,
    /// A limit was exceeded.
    Limit,
}

/// Why a glTF head could not be loaded: what, and where in the document (a JSON path such
/// as `meshes[0].primitives[1]`, when there is one). Messages never name the file; the
/// caller adds it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}{message}", .path.as_ref().map(|p| format!("{p}: ")).unwrap_or_default())]
pub struct GlbError {
    kind: Kind,
    path: Option<String>,
    message: String,
}

impl GlbError {
    /// An error of `kind`.
    pub(crate) fn new(kind: Kind, message: String) -> GlbError {
        GlbError {
            kind,
            path: None,
            message,
        }
    }

    /// An error of `kind` at a JSON path.
    pub(crate) fn at(kind: Kind, path: impl Into<String>, message: String) -> GlbError {
        GlbError {
            kind,
            path: Some(path.into()),
            message,
        }
    }

    /// What is wrong.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// Where in the document, as a JSON path (`accessors[3]`), when known.
    pub fn path(&self) -> Option<&str> {
        self.path.as_deref()
    }

    /// What was expected.
    pub fn message(&self) -> &str {
        &self.message
    }
}
