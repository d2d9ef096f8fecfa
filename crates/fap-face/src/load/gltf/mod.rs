//! glTF 2.0 heads (`.glb`, and `.gltf` whose buffers are `data:` URIs) with morph targets
//! named for ARKit's blendshapes, the Oculus visemes or VRM's expressions, loaded for
//! FAP-driven rendering.
//!
//! - [`open`] / [`from_slice`]: the file into a [`Head`]: every triangle primitive of every
//!   mesh in the default scene, placed by its node's world transform (the whole hierarchy,
//!   TRS or matrix), with its base-colour texture and its morph targets' displacements.
//! - [`Head::into_face`]: the [`Face`] to render and the [`MorphRig`] that turns FAP frames
//!   into morph-target weights through `fap_format::rig` (FAP -> ARKit, Oculus, VRM), plus
//!   head and eye rotations.
//!
//! Target names come from `mesh.extras.targetNames` (three.js and Blender), else from the
//! primitive's extras; VRM 0.x `blendShapeMaster` groups and VRM 1.0 `VRMC_vrm`
//! expressions bind targets to expressions by index. Nothing is trusted: the GLB chunks,
//! every buffer, view and accessor range are checked against the real bytes before
//! anything is allocated, and a bad file is a [`GlbError`] with its [`Kind`] and JSON path.
//!
//! Not read: skins (a skinned mesh is drawn in its bind pose), external files, JPEG images
//! (the textures feature decodes PNG, TGA and BMP), quantized (integer) positions and
//! morph targets, and materials beyond the base colour.

mod accessor;
mod build;
pub(crate) mod container;
mod error;
mod names;
mod rig;
mod vrm;

use std::path::Path;

use fap_format::fdp::{Document, FdpBuilder};
use fap_format::{Diagnostic, Pos, Severity};

pub use error::{GlbError, Kind};
pub use names::{SHAPES, Shape};
pub use rig::{EmotionReader, Family, MorphRig};

use crate::face::Face;
use crate::limits::MeshLimits;
use crate::mesh::Mesh;
use crate::texture::Texture;

/// How to load a glTF head.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct GlbOptions {
    /// File size, vertices per primitive, node depth and texture size.
    /// Default: [`MeshLimits::default`].
    pub limits: MeshLimits,
    /// The most vertices, triangle corners and morph-target displacements read from the
    /// whole file (each node that draws a mesh counts it again), which bounds the memory a
    /// file whose accessors or meshes are shared can make the loader use.
    /// Default: 16,777,216 (a 20,000-vertex head with 52 dense targets reads 1,060,000).
    pub max_elements: usize,
    /// Decode the base-colour textures. Default: true.
    pub textures: bool,
}

impl Default for GlbOptions {
    fn default() -> Self {
        GlbOptions {
            limits: MeshLimits::default(),
            max_elements: 1 << 24,
            textures: true,
        }
    }
}

impl GlbOptions {
    /// Sets the limits.
    #[must_use]
    pub fn limits(mut self, limits: MeshLimits) -> GlbOptions {
        self.limits = limits;
        self
    }

    /// Sets the most elements read from the whole file.
    #[must_use]
    pub fn max_elements(mut self, n: usize) -> GlbOptions {
        self.max_elements = n;
        self
    }

    /// Sets whether textures are decoded.
    #[must_use]
    pub fn textures(mut self, on: bool) -> GlbOptions {
        self.textures = on;
        self
    }
}

/// One morph target of a mesh, with what drives it.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Its name, when the file gives one.
    pub name: Option<String>,
    /// The rig shapes that drive it, each with its weight (1 for a target named for the
    /// shape; a VRM bind's weight otherwise).
    pub drivers: Vec<(Shape, f32)>,
    /// The vertices it moves, ascending.
    pub indices: Vec<u32>,
    /// How far at weight 1, in the head's world space (the node's transform applied).
    pub deltas: Vec<[f32; 3]>,
}

