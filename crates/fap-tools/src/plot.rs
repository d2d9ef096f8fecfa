//! Plots for `fap-view --plot` and `--plot-dominance`, drawn with plotters on a bitmap and
//! labelled with the embedded font of [`crate::text`] (DejaVu Sans, so no system font
//! library is needed):
//!
//! - [`fap_curves`]: FAP values over time, with axes in seconds and FAP units (FAPU), grid,
//!   ticks, a legend that names each FAP, and a title;
//! - [`dominance_figure`]: the paper's Fig. 6, two stacked panels over one time axis: each
//!   segment's dominance function for one FAP (from `fap-gen --trace`) above, the blended
//!   values below.
//!
//! A FAP a frame does not carry leaves a gap in its curve (it is not drawn as 0). Long
//! streams are reduced to each pixel column's lowest and highest value before drawing, so
//! drawing time does not grow with the stream past a few points per pixel.

use std::ops::Range;

use fap_blend::Trace;
use fap_blend::dominance::Dominance;
use fap_blend::generate::{SegmentKind, TraceSegment};
use fap_format::FapId;
use fap_format::fap::Frame;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use tiny_skia::Pixmap;

pub(crate) use crate::text::FONT;
use crate::text::register_embedded_font;

/// At most this many dominance curves are drawn (the segments nearest the plotted range
/// first); a longer trace is better cut with `--frames`.
pub(crate) const MAX_DOMINANCE_CURVES: usize = 400;

/// Up to this many segments, each dominance curve gets its own colour and legend entry;
/// past it, curves are coloured by kind (viseme, silence, expression).
const LABELLED_SEGMENTS: usize = 12;

/// Curve colours, in order (colour-blind-safe, after Okabe and Ito, with black last).
pub(crate) const COLOURS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

fn colour(k: usize) -> RGBColor {
    COLOURS[k % COLOURS.len()]
}

/// What a plot is drawn from: frames in stream order, and the stream's rate.
#[derive(Clone, Copy, Debug)]
pub struct Curves<'a> {
    /// The frames, in order (frame numbers give their times).
    pub frames: &'a [Frame],
    /// Frames per second.
    pub fps: f64,
    /// The FAPs to draw, each once.
    pub faps: &'a [FapId],
}

impl Curves<'_> {
    /// The time span of the frames, seconds (at least a frame long).
    fn span(&self) -> Range<f64> {
        let t = |f: &Frame| f64::from(f.number) / self.fps;
        let t0 = self.frames.first().map_or(0.0, t);
        let t1 = self.frames.last().map_or(0.0, t);
        t0..t1.max(t0 + 1.0 / self.fps)
    }

    /// The lowest and highest value of the drawn FAPs (0 always included), with 5 % room.
    fn value_range(&self) -> Range<f64> {
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for f in self.frames {
            for &fap in self.faps {
                if let Some(v) = f.get(fap).filter(|v| v.is_finite()) {
                    lo = lo.min(f64::from(v));
                    hi = hi.max(f64::from(v));
                }
            }
        }
        if hi - lo < 1.0 {
            hi = lo + 1.0;
        }
        let pad = (hi - lo) * 0.05;
        lo - pad..hi + pad
    }

    /// FAP `fap`'s curve as runs of points (a frame without it ends a run), reduced to
    /// each of `columns` time columns' first, lowest, highest and last value when the
    /// frames are many more than the columns.
    fn runs(&self, fap: FapId, columns: usize) -> Vec<Vec<(f64, f64)>> {
        let span = self.span();
        let reduce = self.frames.len() > 4 * columns.max(1);
        let column =
            |t: f64| (((t - span.start) / (span.end - span.start)) * columns as f64).floor() as i64;
        let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut run: Vec<(f64, f64)> = Vec::new();
        // The current column's points: first, lowest, highest, last.
        let mut bucket: Option<(i64, [(f64, f64); 4])> = None;
        let flush = |bucket: &mut Option<(i64, [(f64, f64); 4])>, run: &mut Vec<(f64, f64)>| {
            if let Some((_, [first, low, high, last])) = bucket.take() {
                let mut pts = [first, low, high, last];
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                for p in pts {
                    if run.last() != Some(&p) {
                        run.push(p);
                    }
                }
            }
        };
        for f in self.frames {
            let t = f64::from(f.number) / self.fps;
            let Some(v) = f.get(fap).filter(|v| v.is_finite()).map(f64::from) else {
                flush(&mut bucket, &mut run);
                if !run.is_empty() {
                    runs.push(std::mem::take(&mut run));
                }
                continue;
            };
            if !reduce {
                run.push((t, v));
                continue;
            }
            let c = column(t);
            match &mut bucket {
                Some((k, pts)) if *k == c => {
                    if v < pts[1].1 {
                        pts[1] = (t, v);
                    }
                    if v > pts[2].1 {
                        pts[2] = (t, v);
                    }
                    pts[3] = (t, v);
                }
                _ => {
                    flush(&mut bucket, &mut run);
                    bucket = Some((c, [(t, v); 4]));
                }
            }
        }
        flush(&mut bucket, &mut run);
        if !run.is_empty() {
            runs.push(run);
        }
        runs
    }
}

