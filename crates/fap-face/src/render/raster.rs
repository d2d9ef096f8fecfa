//! The rasteriser: orthographic projection, a depth buffer of its own, back-face culling, Gouraud-interpolated Lambert shading with a key and a fill light,
//! per-mesh colours, and affine texture mapping with alpha testing (texels whose alpha is
//! below [`ALPHA_CUTOFF`] are holes), into a tiny-skia `Pixmap`.
//!
//! Pixels are covered by the top-left rule, so triangles that share an edge leave no seam
//! and cover no pixel twice. Anti-aliasing is not used (tiny-skia's would leave seams
//! between mesh triangles); render larger and scale down to smooth edges.

use glam::{Mat3, Vec3};
use tiny_skia::Pixmap;

use crate::mesh::Mesh;
use crate::texture::{ALPHA_CUTOFF, Texture};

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
    rot: Mat3,
    scale: f32,
    center: Vec3,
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
        // The camera turns by the view's yaw about +y, then its pitch about +x; so the
        // model turns the other way. Viewing along −z after the rotation.
        let rot = Mat3::from_rotation_x(-view.pitch_deg.to_radians())
            * Mat3::from_rotation_y(-view.yaw_deg.to_radians());
        let (lo, hi) = (Vec3::from(bounds.0), Vec3::from(bounds.1));
        let center = (lo + hi) / 2.0;
        // The rotated box's extent along the image's x and y.
        let size = hi - lo;
        let rx = rot.row(0).abs().dot(size).max(1e-6);
        let ry = rot.row(1).abs().dot(size).max(1e-6);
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

    fn rotate(&self, v: [f32; 3]) -> Vec3 {
        self.rot * Vec3::from(v)
    }

    /// Pixel x, pixel y (down), and depth (larger is nearer the viewer).
    pub fn project(&self, p: [f32; 3]) -> [f32; 3] {
        let q = self.rot * (Vec3::from(p) - self.center);
        [
            self.half[0] + q.x * self.scale,
            self.half[1] - q.y * self.scale,
            q.z,
        ]
    }
}

/// The lights: a key from the upper left front and a dimmer fill from the right.
const KEY: Vec3 = Vec3::new(-0.45, 0.55, 0.70);
const FILL: Vec3 = Vec3::new(0.60, 0.10, 0.80);
const AMBIENT: f32 = 0.25;