/// Where a mesh of a [`Head`] comes from in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Source {
    /// The node that draws it (`nodes[node]`).
    pub node: usize,
    /// Its glTF mesh (`meshes[mesh]`).
    pub mesh: usize,
    /// Its primitive in that mesh.
    pub primitive: usize,
}

/// A loaded glTF head.
#[derive(Clone, Debug)]
pub struct Head {
    /// One mesh per triangle primitive, in world space, in the order of the scene's nodes.
    pub meshes: Vec<Mesh>,
    /// Each mesh's decoded base-colour texture.
    pub textures: Vec<Option<Texture>>,
    /// Each mesh's morph targets.
    pub targets: Vec<Vec<Target>>,
    /// The meshes of the left and right eye (under a node whose name says so: `EyeLeft`,
    /// `eye_L`, `LeftEye`...).
    pub eyes: [Vec<usize>; 2],
    /// Where each eye turns about.
    pub eye_pivots: [Option<[f32; 3]>; 2],
    /// Where the head turns about (FAPs 48-50): the origin of a node named `Head`, else
    /// the middle of the bottom of the head's bounds.
    pub head_pivot: [f32; 3],
    /// Where each mesh comes from in the file, one per mesh.
    pub sources: Vec<Source>,
    /// The first node named `Head` (any case), in the order the scene is walked.
    pub head_node: Option<usize>,
    /// For each eye, the nodes whose name first says it on their path from the scene's
    /// roots (the meshes under them are that eye's).
    pub eye_nodes: [Vec<usize>; 2],
    /// What was skipped or approximated (a line each).
    pub warnings: Vec<String>,
}

/// Loads the glTF head at `path` (`.glb`, or `.gltf` with `data:` URIs).
///
/// # Errors
/// The file cannot be read ([`crate::Error::Io`]), is larger than `opts.limits.max_bytes`,
/// or is not a head this reader can drive ([`crate::Error::Gltf`]).
pub fn open(path: &Path, opts: GlbOptions) -> Result<Head, crate::Error> {
    let bytes = read_file(path, opts.limits.max_bytes)?;
    Ok(from_slice(&bytes, opts)?)
}

/// Reads a glTF file whole, at most `max` bytes, counting them as they come
/// ([`crate::load::read_bounded`], NUL bytes kept: a GLB has them).
pub(crate) fn read_file(path: &Path, max: usize) -> Result<Vec<u8>, crate::Error> {
    use crate::load::BoundedReadError;
    crate::load::read_bounded(path, max, false).map_err(|e| match e {
        BoundedReadError::Io(e) => e.into(),
        // `Nul` comes only when NUL bytes are refused, and here they are kept.
        BoundedReadError::TooLarge | BoundedReadError::Nul(_) => GlbError::new(
            Kind::Limit,
            format!("the file is larger than {max} bytes (limit max_bytes)"),
        )
        .into(),
    })
}

/// Loads a glTF head from its bytes: a GLB file, or glTF JSON whose buffers are `data:`
/// URIs.
///
/// # Errors
/// See [`Kind`]: a truncated file, the wrong magic, malformed or invalid JSON, a range past
/// the data, primitives of one mesh with different numbers of morph targets, a value that
/// is not finite, a limit, or no morph target that a rig shape could drive.
pub fn from_slice(bytes: &[u8], opts: GlbOptions) -> Result<Head, GlbError> {
    from_slice_with_document(bytes, opts).map(|(head, _)| head)
}

