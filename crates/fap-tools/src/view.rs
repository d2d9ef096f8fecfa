//! Rendering FAP frames on a face for `fap-view`: deformation (after the standard's
//! left/right and inner/outer fill), cameras, overlays (feature points with labels,
//! influence zones, frame counter and time code), sheets, and FAP-curve plots.

use fap_face::Face;
use fap_face::deform::{DeformOptions, Deformer};
use fap_face::mesh::vertex_normals;
use fap_face::render::{Projection, Renderer, View};
use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::fap::fill::{self, FillRules};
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
    /// Apply the standard's fill rules before deforming.
    pub fill: bool,
}

/// `frame` with the standard's left/right and inner/outer fill applied, when `fill`.
fn filled(frame: &Frame, fill: bool) -> Frame {
    let mut frame = frame.clone();
    if fill {
        fill::left_right(&mut frame);
        fill::inner_outer(&mut frame, FillRules::Standard);
    }
    frame
}

/// A face ready to render frames.
pub struct Scene {
    face: Face,
    deformer: Deformer,
    /// Bounds used to frame every view the same way.
    bounds: ([f32; 3], [f32; 3]),
    positions: Vec<[f32; 3]>,
    /// Kept between frames (its depth buffer and image are reused).
    renderer: Option<Renderer>,
    /// Vertex positions that came out non-finite (huge FAP values) and were drawn at rest.
    pub bad_vertices: usize,
}

impl Scene {
    /// A scene for `face`.
    ///
    /// # Errors
    /// The face has no vertices.
    pub fn new(face: Face, opts: DeformOptions) -> anyhow::Result<Scene> {
        let deformer = Deformer::new(&face, opts);
        let (lo, hi) = face
            .bounds()
            .ok_or_else(|| anyhow::anyhow!("the face has no vertices to draw"))?;
        // A cube around the centre, so that turning the camera keeps the scale.
        let c = [
            (lo[0] + hi[0]) / 2.0,
            (lo[1] + hi[1]) / 2.0,
            (lo[2] + hi[2]) / 2.0,
        ];
        let r = (0..3).map(|i| (hi[i] - lo[i]) / 2.0).fold(0.0f32, f32::max);
        let bounds = (
            [c[0] - r, c[1] - r, c[2] - r],
            [c[0] + r, c[1] + r, c[2] + r],
        );
        Ok(Scene {
            face,
            deformer,
            bounds,
            positions: Vec::new(),
            renderer: None,
            bad_vertices: 0,
        })
    }

    /// The face.
    pub fn face(&self) -> &Face {
        &self.face
    }

    /// Another scene of the same face and deformation, for another thread (its own
    /// buffers, no count of bad vertices).
    pub fn worker(&self) -> Scene {
        Scene {
            face: self.face.clone(),
            deformer: self.deformer.clone(),
            bounds: self.bounds,
            positions: Vec::new(),
            renderer: None,
            bad_vertices: 0,
        }
    }

    fn view(look: &Look, t: f64) -> View {
        match look.view {
            ViewArg::Front => View::FRONT,
            ViewArg::Side => View::SIDE,
            ViewArg::ThreeQuarter => View::THREE_QUARTER,
            ViewArg::Orbit => View {
                yaw_deg: (t * 45.0 % 360.0) as f32,
                pitch_deg: 5.0,
            },
        }
    }

    /// The face's meshes deformed by `frame` (filled first when `fill`), for export. A
    /// vertex whose position comes out not finite stays at rest.
    pub fn posed(&mut self, frame: &Frame, fill: bool) -> Vec<fap_face::Mesh> {
        let frame = filled(frame, fill);
        (0..self.face.meshes.len())
            .map(|k| {
                self.deform(&frame, k);
                let m = &self.face.meshes[k];
                m.with_positions(self.positions.clone())
                    .unwrap_or_else(|| m.clone())
            })
            .collect()
    }

    /// Deforms mesh `k` for `frame` into `self.positions`; a vertex whose position comes
    /// out not finite stays at rest (and is counted).
    fn deform(&mut self, frame: &Frame, k: usize) {
        let rest = self.face.meshes[k].positions();
        self.deformer.apply(frame, k, rest, &mut self.positions);
        for (p, rest) in self.positions.iter_mut().zip(rest) {
            if !(p[0].is_finite() && p[1].is_finite() && p[2].is_finite()) {
                *p = *rest;
                self.bad_vertices += 1;
            }
        }
    }

    /// Renders `frame` (at time `t` seconds) into a new image.
    ///
    /// # Errors
    /// The size is not drawable (0 or too large).
    pub fn render(&mut self, frame: &Frame, t: f64, look: &Look) -> anyhow::Result<Pixmap> {
        let frame = filled(frame, look.fill);
        let reuse = self
            .renderer
            .take()
            .filter(|r| r.pixmap().width() == look.width && r.pixmap().height() == look.height);
        let mut r = match reuse {
            Some(r) => r,
            None => Renderer::new(look.width, look.height)?,
        };
        r.clear(look.background);
        let view = Self::view(look, t);
        // The image is a little taller than the face cube when it is not square.
        let proj = Projection::fit(self.bounds, view, look.width, look.height, 0.03);
        let mut drawn: Vec<Vec<[f32; 3]>> = Vec::with_capacity(self.face.meshes.len());
        for k in 0..self.face.meshes.len() {
            self.deform(&frame, k);
            let m = &self.face.meshes[k];
            let tex = self.face.textures.get(k).and_then(Option::as_ref);
            let normals = vertex_normals(&self.positions, m.triangles());
            r.draw(m, &self.positions, &normals, tex, &proj);
            if !look.overlays.is_empty() {
                drawn.push(self.positions.clone());
            }
        }
        let mut pixmap = r.pixmap().clone();
        self.renderer = Some(r);
        for o in &look.overlays {
            match o {
                OverlayArg::Zones => self.draw_zones(&mut pixmap, &drawn, &proj),
                OverlayArg::Points => self.draw_points(&mut pixmap, &drawn, &proj),
                OverlayArg::Counter => {
                    let text = format!("{:05} {}", frame.number, time_code(t));
                    let scale = (look.width / 160).clamp(1, 4);
                    font::draw(&mut pixmap, &text, 4, 4, scale, [255, 255, 255]);
                }
            }
        }
        Ok(pixmap)
    }

    fn draw_points(&self, pixmap: &mut Pixmap, drawn: &[Vec<[f32; 3]>], proj: &Projection) {
        let scale = (pixmap.width() / 320).clamp(1, 3);
        for p in &self.face.points {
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

    fn draw_zones(&self, pixmap: &mut Pixmap, drawn: &[Vec<[f32; 3]>], proj: &Projection) {
        const COLOURS: [[u8; 3]; 6] = [
            [90, 200, 255],
            [255, 120, 90],
            [120, 255, 120],
            [255, 90, 220],
            [255, 200, 60],
            [160, 130, 255],
        ];
        for (k, p) in self.face.points.iter().enumerate() {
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
