//! A CPU software renderer for faces, into a tiny-skia `Pixmap`.
//!
//! - [`Scene`]: a face ready to show FAP frames. It deforms every mesh (after the
//!   standard's left/right and inner/outer fill), recomputes normals and draws the result
//!   seen by a [`Camera`], reusing its buffers from frame to frame. This is the API to use.
//! - [`Renderer`]: the rasteriser under it (orthographic [`Projection`], depth buffer,
//!   back-face culling, Gouraud-interpolated Lambert shading with a key and a fill light,
//!   per-mesh colours, affine texture mapping), for callers that deform meshes themselves.
//!
//! Pixels are covered by the top-left rule, so triangles that share an edge leave no seam
//! and cover no pixel twice. Anti-aliasing is not used (tiny-skia's would leave seams
//! between mesh triangles); render larger and scale down to smooth edges.

mod raster;
mod scene;

pub use raster::{Projection, Renderer, SizeError, Stats, View};
pub use scene::{Camera, Scene};
