//! The rasteriser: orthographic projection, a depth buffer of its own, back-face culling, Gouraud-interpolated Lambert shading with a key and a fill light,
//! per-mesh colours, and affine texture mapping, into a tiny-skia `Pixmap`.
//!
//! Pixels are covered by the top-left rule, so triangles that share an edge leave no seam
//! and cover no pixel twice. Anti-aliasing is not used (tiny-skia's would leave seams
//! between mesh triangles); render larger and scale down to smooth edges.

use tiny_skia::Pixmap;

use crate::mesh::Mesh;
use crate::texture::Texture;

/// Why a renderer could not be made.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("cannot make a {width}×{height} image (zero or too large)")]
pub struct SizeError {
    /// Requested width.
    pub width: u32,
    /// Requested height.
    pub height: u32,
}

/// Where the face is seen from: a rotation about the vertical axis, in degrees (0 = front,
/// 90 = the face's left side, i.e. a profile looking at its left cheek).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Yaw in degrees.
    pub yaw_deg: f32,
    /// Pitch in degrees (positive looks from above).
    pub pitch_deg: f32,
}

impl View {
    /// Straight in front.
    pub const FRONT: View = View {
        yaw_deg: 0.0,
        pitch_deg: 0.0,
    };
    /// From the face's left side.
    pub const SIDE: View = View {
        yaw_deg: 90.0,
        pitch_deg: 0.0,
    };
    /// Three-quarter view.
    pub const THREE_QUARTER: View = View {
        yaw_deg: 35.0,
        pitch_deg: 5.0,
    };
}

/// Maps model coordinates to pixels: a rotation, then a scale and offset that fit given
/// bounds into the image.
#[derive(Clone, Copy, Debug)]
pub struct Projection {
    rot: [[f32; 3]; 3],
    scale: f32,
    center: [f32; 3],
    half: [f32; 2],
}

impl Projection {
    /// A projection that fits the box `(min, max)` into `width × height` pixels with a
    /// margin of `margin` (a fraction of the smaller side) around it, seen from `view`.
    pub fn fit(
        bounds: ([f32; 3], [f32; 3]),
        view: View,
        width: u32,
        height: u32,
        margin: f32,
    ) -> Projection {
        let (y, p) = (view.yaw_deg.to_radians(), view.pitch_deg.to_radians());
        let (sy, cy) = y.sin_cos();
        let (sp, cp) = p.sin_cos();
        // Yaw about +y, then pitch about +x. Viewing along −z after the rotation.
        let rot = [
            [cy, 0.0, -sy],
            [sp * sy, cp, sp * cy],
            [cp * sy, -sp, cp * cy],
        ];
        let (lo, hi) = bounds;
        let center = [
            (lo[0] + hi[0]) / 2.0,
            (lo[1] + hi[1]) / 2.0,
            (lo[2] + hi[2]) / 2.0,
        ];
        // The rotated box's extent: the radius of the box bounds it in every view.
        let size = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        let rx = (0..3)
            .map(|k| rot[0][k].abs() * size[k])
            .sum::<f32>()
            .max(1e-6);
        let ry = (0..3)
            .map(|k| rot[1][k].abs() * size[k])
            .sum::<f32>()
            .max(1e-6);
        let (w, h) = (width as f32, height as f32);
        let usable = 1.0 - 2.0 * margin.clamp(0.0, 0.45);
        let scale = (w * usable / rx).min(h * usable / ry);
        Projection {
            rot,
            scale,
            center,
            half: [w / 2.0, h / 2.0],
        }
    }

    fn rotate(&self, v: [f32; 3]) -> [f32; 3] {
        let r = &self.rot;
        [
            r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
            r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
            r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
        ]
    }

    /// Pixel x, pixel y (down), and depth (larger is nearer the viewer).
    pub fn project(&self, p: [f32; 3]) -> [f32; 3] {
        let q = self.rotate([
            p[0] - self.center[0],
            p[1] - self.center[1],
            p[2] - self.center[2],
        ]);
        [
            self.half[0] + q[0] * self.scale,
            self.half[1] - q[1] * self.scale,
            q[2],
        ]
    }
}

/// The lights: a key from the upper left front and a dimmer fill from the right.
const KEY: [f32; 3] = [-0.45, 0.55, 0.70];
const FILL: [f32; 3] = [0.60, 0.10, 0.80];
const AMBIENT: f32 = 0.25;

fn normalized(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l > 0.0 {
        [v[0] / l, v[1] / l, v[2] / l]
    } else {
        [0.0, 0.0, 1.0]
    }
}