/// A drawing failure, as text (plotters' errors borrow its backend).
pub(crate) fn failed(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("the plot could not be drawn: {e}")
}

/// Checks the size and draws into a white RGB buffer with `draw`, then makes a `Pixmap`.
pub(crate) fn draw_bitmap(
    width: u32,
    height: u32,
    min: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> anyhow::Result<()>,
) -> anyhow::Result<Pixmap> {
    if width < min.0 || height < min.1 {
        anyhow::bail!(
            "a {width}x{height} plot is too small (at least {}x{})",
            min.0,
            min.1
        );
    }
    register_embedded_font();
    let n = (width as usize)
        .checked_mul(height as usize)
        .and_then(|n| n.checked_mul(3))
        .ok_or_else(|| anyhow::anyhow!("a {width}x{height} plot cannot be drawn"))?;
    let mut rgb = vec![255u8; n];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&root)?;
        root.present().map_err(failed)?;
    }
    let mut pm = Pixmap::new(width, height)
        .ok_or_else(|| anyhow::anyhow!("a {width}x{height} plot cannot be drawn"))?;
    for (px, c) in pm.data_mut().chunks_exact_mut(4).zip(rgb.chunks_exact(3)) {
        px.copy_from_slice(&[c[0], c[1], c[2], 255]);
    }
    Ok(pm)
}

/// Font sizes for a plot `height` pixels high: (title, labels).
pub(crate) fn font_sizes(height: u32) -> (u32, u32) {
    let label = (height / 26).clamp(11, 18);
    (label + 4, label)
}

/// A legend entry's name for a FAP: `3 open_jaw`.
fn fap_label(fap: FapId) -> String {
    format!("{} {}", fap.number(), fap.name())
}

/// Draws the FAP value panel of `curves` into `area`, titled `title`.
fn draw_values(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    curves: &Curves<'_>,
    title: &str,
    sizes: (u32, u32),
) -> anyhow::Result<()> {
    let (w, _) = area.dim_in_pixel();
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, sizes.0))
        .margin(10)
        .x_label_area_size(sizes.1 * 3)
        .y_label_area_size(sizes.1 * 5)
        .build_cartesian_2d(curves.span(), curves.value_range())
        .map_err(failed)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("FAP value (FAPU)")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style((FONT, sizes.1))
        .axis_desc_style((FONT, sizes.1))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(failed)?;
    let zero = curves.span();
    chart
        .draw_series(LineSeries::new(
            [(zero.start, 0.0), (zero.end, 0.0)],
            RGBColor(150, 150, 150),
        ))
        .map_err(failed)?;
    for (k, &fap) in curves.faps.iter().enumerate() {
        let style = colour(k).stroke_width(2);
        let mut labelled = false;
        for run in curves.runs(fap, w as usize) {
            let series = chart
                .draw_series(LineSeries::new(run, style))
                .map_err(failed)?;
            if !labelled {
                series
                    .label(fap_label(fap))
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], style));
                labelled = true;
            }
        }
    }
    draw_legend(&mut chart, sizes.1)
}

/// A chart with time and a value on its axes.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The legend of `chart`'s labelled series, in its upper right corner.
fn draw_legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, font_size: u32) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .label_font((FONT, font_size))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(failed)
}

/// The FAP curves of `curves` as a `width × height` picture.
///
/// # Errors
/// The size is smaller than 160×120 or cannot be allocated.
pub fn fap_curves(curves: &Curves<'_>, width: u32, height: u32) -> anyhow::Result<Pixmap> {
    let sizes = font_sizes(height);
    draw_bitmap(width, height, (160, 120), |root| {
        root.fill(&WHITE).map_err(failed)?;
        draw_values(root, curves, "FAP values", sizes)
    })
}