/// The light on a surface with normal `n` (camera space, unit length).
fn shade(n: Vec3) -> f32 {
    let d = |l: Vec3| n.dot(l.normalize()).max(0.0);
    (AMBIENT + 0.65 * d(KEY) + 0.3 * d(FILL)).min(1.2)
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
    /// Projected vertices and their light, reused from mesh to mesh.
    screen: Vec<[f32; 3]>,
    fixed: Vec<Option<[i64; 2]>>,
    light: Vec<f32>,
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
            screen: Vec::new(),
            fixed: Vec::new(),
            light: Vec::new(),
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
    ///
    /// Triangles are scan-converted in fixed point (1/256 pixel): the edge functions are
    /// exact integers, stepped from pixel to pixel, and each row is cut to the span inside
    /// all three edges, so no pixel outside is visited and shared edges follow the
    /// top-left rule exactly. Depth, light and texture coordinates are interpolated
    /// linearly along the span.
    pub fn draw(
        &mut self,
        mesh: &Mesh,
        positions: &[[f32; 3]],
        normals: &[[f32; 3]],
        texture: Option<&Texture>,
        proj: &Projection,
    ) {
        let (w, h) = (self.pixmap.width() as i64, self.pixmap.height() as i64);
        self.screen.clear();
        self.screen
            .extend(positions.iter().map(|p| proj.project(*p)));
        self.fixed.clear();
        self.fixed.extend(self.screen.iter().map(|p| fixed(*p)));
        self.light.clear();
        self.light.extend(
            normals
                .iter()
                .map(|n| shade(proj.rotate(*n).try_normalize().unwrap_or(Vec3::Z))),
        );
        let tex = texture.filter(|_| {
            mesh.tex_triangles().len() == mesh.triangles().len() && !mesh.texcoords().is_empty()
        });
        let holes = tex.is_some_and(Texture::has_holes);
        let base = mesh.diffuse.map(|c| c.clamp(0.0, 1.0) * 255.0);
        let width = w as usize;
        let pixels = self.pixmap.data_mut();
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let idx = tri.map(|i| i as usize);
            let (Some(a), Some(b), Some(c)) = (
                self.screen.get(idx[0]),
                self.screen.get(idx[1]),
                self.screen.get(idx[2]),
            ) else {
                self.stats.skipped += 1;
                continue;
            };
            let (Some(fa), Some(fb), Some(fc)) =
                (self.fixed[idx[0]], self.fixed[idx[1]], self.fixed[idx[2]])
            else {
                self.stats.skipped += 1;
                continue;
            };
            // Twice the signed area in fixed point (y down): a front face (counter-clockwise
            // in the model) is clockwise on screen, negative here.
            let area = (fb[0] - fa[0]) * (fc[1] - fa[1]) - (fb[1] - fa[1]) * (fc[0] - fa[0]);
            if area >= 0 {
                if area == 0 {
                    self.stats.skipped += 1;
                } else {
                    self.stats.culled += 1;
                }
                continue;
            }
            // The pixels whose centres (x + ½, in fixed point 256·x + 128) can be inside
            // the snapped triangle: ⌈(min − 128) / 256⌉ to ⌊(max − 128) / 256⌋.
            let (lo_x, hi_x) = (fa[0].min(fb[0]).min(fc[0]), fa[0].max(fb[0]).max(fc[0]));
            let (lo_y, hi_y) = (fa[1].min(fb[1]).min(fc[1]), fa[1].max(fb[1]).max(fc[1]));
            let x0 = first_centre(lo_x);
            let x1 = last_centre(hi_x).min(w - 1);
            let y0 = first_centre(lo_y);
            let y1 = last_centre(hi_y).min(h - 1);
            if x0 > x1 || y0 > y1 {
                self.stats.skipped += 1;
                continue;
            }
            self.stats.drawn += 1;
            // The edge opposite each vertex: e0 = b→c, e1 = c→a, e2 = a→b. Each is
            // positive inside, and the three sum to −area everywhere.
            let edges = [Edge::new(fb, fc), Edge::new(fc, fa), Edge::new(fa, fb)];
            let sum = -area as f64;
            let inv_sum = 1.0 / sum;
            let li = idx.map(|i| self.light.get(i).copied().unwrap_or(1.0));
            let uv = tex.map(|_| mesh.tex_triangles()[t].map(|k| mesh.texcoords()[k as usize]));
            // Each attribute is Σ F_i · a_i / sum; its step along x.
            let plane = |vals: [f32; 3]| -> Plane {
                let dx: f64 = (0..3)
                    .map(|k| edges[k].step_x as f64 * f64::from(vals[k]))
                    .sum();
                Plane {
                    vals: vals.map(f64::from),
                    dx: (dx / sum) as f32,
                }
            };
            let z_plane = plane([a[2], b[2], c[2]]);
            let l_plane = plane(li);
            let uv_planes = uv.map(|uv| {
                (
                    plane([uv[0][0], uv[1][0], uv[2][0]]),
                    plane([uv[0][1], uv[1][1], uv[2][1]]),
                )
            });
            let mut row_f = edges.map(|e| e.at(x0, y0));
            for y in y0..=y1 {
                let f = row_f;
                for (r, e) in row_f.iter_mut().zip(&edges) {
                    *r += e.step_y;
                }
                let Some((lo, hi)) = row_span(&f, &edges, x1 - x0) else {
                    continue;
                };
                let at = |k: usize| (f[k] + lo * edges[k].step_x) as f64;
                let fs = [at(0), at(1), at(2)];
                let start = |p: &Plane| {
                    ((fs[0] * p.vals[0] + fs[1] * p.vals[1] + fs[2] * p.vals[2]) * inv_sum) as f32
                };
                let (mut z, mut lum) = (start(&z_plane), start(&l_plane));
                let mut st = uv_planes.as_ref().map(|(s, t)| (start(s), start(t)));
                let row = y as usize * width;
                for x in (x0 + lo) as usize..=(x0 + hi) as usize {
                    let i = row + x;
                    if z > self.depth[i] {
                        let rgb = match (tex, st) {
                            (Some(tx), Some((s, t))) if holes => {
                                let [r, g, b, a] = tx.sample(s, t);
                                (a >= ALPHA_CUTOFF).then(|| [r, g, b].map(f32::from))
                            }
                            (Some(tx), Some((s, t))) => Some(tx.texel(s, t).map(f32::from)),
                            _ => Some(base),
                        };
                        if let Some(rgb) = rgb {
                            self.depth[i] = z;
                            let px = &mut pixels[i * 4..i * 4 + 4];
                            // `as u8` saturates: 0 to 255.
                            px[0] = (rgb[0] * lum) as u8;
                            px[1] = (rgb[1] * lum) as u8;
                            px[2] = (rgb[2] * lum) as u8;
                            px[3] = 255;
                        }
                    }
                    z += z_plane.dx;
                    lum += l_plane.dx;
                    if let (Some((s, t)), Some((ps, pt))) = (st.as_mut(), uv_planes.as_ref()) {
                        *s += ps.dx;
                        *t += pt.dx;
                    }
                }
            }
        }
    }
}