fn shade(n: [f32; 3]) -> f32 {
    let (k, f) = (normalized(KEY), normalized(FILL));
    let d = |l: [f32; 3]| (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]).max(0.0);
    (AMBIENT + 0.65 * d(k) + 0.3 * d(f)).min(1.2)
}

/// Counters of what the last frame skipped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Triangles drawn.
    pub drawn: usize,
    /// Triangles facing away.
    pub culled: usize,
    /// Triangles with a non-finite or degenerate projection, or fully outside.
    pub skipped: usize,
}

/// A renderer with its colour and depth buffers, reused frame after frame.
pub struct Renderer {
    pixmap: Pixmap,
    depth: Vec<f32>,
    /// What the frames drawn since the last [`Renderer::clear`] skipped.
    pub stats: Stats,
}

impl Renderer {
    /// A renderer for `width × height` images.
    ///
    /// # Errors
    /// A zero size, or one too large for tiny-skia.
    pub fn new(width: u32, height: u32) -> Result<Renderer, SizeError> {
        let pixmap = Pixmap::new(width, height).ok_or(SizeError { width, height })?;
        let n = (width as usize)
            .checked_mul(height as usize)
            .ok_or(SizeError { width, height })?;
        Ok(Renderer {
            pixmap,
            depth: vec![f32::NEG_INFINITY; n],
            stats: Stats::default(),
        })
    }

    /// Fills the image with an opaque colour and resets the depth buffer and counters.
    pub fn clear(&mut self, rgb: [u8; 3]) {
        for px in self.pixmap.data_mut().chunks_exact_mut(4) {
            px.copy_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
        }
        self.depth.fill(f32::NEG_INFINITY);
        self.stats = Stats::default();
    }

    /// The image.
    pub fn pixmap(&self) -> &Pixmap {
        &self.pixmap
    }

