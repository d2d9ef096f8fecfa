//! Why an avatar could not be written or a stream baked.

/// Why an avatar could not be written or a stream baked. Messages never name a file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The face has no mesh with a triangle: there is nothing to export.
    #[error("the face has no mesh with a triangle to export")]
    NoMeshes,
    /// A bake needs the FAP targets ([`super::MorphSet::Faps`]).
    #[error("a baked animation drives the FAP targets: the avatar was made without them")]
    NoFapTargets,
    /// A bake holds no frame.
    #[error("there is no frame to bake")]
    NoFrames,
    /// A frame's time is not after the one before (glTF keyframes must increase), or is
    /// not finite, once written as 32-bit seconds.
    #[error(
        "frame {frame} is at {time_s} s, not after the frame before it once written as 32-bit seconds"
    )]
    TimeNotIncreasing {
        /// The frame's index in the bake, from 0.
        frame: usize,
        /// Its time.
        time_s: f64,
    },
    /// The GLB would be larger than the format's 4 GiB.
    #[error("the GLB would be {bytes} bytes, more than the format's 4 GiB")]
    TooLarge {
        /// Its size.
        bytes: u64,
    },
    /// A texture could not be encoded as PNG.
    #[error("texture {name}: {source}")]
    Texture {
        /// The texture's name, as the mesh gives it.
        name: String,
        /// The encoder's error.
        source: image::ImageError,
    },
    /// The glTF JSON could not be written.
    #[error("the glTF JSON: {0}")]
    Json(#[from] gltf::json::Error),
    /// The GLB container could not be written.
    #[error("the GLB container: {0}")]
    Glb(#[from] gltf::Error),
}