/// The first pixel (at least 0) whose centre is at or right of fixed-point `v`.
fn first_centre(v: i64) -> i64 {
    ((v - HALF + UNIT - 1) >> SHIFT).max(0)
}

/// The last pixel whose centre is at or left of fixed-point `v` (negative when none is).
fn last_centre(v: i64) -> i64 {
    (v - HALF) >> SHIFT
}

/// log2 of [`SUBPIXEL`], one pixel in fixed point, and half a pixel.
const SHIFT: u32 = 8;
const UNIT: i64 = 1 << SHIFT;
const HALF: i64 = UNIT / 2;

/// Fixed-point sub-pixel steps per pixel (8 bits).
const SUBPIXEL: f32 = 256.0;

/// Screen coordinates farther than this from the image (in pixels) are not drawn: the
/// fixed-point edge products then stay far inside `i64`.
const MAX_COORD: f32 = 1.0e6;

/// A projected vertex in fixed point, or `None` when it is not finite or absurdly far.
fn fixed(p: [f32; 3]) -> Option<[i64; 2]> {
    let ok = |v: f32| v.is_finite() && v.abs() <= MAX_COORD;
    // Rounded half away from zero by truncation (one instruction; `round` is a call).
    let round = |v: f32| {
        let t = v * SUBPIXEL;
        (if t >= 0.0 { t + 0.5 } else { t - 0.5 }) as i64
    };
    (ok(p[0]) && ok(p[1]) && p[2].is_finite()).then(|| [round(p[0]), round(p[1])])
}

/// The edge function of the directed edge p→q at pixel centres: positive on the inside of
/// a clockwise (on screen) triangle, exact in fixed point.
#[derive(Clone, Copy, Debug)]
struct Edge {
    /// Its value at the centre of pixel (0, 0).
    origin: i64,
    /// Its change from one pixel to the next along x.
    step_x: i64,
    /// Its change from one row to the next.
    step_y: i64,
    /// 0 for a top or left edge (a pixel centre exactly on it is inside), 1 otherwise.
    bias: i64,
}

impl Edge {
    fn new(p: [i64; 2], q: [i64; 2]) -> Edge {
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let half = (SUBPIXEL / 2.0) as i64;
        // F(P) = dy·(Px − px) − dx·(Py − py), at P = (half, half).
        let origin = dy * (half - p[0]) - dx * (half - p[1]);
        let top_left = (dy == 0 && dx < 0) || dy > 0;
        let unit = SUBPIXEL as i64;
        Edge {
            origin,
            step_x: dy * unit,
            step_y: -dx * unit,
            bias: i64::from(!top_left),
        }
    }

    fn at(&self, x: i64, y: i64) -> i64 {
        self.origin + x * self.step_x + y * self.step_y
    }
}

/// The pixels `x0 + k`, `k` in `0..=last`, of a row inside all three edges, whose values
/// at `x0` are `f`: the `k` with `f[i] + k·step_x ≥ bias` for every edge, as `(lo, hi)`,
/// or `None` when there is none. A triangle is convex, so they are one run: it is found by
/// stepping in from both ends with integer additions (no division; faces are made of
/// small triangles, whose rows are short).
fn row_span(f: &[i64; 3], edges: &[Edge; 3], last: i64) -> Option<(i64, i64)> {
    let step = [edges[0].step_x, edges[1].step_x, edges[2].step_x];
    // Biased so that inside is "all three ≥ 0", i.e. the sign bit of their OR is clear.
    let mut w = [0, 1, 2].map(|i| f[i] - edges[i].bias);
    let mut lo = 0;
    while (w[0] | w[1] | w[2]) < 0 {
        if lo == last {
            return None;
        }
        lo += 1;
        for i in 0..3 {
            w[i] += step[i];
        }
    }
    let mut v = [0, 1, 2].map(|i| f[i] - edges[i].bias + last * step[i]);
    let mut hi = last;
    // Stops at `lo` at the latest, which is inside.
    while (v[0] | v[1] | v[2]) < 0 && hi > lo {
        hi -= 1;
        for i in 0..3 {
            v[i] -= step[i];
        }
    }
    Some((lo, hi))
}

/// A linearly interpolated attribute: its values at the three vertices, and its change
/// from one pixel to the next along x.
struct Plane {
    vals: [f64; 3],
    dx: f32,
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

