//! Bounds on mesh input, checked before anything grows past them.

/// Limits for mesh files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct MeshLimits {
    /// The largest mesh file, in bytes. Default: 256 MiB (song.WRL is 0.8 MB).
    pub max_bytes: usize,
    /// The most tokens in a VRML file. Default: 50,000,000.
    pub max_tokens: usize,
    /// The deepest node nesting. Default: 64.
    pub max_depth: usize,
    /// The most vertices (or texture coordinates) in one mesh. Default: 16,777,216.
    pub max_vertices: usize,
    /// The most triangles in one OBJ mesh, counted as its faces arrive (a VRML file's are
    /// bounded by `max_tokens`). Default: 33,554,432, two for each vertex allowed.
    pub max_triangles: usize,
    /// The largest texture side, in pixels. Default: 16,384.
    pub max_texture_side: u32,
}

impl Default for MeshLimits {
    fn default() -> Self {
        MeshLimits {
            max_bytes: 256 << 20,
            max_tokens: 50_000_000,
            max_depth: 64,
            max_vertices: 1 << 24,
            max_triangles: 1 << 25,
            max_texture_side: 16_384,
        }
    }
}