/// A legend entry's name for a segment: `b (ba2)`, `silence`, `surprise 1`.
fn segment_label(s: &TraceSegment) -> String {
    match (s.kind, &s.syllable, s.intensity) {
        (SegmentKind::Silence, _, _) => "silence".to_owned(),
        (SegmentKind::Neutral, _, _) => "neutral".to_owned(),
        (SegmentKind::Viseme, Some(syl), _) => format!("{} ({syl})", s.label),
        (SegmentKind::Expression, _, Some(i)) if (i - 1.0).abs() > 1e-9 => {
            format!("{} {i:.2}", s.label)
        }
        _ => s.label.clone(),
    }
}

/// The segments of `trace` that define `fap` and whose dominance reaches into `span`,
/// nearest the span's middle first, at most [`MAX_DOMINANCE_CURVES`]; then in trace order.
fn segments_in<'t>(
    trace: &'t Trace,
    fap: FapId,
    span: &Range<f64>,
) -> Vec<(&'t TraceSegment, Dominance)> {
    let mut found: Vec<(usize, &TraceSegment, Dominance)> = trace
        .segments
        .iter()
        .enumerate()
        .filter_map(|(k, s)| {
            let p = s.fap.get(&fap)?;
            let d = Dominance {
                alpha: p.alpha,
                theta_minus: p.theta_minus,
                theta_plus: p.theta_plus,
            };
            let (before, after) = d.support();
            (s.t_on - before < span.end && s.t_off + after > span.start && p.alpha > 0.0)
                .then_some((k, s, d))
        })
        .collect();
    if found.len() > MAX_DOMINANCE_CURVES {
        let mid = (span.start + span.end) / 2.0;
        let distance = |s: &TraceSegment| {
            if mid < s.t_on {
                s.t_on - mid
            } else if mid > s.t_off {
                mid - s.t_off
            } else {
                0.0
            }
        };
        found.sort_by(|a, b| distance(a.1).total_cmp(&distance(b.1)));
        found.truncate(MAX_DOMINANCE_CURVES);
        found.sort_by_key(|e| e.0);
    }
    found.into_iter().map(|(_, s, d)| (s, d)).collect()
}

/// Whether a trace's frame rate and a stream's are the same (within rounding).
pub fn same_rate(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * b.abs().max(1.0)
}