    /// A cleared 32×32 renderer and the front view of the box (−1, −1, 0)..(1, 1, 1).
    fn renderer_32() -> (Renderer, Projection) {
        let mut r = Renderer::new(32, 32).expect("size");
        r.clear([0, 0, 0]);
        let proj = Projection::fit(
            ([-1.0, -1.0, 0.0], [1.0, 1.0, 1.0]),
            View::FRONT,
            32,
            32,
            0.1,
        );
        (r, proj)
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
        let (mut r, proj) = renderer_32();
        r.draw(&nearm, nearm.positions(), nearm.normals(), None, &proj);
        r.draw(&far, far.positions(), far.normals(), None, &proj);
        let centre = &r.pixmap().data()[(16 * 32 + 16) * 4..(16 * 32 + 16) * 4 + 4];
        assert!(centre[0] > 0 && centre[2] == 0, "{centre:?}");
    }

    /// A textured square whose texture's left half is transparent (alpha 0), in front of
    /// a blue one: through the holes the far square shows (they write no depth either), and
    /// the rest is the texture's red.
    #[test]
    fn texels_below_the_alpha_cutoff_are_holes() {
        let mut near = Mesh::new(
            "n",
            vec![
                [-1.0, -1.0, 1.0],
                [1.0, -1.0, 1.0],
                [1.0, 1.0, 1.0],
                [-1.0, 1.0, 1.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
            vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .expect("valid");
        near.diffuse = [1.0, 1.0, 1.0];
        let mut far = square();
        far.diffuse = [0.0, 0.0, 1.0];
        let holes = Texture::new(2, 1, vec![255, 0, 0, 0, 255, 0, 0, 255]);
        assert!(holes.has_holes());
        assert!(!Texture::new(1, 1, vec![1, 2, 3, 255]).has_holes());
        let (mut r, proj) = renderer_32();
        r.draw(&near, near.positions(), near.normals(), Some(&holes), &proj);
        r.draw(&far, far.positions(), far.normals(), None, &proj);
        let px = |x: usize, y: usize| {
            let i = (y * 32 + x) * 4;
            r.pixmap().data()[i..i + 3].to_vec()
        };
        let (left, right) = (px(10, 16), px(22, 16));
        assert!(
            left[2] > 0 && left[0] == 0,
            "the hole shows the far square: {left:?}"
        );
        assert!(
            right[0] > 0 && right[2] == 0,
            "the opaque half is red: {right:?}"
        );
    }

    type Pixels = Vec<(i64, i64)>;

    /// Pixels of the triangle (fixed-point vertices, clockwise on screen) by the spans,
    /// and by testing every pixel of the box against the three edge functions.
    fn coverage(t: [[i64; 2]; 3], size: i64) -> (Pixels, Pixels) {
        let edges = [
            Edge::new(t[1], t[2]),
            Edge::new(t[2], t[0]),
            Edge::new(t[0], t[1]),
        ];
        let (mut spans, mut brute) = (Vec::new(), Vec::new());
        for y in 0..size {
            let f = edges.map(|e| e.at(0, y));
            if let Some((lo, hi)) = row_span(&f, &edges, size - 1) {
                spans.extend((lo..=hi).map(|x| (x, y)));
            }
            for x in 0..size {
                if edges.iter().all(|e| e.at(x, y) >= e.bias) {
                    brute.push((x, y));
                }
            }
        }
        (spans, brute)
    }

    #[test]
    fn spans_are_exactly_the_pixels_inside_and_shared_edges_split_them() {
        // A deterministic spread of triangles with sub-pixel vertices, in both windings.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % (40 * 256)) as i64 - 4 * 256
        };
        for _ in 0..300 {
            let (a, b, c, d) = (
                [next(), next()],
                [next(), next()],
                [next(), next()],
                [next(), next()],
            );
            let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            if area == 0 {
                continue;
            }
            // Clockwise on screen (negative area), as the renderer draws front faces.
            let (b, c) = if area < 0 { (b, c) } else { (c, b) };
            let (spans, brute) = coverage([a, b, c], 32);
            assert_eq!(spans, brute);
            // A second triangle across edge a–c from b shares that edge: no pixel twice.
            // (b is where (c − a) × (b − a) > 0; d must give < 0, and (a, c, d) is then
            // clockwise on screen.)
            let side = (c[0] - a[0]) * (d[1] - a[1]) - (c[1] - a[1]) * (d[0] - a[0]);
            if side >= 0 {
                continue;
            }
            let (other, _) = coverage([a, c, d], 32);
            assert!(
                other.iter().all(|p| !spans.contains(p)),
                "{a:?} {b:?} {c:?} {d:?}"
            );
        }
    }

    #[test]
    fn bad_sizes_are_errors() {
        assert!(Renderer::new(0, 10).is_err());
    }
}
