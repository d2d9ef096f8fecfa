//! What `fap-view` adds to [`fap_face::render::Scene`]: the camera and overlay arguments,
//! overlays (feature points with labels, influence zones, frame counter and time code),
//! and sheets. Plots are in [`crate::plot`].

use fap_face::render::{Camera, Projection, Scene, View};
use fap_format::fap::Frame;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, PixmapPaint, Transform};

use crate::text;

/// Which camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewArg {
    /// Straight in front.
    Front,
    /// From the face's left.
    Side,
    /// Three-quarter.
    ThreeQuarter,
    /// Turning around the head over the animation (one turn per 8 s).
    Orbit,
}

/// What to draw over the face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OverlayArg {
    /// Bound feature points, with their names.
    Points,
    /// Influence zones (the vertices each feature point moves).
    Zones,
    /// Frame number and time code.
    Counter,
}

/// Rendering settings.
#[derive(Clone, Debug)]
pub struct Look {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Camera.
    pub view: ViewArg,
    /// Overlays.
    pub overlays: Vec<OverlayArg>,
    /// Background colour.
    pub background: [u8; 3],
    /// Anti-aliasing: the face is rendered at this many times the image's size and
    /// averaged down (1: rendered at the size itself). Lowered where the rendered size
    /// would pass [`MAX_RENDERED_SIDE`].
    pub supersample: u32,
}

/// The largest side [`render`] renders at before averaging down.
pub const MAX_RENDERED_SIDE: u32 = 8192;

impl Look {
    /// The anti-aliasing factor used: [`Look::supersample`], at least 1, lowered so that the
    /// rendered size stays within [`MAX_RENDERED_SIDE`].
    fn supersample_factor(&self) -> u32 {
        let side = self.width.max(self.height).max(1);
        self.supersample.clamp(1, (MAX_RENDERED_SIDE / side).max(1))
    }

    /// The camera for a frame at time `t` seconds (the orbit turns with time).
    pub(crate) fn camera(&self, t: f64) -> Camera {
        self.camera_sized(t, self.width, self.height)
    }

    /// [`Look::camera`] for an image `width` × `height`.
    fn camera_sized(&self, t: f64, width: u32, height: u32) -> Camera {
        let view = match self.view {
            ViewArg::Front => View::FRONT,
            ViewArg::Side => View::SIDE,
            ViewArg::ThreeQuarter => View::THREE_QUARTER,
            ViewArg::Orbit => View {
                yaw_deg: (t * 45.0 % 360.0) as f32,
                pitch_deg: 5.0,
            },
        };
        Camera::new(width, height)
            .with_view(view)
            .with_background(self.background)
    }
}

/// Renders `frame` (at time `t` seconds) on `scene` into a new image, with the overlays
/// `look` asks for.
///
/// # Errors
/// The size is not drawable (0 or too large), or an overlay's text could not be drawn.
pub fn render(scene: &mut Scene, frame: &Frame, t: f64, look: &Look) -> anyhow::Result<Pixmap> {
    let camera = look.camera(t);
    let n = look.supersample_factor();
    let mut pixmap = if n > 1 {
        let big = look.camera_sized(t, look.width * n, look.height * n);
        average_down(scene.render(frame, &big)?, n, look.width, look.height)?
    } else {
        scene.render(frame, &camera)?.clone()
    };
    let proj = scene.projection(&camera);
    for o in &look.overlays {
        match o {
            OverlayArg::Zones => draw_zones(&mut pixmap, scene, &proj),
            OverlayArg::Points => draw_points(&mut pixmap, scene, &proj)?,
            OverlayArg::Counter => {
                let counter = format!("{:05} {}", frame.number, time_code(t));
                // A 12th of the width up to 10 px (legible from 128 px wide, and it
                // fits in 64 px at 8), or a 24th once that is more (21 px at 512).
                let size = (look.width / 24)
                    .max((look.width / 12).min(10))
                    .clamp(8, 32);
                text::draw_outlined(&mut pixmap, &[(counter, (4, 4))], size, [255, 255, 255])?;
            }
        }
    }
    Ok(pixmap)
}

/// `big`, `n` times `width` × `height`, averaged down: each pixel the mean of its `n` × `n`
/// block (premultiplied colour, so edges against the background blend as they should).
fn average_down(big: &Pixmap, n: u32, width: u32, height: u32) -> anyhow::Result<Pixmap> {
    let mut out = Pixmap::new(width, height)
        .ok_or_else(|| anyhow::anyhow!("a {width}x{height} image cannot be made"))?;
    let (n, w, big_w) = (n as usize, width as usize, big.width() as usize);
    anyhow::ensure!(
        big_w >= w * n && big.height() as usize >= height as usize * n,
        "the rendered picture is smaller than {n} times the image"
    );
    let area = (n * n) as u32;
    let src = big.data();
    for (y, row) in out.data_mut().chunks_exact_mut(4 * w).enumerate() {
        for (x, px) in row.chunks_exact_mut(4).enumerate() {
            let mut sum = [0u32; 4];
            for dy in 0..n {
                let start = ((y * n + dy) * big_w + x * n) * 4;
                for texel in src[start..start + 4 * n].chunks_exact(4) {
                    for c in 0..4 {
                        sum[c] += u32::from(texel[c]);
                    }
                }
            }
            for c in 0..4 {
                px[c] = ((sum[c] + area / 2) / area) as u8;
            }
        }
    }
    Ok(out)
}

