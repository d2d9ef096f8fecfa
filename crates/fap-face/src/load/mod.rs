//! Reading mesh files: VRML97 (`.wrl`, `.WRL`) and OBJ (`.obj`, with the `obj` feature), and
//! glTF heads with morph targets ([`gltf`], with the `gltf` feature).

#[cfg(feature = "gltf")]
pub mod gltf;
#[cfg(feature = "obj")]
mod mtl;
#[cfg(feature = "obj")]
pub mod obj;
#[cfg(feature = "obj")]
mod obj_syntax;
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

/// Why [`read_bounded`] stopped before the end of the file.
#[derive(Debug)]
pub(crate) enum BoundedReadError {
    /// The file could not be opened or read.
    Io(std::io::Error),
    /// The file has more bytes than the bound.
    TooLarge,
    /// A NUL byte (only when they are refused), after these bytes.
    Nul(Vec<u8>),
}

/// Reads the file at `path` whole, up to `max` bytes: the bytes are counted as they come,
/// so a file whose size says nothing (a device such as `/dev/zero`, a FIFO, a file that
/// grows) is bounded too. With `refuse_nul`, a NUL byte ends the reading at once, so binary
/// data (or a link to `/dev/zero`) is refused without being held.
///
/// The one reader of whole files under a size bound: the text meshes ([`read_mesh_text`])
/// and the glTF heads map its errors to their own.
///
/// # Errors
/// I/O errors, more than `max` bytes, or (with `refuse_nul`) a NUL byte.
pub(crate) fn read_bounded(
    path: &Path,
    max: usize,
    refuse_nul: bool,
) -> Result<Vec<u8>, BoundedReadError> {
    use std::io::Read as _;
    const CHUNK: usize = 64 * 1024;
    let mut file = std::fs::File::open(path).map_err(BoundedReadError::Io)?;
    let mut bytes = Vec::new();
    let mut chunk = vec![0u8; CHUNK];
    loop {
        let n = match file.read(&mut chunk) {
            Ok(0) => return Ok(bytes),
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(BoundedReadError::Io(e)),
        };
        if refuse_nul && let Some(k) = chunk[..n].iter().position(|&b| b == 0) {
            bytes.extend_from_slice(&chunk[..k]);
            return Err(BoundedReadError::Nul(bytes));
        }
        if bytes.len() + n > max {
            return Err(BoundedReadError::TooLarge);
        }
        bytes.extend_from_slice(&chunk[..n]);
    }
}

/// Reads the mesh text file at `path` whole, up to `limits.max_bytes` ([`read_bounded`]). A
/// NUL byte ends the reading at once: no mesh text has one.
///
/// # Errors
/// I/O errors, more than `limits.max_bytes` bytes ([`Error::Limit`]), or a NUL byte
/// ([`Error::Syntax`], at its line and column).
pub(crate) fn read_mesh_text(path: &Path, limits: MeshLimits) -> Result<Vec<u8>, Error> {
    let max = limits.max_bytes;
    read_bounded(path, max, true).map_err(|e| match e {
        BoundedReadError::Io(e) => e.into(),
        BoundedReadError::TooLarge => Error::Limit {
            pos: fap_format::Pos::new(1, 1, 0),
            message: format!("the file is larger than {max} bytes (limit max_bytes)"),
        },
        BoundedReadError::Nul(before) => {
            let text = String::from_utf8_lossy(&before);
            Error::Syntax {
                pos: fap_format::pos::position_of(&text, text.len()),
                message: "binary data (a NUL byte): not a mesh file".to_owned(),
            }
        }
    })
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
            let bytes = read_mesh_text(path, limits)?;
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