    /// Draws `mesh` with these vertex `positions` (the mesh's own or deformed ones, same
    /// count) and `normals`, coloured by the texture when given, else by `mesh.diffuse`.
    /// Vertices beyond the given slices are skipped.
    pub fn draw(
        &mut self,
        mesh: &Mesh,
        positions: &[[f32; 3]],
        normals: &[[f32; 3]],
        texture: Option<&Texture>,
        proj: &Projection,
    ) {
        let (w, h) = (self.pixmap.width() as i64, self.pixmap.height() as i64);
        let screen: Vec<[f32; 3]> = positions.iter().map(|p| proj.project(*p)).collect();
        let light: Vec<f32> = normals
            .iter()
            .map(|n| shade(normalized(proj.rotate(*n))))
            .collect();
        let tex = texture.filter(|_| {
            mesh.tex_triangles().len() == mesh.triangles().len() && !mesh.texcoords().is_empty()
        });
        let base = mesh.diffuse.map(|c| c.clamp(0.0, 1.0) * 255.0);
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let idx = tri.map(|i| i as usize);
            let (Some(a), Some(b), Some(c)) =
                (screen.get(idx[0]), screen.get(idx[1]), screen.get(idx[2]))
            else {
                self.stats.skipped += 1;
                continue;
            };
            if !(a.iter().chain(b).chain(c).all(|v| v.is_finite())) {
                self.stats.skipped += 1;
                continue;
            }
            // Signed area in screen space (y down): counter-clockwise in the model is
            // clockwise on screen, i.e. negative area here, for a front face.
            let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            if area >= 0.0 {
                if area == 0.0 {
                    self.stats.skipped += 1;
                } else {
                    self.stats.culled += 1;
                }
                continue;
            }
            let x0 = a[0].min(b[0]).min(c[0]).floor().max(0.0) as i64;
            let x1 = (a[0].max(b[0]).max(c[0]).ceil() as i64).min(w - 1);
            let y0 = a[1].min(b[1]).min(c[1]).floor().max(0.0) as i64;
            let y1 = (a[1].max(b[1]).max(c[1]).ceil() as i64).min(h - 1);
            if x0 > x1 || y0 > y1 {
                self.stats.skipped += 1;
                continue;
            }
            self.stats.drawn += 1;
            let li = idx.map(|i| light.get(i).copied().unwrap_or(1.0));
            let uv = tex.map(|_| mesh.tex_triangles()[t].map(|k| mesh.texcoords()[k as usize]));
            // Edge functions, oriented so that inside is positive (area < 0).
            let edge = |p: &[f32; 3], q: &[f32; 3], x: f32, y: f32| {
                (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0])
            };
            // Top-left rule: on an edge, a pixel belongs to the triangle only for top or
            // left edges (screen y down, clockwise winding).
            let top_left = |p: &[f32; 3], q: &[f32; 3]| {
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                (dy == 0.0 && dx < 0.0) || dy > 0.0
            };
            let (tl0, tl1, tl2) = (top_left(b, c), top_left(c, a), top_left(a, b));
            let inv = 1.0 / area;
            let width = w as usize;
            for y in y0..=y1 {
                let py = y as f32 + 0.5;
                for x in x0..=x1 {
                    let px = x as f32 + 0.5;
                    let w0 = -edge(b, c, px, py);
                    let w1 = -edge(c, a, px, py);
                    let w2 = -edge(a, b, px, py);
                    let inside = |v: f32, tl: bool| v > 0.0 || (v == 0.0 && tl);
                    if !(inside(w0, tl0) && inside(w1, tl1) && inside(w2, tl2)) {
                        continue;
                    }
                    let (l0, l1, l2) = (w0 * -inv, w1 * -inv, w2 * -inv);
                    let z = l0 * a[2] + l1 * b[2] + l2 * c[2];
                    let i = y as usize * width + x as usize;
                    if z <= self.depth[i] {
                        continue;
                    }
                    self.depth[i] = z;
                    let lum = l0 * li[0] + l1 * li[1] + l2 * li[2];
                    let rgb = match (tex, uv) {
                        (Some(tx), Some(uv)) => {
                            let s = l0 * uv[0][0] + l1 * uv[1][0] + l2 * uv[2][0];
                            let tt = l0 * uv[0][1] + l1 * uv[1][1] + l2 * uv[2][1];
                            let p = tx.sample(s, tt);
                            [f32::from(p[0]), f32::from(p[1]), f32::from(p[2])]
                        }
                        _ => base,
                    };
                    let px = &mut self.pixmap.data_mut()[i * 4..i * 4 + 4];
                    for k in 0..3 {
                        px[k] = (rgb[k] * lum).clamp(0.0, 255.0) as u8;
                    }
                    px[3] = 255;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Mesh {
        let p = vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ];
        Mesh::new("sq", p, vec![[0, 1, 2], [0, 2, 3]], vec![], vec![]).expect("valid")
    }

    #[test]
    fn two_triangles_cover_the_square_with_no_seam_and_no_overlap() {
        let m = square();
        let mut r = Renderer::new(64, 64).expect("size");
        r.clear([0, 0, 0]);
        let proj = Projection::fit(m.bounds().expect("bounds"), View::FRONT, 64, 64, 0.25);
        r.draw(&m, m.positions(), m.normals(), None, &proj);
        assert_eq!(
            r.stats,
            Stats {
                drawn: 2,
                culled: 0,
                skipped: 0
            }
        );
        let lit = r
            .pixmap()
            .data()
            .chunks_exact(4)
            .filter(|p| p[0] > 0)
            .count();
        assert_eq!(
            lit,
            32 * 32,
            "exactly the 32×32 pixel square, no gap on the diagonal"
        );
        // Seen from behind, both triangles are culled.
        let mut back = Renderer::new(64, 64).expect("size");
        back.clear([0, 0, 0]);
        let behind = Projection::fit(
            m.bounds().expect("bounds"),
            View {
                yaw_deg: 180.0,
                pitch_deg: 0.0,
            },
            64,
            64,
            0.25,
        );
        back.draw(&m, m.positions(), m.normals(), None, &behind);
        assert_eq!(back.stats.culled, 2);
    }

    #[test]
    fn the_nearer_surface_wins() {
        let near = Mesh::new(
            "n",
            vec![[-1.0, -1.0, 1.0], [1.0, -1.0, 1.0], [0.0, 1.0, 1.0]],
            vec![[0, 1, 2]],
            vec![],
            vec![],
        )
        .expect("valid");
        let mut far = Mesh::new(
            "f",
            vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
            vec![],
            vec![],
        )
        .expect("valid");
        far.diffuse = [0.0, 0.0, 1.0];
        let mut nearm = near;
        nearm.diffuse = [1.0, 0.0, 0.0];
        let mut r = Renderer::new(32, 32).expect("size");
        r.clear([0, 0, 0]);
        let proj = Projection::fit(
            ([-1.0, -1.0, 0.0], [1.0, 1.0, 1.0]),
            View::FRONT,
            32,
            32,
            0.1,
        );
        r.draw(&nearm, nearm.positions(), nearm.normals(), None, &proj);
        r.draw(&far, far.positions(), far.normals(), None, &proj);
        let centre = &r.pixmap().data()[(16 * 32 + 16) * 4..(16 * 32 + 16) * 4 + 4];
        assert!(centre[0] > 0 && centre[2] == 0, "{centre:?}");
    }

    #[test]
    fn bad_sizes_are_errors() {
        assert!(Renderer::new(0, 10).is_err());
    }
}