/// The paper's Fig. 6: above, the dominance function of every segment of `trace` that
/// defines the first of `curves.faps`, over the frames' time span; below, the blended
/// values of `curves.faps`. Syllables are named along the top of the upper panel.
///
/// # Errors
/// No FAP is given, the trace's frame rate is not the stream's, or the size is smaller
/// than 240×240 or cannot be allocated.
pub fn dominance_figure(
    curves: &Curves<'_>,
    trace: &Trace,
    width: u32,
    height: u32,
) -> anyhow::Result<Pixmap> {
    let Some(&fap) = curves.faps.first() else {
        anyhow::bail!("no FAP to plot the dominance of");
    };
    if !same_rate(trace.fps, curves.fps) {
        anyhow::bail!(
            "the trace is for {} fps and the stream is {} fps: they are not from one run",
            trace.fps,
            curves.fps
        );
    }
    let span = curves.span();
    let segments = segments_in(trace, fap, &span);
    let sizes = font_sizes(height / 2);
    draw_bitmap(width, height, (240, 240), |root| {
        root.fill(&WHITE).map_err(failed)?;
        let (upper, lower) = root.split_vertically(height / 2);
        let labelled = segments.len() <= LABELLED_SEGMENTS;
        let entries = if labelled { segments.len() } else { 3 };
        // Headroom above the highest curve for the legend, in the upper right.
        let top = segments.iter().map(|(_, d)| d.alpha).fold(1.0f64, f64::max)
            * (1.15 + 0.09 * entries as f64);
        let mut chart = ChartBuilder::on(&upper)
            .caption(
                format!("Dominance for FAP {}", fap_label(fap)),
                (FONT, sizes.0),
            )
            .margin(10)
            .x_label_area_size(sizes.1 * 3)
            .y_label_area_size(sizes.1 * 5)
            .build_cartesian_2d(span.clone(), 0.0..top)
            .map_err(failed)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("dominance")
            .label_style((FONT, sizes.1))
            .axis_desc_style((FONT, sizes.1))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(failed)?;
        let (w, _) = upper.dim_in_pixel();
        let samples = (2 * w as usize).max(2);
        let mut kinds_named = [false; 3];
        for (k, (s, d)) in segments.iter().enumerate() {
            let kind = match s.kind {
                SegmentKind::Viseme => 0,
                SegmentKind::Silence => 1,
                SegmentKind::Neutral | SegmentKind::Expression => 2,
            };
            let c = if labelled {
                colour(k)
            } else {
                [COLOURS[0], COLOURS[6], COLOURS[1]][kind]
            };
            let width = if s.kind.is_speech() { 2 } else { 3 };
            let style = c.stroke_width(width);
            let pts = (0..=samples).map(|i| {
                let t = span.start + (span.end - span.start) * i as f64 / samples as f64;
                (t, d.cut_at(s.t_on, s.t_off, t))
            });
            let series = chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(failed)?;
            let name = if labelled {
                Some(segment_label(s))
            } else if !kinds_named[kind] {
                kinds_named[kind] = true;
                Some(["visemes", "silences", "face (neutral, expressions)"][kind].to_owned())
            } else {
                None
            };
            if let Some(name) = name {
                series
                    .label(name)
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], style));
            }
        }
        for syl in &trace.syllables {
            let mid = (syl.start + syl.end) / 2.0;
            if span.contains(&mid) {
                chart
                    .draw_series([Text::new(
                        syl.syllable.clone(),
                        (mid, top * 0.97),
                        (FONT, sizes.1).into_font().color(&BLACK),
                    )])
                    .map_err(failed)?;
            }
        }
        if !segments.is_empty() {
            draw_legend(&mut chart, sizes.1)?;
        }
        draw_values(&lower, curves, "Blended FAP values", sizes)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fap(n: u8) -> FapId {
        FapId::new(n).expect("a FAP number")
    }

    fn ramp(n: u32) -> Vec<Frame> {
        (0..n)
            .map(|k| {
                let mut f = Frame::new(k);
                f.set(fap(3), k as f32 * 10.0).expect("a low-level FAP");
                if k % 10 != 5 {
                    f.set(fap(5), -(k as f32)).expect("a low-level FAP");
                }
                f
            })
            .collect()
    }

    fn at_25_fps<'a>(frames: &'a [Frame], faps: &'a [FapId]) -> Curves<'a> {
        Curves {
            frames,
            fps: 25.0,
            faps,
        }
    }

    /// Pixels of roughly `rgb` (each channel within 40).
    fn count(pm: &Pixmap, rgb: RGBColor) -> usize {
        pm.data()
            .chunks_exact(4)
            .filter(|p| {
                (i32::from(p[0]) - i32::from(rgb.0)).abs() < 40
                    && (i32::from(p[1]) - i32::from(rgb.1)).abs() < 40
                    && (i32::from(p[2]) - i32::from(rgb.2)).abs() < 40
            })
            .count()
    }

    #[test]
    fn curves_have_their_colours_and_text() {
        let frames = ramp(50);
        let faps = [fap(3), fap(5)];
        let c = at_25_fps(&frames, &faps);
        let pm = fap_curves(&c, 600, 300).expect("drawn");
        assert!(count(&pm, COLOURS[0]) > 300, "FAP 3's curve");
        assert!(count(&pm, COLOURS[1]) > 200, "FAP 5's curve");
        // The title is drawn in the embedded font, in the top rows where nothing else is.
        let title: usize = pm.data()[..600 * 4 * 24]
            .chunks_exact(4)
            .filter(|p| p[0] < 100 && p[1] < 100 && p[2] < 100)
            .count();
        assert!(title > 40, "{title}");
        assert!(fap_curves(&c, 100, 300).is_err());
    }

    #[test]
    fn a_missing_value_breaks_the_curve() {
        let frames = ramp(50);
        let faps = [fap(5)];
        let c = at_25_fps(&frames, &faps);
        let runs = c.runs(fap(5), 1000);
        assert_eq!(runs.len(), 6);
        assert!(runs.iter().all(|r| r.iter().all(|p| p.1 <= 0.0)));
    }

    #[test]
    fn long_streams_are_reduced_to_columns() {
        let frames = ramp(100_000);
        let faps = [fap(3)];
        let c = at_25_fps(&frames, &faps);
        let runs = c.runs(fap(3), 500);
        let points: usize = runs.iter().map(Vec::len).sum();
        // Four points (first, lowest, highest, last) a column: 500 columns, and one more for
        // the last frame, which falls on the span's end.
        assert!(points <= 4 * 501, "{points}");
        // The extremes survive the reduction.
        let all: Vec<f64> = runs.iter().flatten().map(|p| p.1).collect();
        assert_eq!(all.iter().copied().fold(f64::MAX, f64::min), 0.0);
        // The ramp's last frame, 99 999, holds 10 × 99 999.
        assert_eq!(all.iter().copied().fold(f64::MIN, f64::max), 999_990.0);
    }
}
