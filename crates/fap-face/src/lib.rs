//! Faces: meshes (VRML97 as Xface and 3ds Max write it, OBJ), textures, and faces bound to
//! their MPEG-4 face definition (`.fdp`).
//!
//! - [`Mesh`]: a triangle mesh with validated indices, per-corner texture coordinates,
//!   texture name and colour.
//! - [`load`]: reading `.wrl` (a VRML97 reader) and `.obj` (an OBJ and MTL reader), both
//!   with line and column errors; with the feature `gltf`, glTF heads whose ARKit, Oculus or
//!   VRM morph targets FAP frames drive (`load::gltf`, rendered by `render::Scene::with_rig`).
//! - [`texture`]: TGA, BMP and PNG images.
//! - [`Face`]: an `.fdp` with its Rest meshes loaded and every feature point bound to a
//!   vertex and an influence zone, with FAPU from the file or derived from the points.
//! - [`deform`]: FAP-driven deformation (Xface raised cosine, the paper's lip RBF, eye and
//!   head rotations).
//! - [`render`] (feature `render`): a CPU software renderer on tiny-skia.
//! - [`avatar`] (feature `gltf`): a face as a glTF 2.0 avatar (GLB) with ARKit, Oculus and
//!   FAP morph targets, and streams baked into its animation.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

#[cfg(feature = "gltf")]
pub mod avatar;
pub mod builtin;
pub mod deform;
pub mod error;
pub mod export;
pub mod face;
pub mod inspect;
pub mod limits;
pub mod load;
pub mod mesh;
#[cfg(feature = "render")]
pub mod render;
mod smoothstep;
mod sphere;
pub mod texture;

pub use error::Error;
pub use face::{BoundPoint, Face, FapuSource, LoadOptions};
pub use limits::MeshLimits;
pub use mesh::Mesh;