/// The bound feature points where the last frame put them, with their names.
fn draw_points(pixmap: &mut Pixmap, scene: &Scene, proj: &Projection) -> anyhow::Result<()> {
    let size = (pixmap.width() / 40).clamp(8, 16);
    let drawn = scene.positions();
    let mut names = Vec::new();
    for p in &scene.face().points {
        let Some(v) = drawn.get(p.mesh).and_then(|m| m.get(p.vertex as usize)) else {
            continue;
        };
        let s = proj.project(*v);
        dot(pixmap, s[0], s[1], 2.5, [255, 220, 40]);
        names.push((p.name.clone(), ((s[0] + 3.0) as i32, (s[1] - 3.0) as i32)));
    }
    text::draw_outlined(pixmap, &names, size, [255, 240, 120])
}

/// Each feature point's influence zone, a colour a point, where the last frame put it.
fn draw_zones(pixmap: &mut Pixmap, scene: &Scene, proj: &Projection) {
    const COLOURS: [[u8; 3]; 6] = [
        [90, 200, 255],
        [255, 120, 90],
        [120, 255, 120],
        [255, 90, 220],
        [255, 200, 60],
        [160, 130, 255],
    ];
    let drawn = scene.positions();
    for (k, p) in scene.face().points.iter().enumerate() {
        if p.influences.is_empty() {
            continue;
        }
        let Some(m) = drawn.get(p.mesh) else { continue };
        for &v in &p.zone {
            if let Some(q) = m.get(v as usize) {
                let s = proj.project(*q);
                dot(pixmap, s[0], s[1], 1.0, COLOURS[k % COLOURS.len()]);
            }
        }
    }
}

/// `mm:ss.ff` (hundredths).
pub(crate) fn time_code(t: f64) -> String {
    let t = t.max(0.0);
    let m = (t / 60.0).floor();
    let s = t - m * 60.0;
    format!("{:02}:{:05.2}", m as u64, s)
}

fn dot(pixmap: &mut Pixmap, x: f32, y: f32, r: f32, rgb: [u8; 3]) {
    let Some(path) = PathBuilder::from_circle(x, y, r) else {
        return;
    };
    let mut paint = Paint::default();
    paint.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    paint.anti_alias = true;
    pixmap.fill_path(
        &path,
        &paint,
        FillRule::Winding,
        Transform::identity(),
        None,
    );
}

/// Lays images out in a grid of `cols × rows` (row by row).
///
/// # Errors
/// The sheet would be too large.
pub fn sheet(
    tiles: &[Pixmap],
    cols: u32,
    rows: u32,
    background: [u8; 3],
) -> anyhow::Result<Pixmap> {
    let (w, h) = tiles.first().map_or((1, 1), |t| (t.width(), t.height()));
    let mut out = Pixmap::new(w * cols, h * rows)
        .ok_or_else(|| anyhow::anyhow!("a {cols}x{rows} sheet of {w}x{h} images is too large"))?;
    out.fill(Color::from_rgba8(
        background[0],
        background[1],
        background[2],
        255,
    ));
    for (i, t) in tiles.iter().enumerate().take((cols * rows) as usize) {
        let (c, r) = (i as u32 % cols, i as u32 / cols);
        out.draw_pixmap(
            (c * w) as i32,
            (r * h) as i32,
            t.as_ref(),
            &PixmapPaint::default(),
            Transform::identity(),
            None,
        );
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pixmap `w` × `h` whose pixel (x, y) is `f(x, y)` (opaque colours).
    fn pixmap(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Pixmap {
        let mut p = Pixmap::new(w, h).expect("size");
        for (i, px) in p.data_mut().chunks_exact_mut(4).enumerate() {
            let c = f(i as u32 % w, i as u32 / w);
            px.copy_from_slice(&[c[0], c[1], c[2], 255]);
        }
        p
    }

    #[test]
    fn averaging_down_takes_each_block_s_mean() {
        // 4×2 averaged down 2×: the left block is black and white (half grey), the right
        // one a single colour.
        let big = pixmap(4, 2, |x, y| {
            if x < 2 {
                if (x + y) % 2 == 0 { [0; 3] } else { [255; 3] }
            } else {
                [10, 20, 30]
            }
        });
        let small = average_down(&big, 2, 2, 1).expect("averages");
        assert_eq!(small.data(), &[128, 128, 128, 255, 10, 20, 30, 255]);
        // Too small a source is an error, not a panic.
        assert!(average_down(&big, 3, 2, 1).is_err());
    }

    #[test]
    fn the_factor_keeps_the_rendered_size_within_the_limit() {
        let look = |side: u32, supersample: u32| Look {
            width: side,
            height: side / 2,
            view: ViewArg::Front,
            overlays: Vec::new(),
            background: [0; 3],
            supersample,
        };
        assert_eq!(look(512, 2).supersample_factor(), 2);
        assert_eq!(look(512, 0).supersample_factor(), 1);
        assert_eq!(look(3000, 4).supersample_factor(), 2);
        assert_eq!(look(MAX_RENDERED_SIDE, 4).supersample_factor(), 1);
    }
}