/// [`from_slice`], and the validated document the head was read from (for a bake onto the
/// head, which reads the same nodes, so that the file is parsed once).
pub(crate) fn from_slice_with_document(
    bytes: &[u8],
    opts: GlbOptions,
) -> Result<(Head, gltf::Document), GlbError> {
    let (json, bin) = if container::is_glb(bytes) {
        let c = container::split(bytes)?;
        (c.json, c.bin)
    } else if bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{') {
        (bytes, None)
    } else {
        let start = String::from_utf8_lossy(&bytes[..bytes.len().min(4)]).into_owned();
        return Err(GlbError::new(
            Kind::Magic,
            format!(
                "the file starts with {start:?}: not a GLB file (whose magic is \"glTF\") nor glTF JSON"
            ),
        ));
    };
    let root = gltf::json::Root::from_slice(json).map_err(|e| {
        GlbError::new(
            Kind::Json,
            format!(
                "the glTF JSON is malformed at line {} column {}: {e}",
                e.line(),
                e.column()
            ),
        )
    })?;
    references(&root)?;
    let doc = gltf::Document::from_json(root).map_err(|e| match e {
        gltf::Error::Validation(list) => {
            let shown: Vec<String> = list
                .iter()
                .take(3)
                .map(|(path, err)| format!("{path}: {err}"))
                .collect();
            let more = list.len().saturating_sub(3);
            GlbError::new(
                Kind::Invalid,
                format!(
                    "the document is not valid glTF 2.0: {}{}",
                    shown.join("; "),
                    if more > 0 {
                        format!(" (and {more} more)")
                    } else {
                        String::new()
                    }
                ),
            )
        }
        other => GlbError::new(Kind::Json, other.to_string()),
    })?;
    let buffers = accessor::Buffers::resolve(&doc, bin)?;
    let binds = vrm::binds(json, &doc);
    let head = build::head(&doc, &buffers, &binds, opts)?;
    Ok((head, doc))
}

/// Checks what the gltf crate (1.4.1) takes for granted and panics on, before it validates
/// the document (both found by the glb_load fuzz target): every accessor a primitive names
/// exists (its check of POSITION's bounds indexes the list unguarded), and every image has
/// a buffer view with a MIME type, or a URI (`Image::source` unwraps them).
fn references(root: &gltf::json::Root) -> Result<(), GlbError> {
    for (i, image) in root.images.iter().enumerate() {
        let stored = match &image.buffer_view {
            Some(view) => view.value() < root.buffer_views.len() && image.mime_type.is_some(),
            None => image.uri.is_some(),
        };
        if !stored {
            return Err(GlbError::at(
                Kind::Invalid,
                format!("images[{i}]"),
                "an image needs a bufferView that exists and a mimeType, or a uri".to_owned(),
            ));
        }
    }
    let count = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let named = prim.attributes.values().chain(prim.indices.as_ref()).chain(
                prim.targets
                    .iter()
                    .flatten()
                    .flat_map(|t| t.positions.iter().chain(&t.normals).chain(&t.tangents)),
            );
            for index in named {
                if index.value() >= count {
                    return Err(GlbError::at(
                        Kind::Range,
                        format!("meshes[{m}].primitives[{p}]"),
                        format!("names accessor {}, but the file has {count}", index.value()),
                    ));
                }
            }
        }
    }
    Ok(())
}

impl Head {
    /// The shapes some target of the head answers to, sorted.
    pub fn shapes(&self) -> Vec<Shape> {
        let mut s: Vec<Shape> = self
            .targets
            .iter()
            .flatten()
            .flat_map(|t| t.drivers.iter().map(|d| d.0))
            .collect();
        s.sort_unstable();
        s.dedup();
        s
    }

    /// The face to render (its meshes and textures; no feature points) and the rig that
    /// drives its morph targets.
    ///
    /// # Errors
    /// None in practice: the face definition made for the head always parses; a failure
    /// would be a [`crate::Error::Fdp`].
    pub fn into_face(mut self) -> Result<(Face, MorphRig), crate::Error> {
        let rig = MorphRig::take(&mut self);
        let mut builder = FdpBuilder::new();
        for m in &self.meshes {
            builder = builder.rest_mesh(m.name(), "glb");
        }
        let document = Document::from_fdp(&builder.build(), fap_format::fdp::XFACEED_TITLE)?;
        let diagnostics = self
            .warnings
            .iter()
            .map(|w| Diagnostic {
                severity: Severity::Warning,
                pos: Pos::default(),
                code: "gltf",
                message: w.clone(),
            })
            .collect();
        let face = Face::from_parts(document, self.meshes, self.textures, diagnostics)?;
        Ok((face, rig))
    }
}
