//! What `fap-view` adds to [`fap_face::render::Scene`]: the camera and overlay arguments,
//! overlays (feature points with labels, influence zones, frame counter and time code),
//! sheets, and FAP-curve plots.

use fap_face::render::{Camera, Projection, Scene, View};
use fap_format::FapId;
use fap_format::fap::Frame;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, PixmapPaint, Stroke, Transform};

use crate::font;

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
    pub fn camera(&self, t: f64) -> Camera {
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
/// The size is not drawable (0 or too large).
pub fn render(scene: &mut Scene, frame: &Frame, t: f64, look: &Look) -> anyhow::Result<Pixmap> {
    let camera = look.camera(t);
    let mut pixmap = scene.render(frame, &camera)?.clone();
    let proj = scene.projection(&camera);
    for o in &look.overlays {
        match o {
            OverlayArg::Zones => draw_zones(&mut pixmap, scene, &proj),
            OverlayArg::Points => draw_points(&mut pixmap, scene, &proj),
            OverlayArg::Counter => {
                let text = format!("{:05} {}", frame.number, time_code(t));
                let scale = (look.width / 160).clamp(1, 4);
                font::draw(&mut pixmap, &text, 4, 4, scale, [255, 255, 255]);
            }
        }
    }
    Ok(pixmap)
}

/// The bound feature points where the last frame put them, with their names.
fn draw_points(pixmap: &mut Pixmap, scene: &Scene, proj: &Projection) {
    let scale = (pixmap.width() / 320).clamp(1, 3);
    let drawn = scene.positions();
    for p in &scene.face().points {
        let Some(v) = drawn.get(p.mesh).and_then(|m| m.get(p.vertex as usize)) else {
            continue;
        };
        let s = proj.project(*v);
        dot(pixmap, s[0], s[1], 2.5, [255, 220, 40]);
        font::draw(
            pixmap,
            &p.name,
            (s[0] + 3.0) as i32,
            (s[1] - 3.0) as i32,
            scale,
            [255, 240, 120],
        );
    }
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
pub fn time_code(t: f64) -> String {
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

/// Plots FAP values over time (like the paper's Fig. 6): one line per FAP, frames on x,
/// values on y, with a zero line, second ticks, and a legend of FAP numbers in the
/// lines' colours.
///
/// # Errors
/// The size is not drawable.
pub fn plot(
    frames: &[Frame],
    fps: f64,
    faps: &[FapId],
    width: u32,
    height: u32,
) -> anyhow::Result<Pixmap> {
    const COLOURS: [[u8; 3]; 8] = [
        [230, 80, 60],
        [60, 140, 230],
        [60, 170, 80],
        [200, 120, 20],
        [150, 80, 200],
        [20, 160, 170],
        [220, 60, 150],
        [90, 90, 90],
    ];
    let mut pm = Pixmap::new(width, height)
        .ok_or_else(|| anyhow::anyhow!("a {width}x{height} plot cannot be drawn"))?;
    pm.fill(Color::WHITE);
    let (left, right, top, bottom) = (48.0f32, 12.0f32, 28.0f32, 24.0f32);
    let pw = width as f32 - left - right;
    let ph = height as f32 - top - bottom;
    if pw <= 10.0 || ph <= 10.0 {
        anyhow::bail!("a {width}x{height} plot is too small (at least 80x70)");
    }
    let mut lo = 0.0f32;
    let mut hi = 0.0f32;
    for f in frames {
        for fap in faps {
            if let Some(v) = f.get(*fap).filter(|v| v.is_finite()) {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if hi - lo < 1.0 {
        hi = lo + 1.0;
    }
    let pad = (hi - lo) * 0.05;
    let (lo, hi) = (lo - pad, hi + pad);
    let n = frames.len().max(2) as f32 - 1.0;
    let x_of = |i: usize| left + pw * i as f32 / n;
    let y_of = |v: f32| top + ph * (hi - v) / (hi - lo);
    let line = |pm: &mut Pixmap, pts: &[(f32, f32)], rgb: [u8; 3], width: f32| {
        let mut pb = PathBuilder::new();
        for (k, &(x, y)) in pts.iter().enumerate() {
            if k == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        if let Some(path) = pb.finish() {
            let mut paint = Paint::default();
            paint.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
            paint.anti_alias = true;
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            pm.stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
    };
    // Axes, zero line, second ticks.
    line(
        &mut pm,
        &[(left, top), (left, top + ph), (left + pw, top + ph)],
        [0, 0, 0],
        1.0,
    );
    line(
        &mut pm,
        &[(left, y_of(0.0)), (left + pw, y_of(0.0))],
        [190, 190, 190],
        1.0,
    );
    // Ticks at whole seconds of the stream's own time (frame number / fps), so that a
    // plot of `--frames 100..200` is labelled from 4 s, not from 0.
    let first = frames.first().map_or(0.0, |f| f64::from(f.number));
    let (t0, t1) = (
        first / fps,
        (first + frames.len().saturating_sub(1) as f64) / fps,
    );
    for s in (t0.ceil() as u64)..=(t1.floor() as u64) {
        let i = ((s as f64 * fps - first).round().max(0.0)) as usize;
        let x = x_of(i);
        line(
            &mut pm,
            &[(x, top + ph), (x, top + ph + 4.0)],
            [0, 0, 0],
            1.0,
        );
        font::draw(
            &mut pm,
            &format!("{s}"),
            x as i32 - 2,
            (top + ph + 7.0) as i32,
            1,
            [0, 0, 0],
        );
    }
    font::draw(
        &mut pm,
        &format!("{}", hi.round()),
        2,
        top as i32,
        1,
        [0, 0, 0],
    );
    font::draw(
        &mut pm,
        &format!("{}", lo.round()),
        2,
        (top + ph - 6.0) as i32,
        1,
        [0, 0, 0],
    );
    font::draw(&mut pm, "0", 2, y_of(0.0) as i32 - 3, 1, [0, 0, 0]);
    let mut legend_x = left as i32;
    for (k, fap) in faps.iter().enumerate() {
        let rgb = COLOURS[k % COLOURS.len()];
        let pts: Vec<(f32, f32)> = frames
            .iter()
            .enumerate()
            .map(|(i, f)| {
                (
                    x_of(i),
                    y_of(f.get(*fap).filter(|v| v.is_finite()).unwrap_or(0.0)),
                )
            })
            .collect();
        line(&mut pm, &pts, rgb, 2.0);
        let label = format!("{}", fap.number());
        line(
            &mut pm,
            &[(legend_x as f32, 12.0), (legend_x as f32 + 14.0, 12.0)],
            rgb,
            3.0,
        );
        font::draw(&mut pm, &label, legend_x + 18, 8, 2, rgb);
        legend_x += 18 + 10 * label.len() as i32 + 14;
    }
    Ok(pm)
}
