//! Reading mesh files: VRML97 (`.wrl`, `.WRL`) and OBJ (`.obj`, with the `obj` feature).

#[cfg(feature = "obj")]
pub mod obj;
mod obj_check;
pub mod vrml;
mod vrml_syntax;

use std::path::Path;

use fap_format::Diagnostic;

use crate::error::Error;
use crate::limits::MeshLimits;
use crate::mesh::Mesh;

/// The mesh formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// VRML97.
    Vrml,
    /// Wavefront OBJ.
    Obj,
}

impl Format {
    /// The format of a file by its extension, case-insensitively (Xface accepts `wrl`,
    /// `WRL` and `obj`).
    pub fn from_path(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "wrl" | "vrml" => Some(Format::Vrml),
            "obj" => Some(Format::Obj),
            _ => None,
        }
    }
}

/// Meshes read from a file, and warnings.
#[derive(Debug)]
pub struct Loaded {
    /// The meshes in file order.
    pub meshes: Vec<Mesh>,
    /// What was skipped or ignored.
    pub warnings: Vec<Diagnostic>,
}

/// Fails if the file at `path` is larger than `limits.max_bytes`, before reading it.
pub(crate) fn check_size(path: &Path, limits: MeshLimits) -> Result<(), Error> {
    if std::fs::metadata(path)?.len() > limits.max_bytes as u64 {
        return Err(Error::Limit {
            pos: fap_format::Pos::new(1, 1, 0),
            message: format!(
                "the file is larger than {} bytes (limit max_bytes)",
                limits.max_bytes
            ),
        });
    }
    Ok(())
}

/// Reads the meshes of a file by its extension.
///
/// # Errors
/// An unknown extension, I/O errors, and the format's errors.
pub fn load(path: &Path, limits: MeshLimits) -> Result<Loaded, Error> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("mesh")
        .to_owned();
    match Format::from_path(path) {
        Some(Format::Vrml) => {
            check_size(path, limits)?;
            let bytes = std::fs::read(path)?;
            let text = String::from_utf8_lossy(&bytes);
            let scene = vrml::parse(&text, &name, limits)?;
            Ok(Loaded {
                meshes: scene.meshes,
                warnings: scene.warnings,
            })
        }
        #[cfg(feature = "obj")]
        Some(Format::Obj) => obj::load(path, limits).map(|meshes| Loaded {
            meshes,
            warnings: Vec::new(),
        }),
        #[cfg(not(feature = "obj"))]
        Some(Format::Obj) => Err(Error::obj(
            "OBJ support is not built in (the `obj` feature is off)",
        )),
        None => Err(Error::obj(format!(
            "`{name}` is neither a VRML97 (.wrl) nor an OBJ (.obj) file"
        ))),
    }
}
