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
}

impl Look {
    /// The camera for a frame at time `t` seconds (the orbit turns with time).
    pub(crate) fn camera(&self, t: f64) -> Camera {
        let view = match self.view {
            ViewArg::Front => View::FRONT,
            ViewArg::Side => View::SIDE,
            ViewArg::ThreeQuarter => View::THREE_QUARTER,
            ViewArg::Orbit => View {
                yaw_deg: (t * 45.0 % 360.0) as f32,
                pitch_deg: 5.0,
            },
        };
        Camera::new(self.width, self.height)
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
    let mut pixmap = scene.render(frame, &camera)?.clone();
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
