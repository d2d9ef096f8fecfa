//! The alignment figure of docs/audio.md, drawn with the project's plotting ([`crate::plot`]):
//! the recording's waveform with the true and the found syllable onsets above, and the FAP 3
//! curve (jaw opening) of the stream made from the found timing below, on one time axis.

use plotters::prelude::*;
use tiny_skia::Pixmap;

use crate::plot::{COLOURS, draw_bitmap, failed, font_sizes};
use crate::text::FONT;

/// What the figure shows.
#[derive(Clone, Copy, Debug)]
pub struct AlignmentFigure<'a> {
    /// The recording, mono, full scale 1.
    pub samples: &'a [f32],
    /// Its rate.
    pub sample_rate: u32,
    /// True onsets: (seconds, syllable).
    pub truth: &'a [(f64, String)],
    /// Found onsets: (seconds, syllable).
    pub found: &'a [(f64, String)],
    /// The curve below: (seconds, FAP 3 value) per frame.
    pub fap3: &'a [(f64, f64)],
    /// The title.
    pub title: &'a str,
}

/// Draws the figure, `width`×`height` pixels (at least 320×240).
///
/// # Errors
/// A size too small, or drawing failing.
pub fn alignment_figure(
    fig: &AlignmentFigure<'_>,
    width: u32,
    height: u32,
) -> anyhow::Result<Pixmap> {
    let seconds = (fig.samples.len() as f64 / f64::from(fig.sample_rate.max(1)))
        .max(fig.fap3.last().map_or(0.0, |p| p.0))
        .max(0.1);
    let sizes = font_sizes(height / 2);
    draw_bitmap(width, height, (320, 240), |root| {
        root.fill(&WHITE).map_err(failed)?;
        let (upper, lower) = root.split_vertically(height * 3 / 5);
        let mut wave = ChartBuilder::on(&upper)
            .caption(fig.title, (FONT, sizes.0))
            .margin(10)
            .x_label_area_size(sizes.1 * 2)
            .y_label_area_size(sizes.1 * 4)
            .build_cartesian_2d(0.0..seconds, -1.15f64..1.15f64)
            .map_err(failed)?;
        wave.configure_mesh()
            .disable_x_mesh()
            .y_desc("waveform")
            .label_style((FONT, sizes.1))
            .axis_desc_style((FONT, sizes.1))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(failed)?;
        // Each pixel column's lowest and highest sample, scaled to the loudest.
        let peak = fig.samples.iter().fold(1e-6f32, |m, s| m.max(s.abs()));
        let columns = (width as usize).max(1);
        let per = fig.samples.len().div_ceil(columns).max(1);
        let bars = fig.samples.chunks(per).enumerate().map(|(k, c)| {
            let t = (k * per) as f64 / f64::from(fig.sample_rate.max(1));
            let lo = c.iter().fold(0f32, |m, &s| m.min(s)) / peak;
            let hi = c.iter().fold(0f32, |m, &s| m.max(s)) / peak;
            PathElement::new(vec![(t, f64::from(lo)), (t, f64::from(hi))], COLOURS[6])
        });
        wave.draw_series(bars).map_err(failed)?;
        let truth = COLOURS[7];
        let found = COLOURS[1];
        wave.draw_series(
            fig.truth
                .iter()
                .map(|(t, _)| PathElement::new(vec![(*t, -1.0), (*t, 1.0)], truth.stroke_width(2))),
        )
        .map_err(failed)?
        .label("true onset")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], truth.stroke_width(2)));
        wave.draw_series(
            fig.found
                .iter()
                .map(|(t, _)| PathElement::new(vec![(*t, -1.1), (*t, 0.9)], found.stroke_width(2))),
        )
        .map_err(failed)?
        .label("found onset")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], found.stroke_width(2)));
        wave.draw_series(
            fig.found
                .iter()
                .map(|(t, s)| Text::new(s.clone(), (*t + 0.01, 1.1), (FONT, sizes.1).into_font())),
        )
        .map_err(failed)?;
        wave.configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font((FONT, sizes.1))
            .draw()
            .map_err(failed)?;
        let (lo, hi) = fig
            .fap3
            .iter()
            .fold((0f64, 1f64), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
        let pad = (hi - lo) * 0.05;
        let mut jaw = ChartBuilder::on(&lower)
            .margin(10)
            .x_label_area_size(sizes.1 * 3)
            .y_label_area_size(sizes.1 * 4)
            .build_cartesian_2d(0.0..seconds, lo - pad..hi + pad)
            .map_err(failed)?;
        jaw.configure_mesh()
            .x_desc("time (s)")
            .y_desc("FAP 3 (open_jaw)")
            .label_style((FONT, sizes.1))
            .axis_desc_style((FONT, sizes.1))
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(failed)?;
        jaw.draw_series(LineSeries::new(
            fig.fap3.iter().copied(),
            COLOURS[0].stroke_width(2),
        ))
        .map_err(failed)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_figure_marks_both_onsets_over_the_waveform() {
        let samples: Vec<f32> = (0..16_000)
            .map(|k| ((k as f32) * 0.05).sin() * 0.5)
            .collect();
        let truth = vec![(0.2, "ba1".to_owned())];
        let found = vec![(0.6, "ba1".to_owned())];
        let fap3: Vec<(f64, f64)> = (0..25)
            .map(|k| (f64::from(k) / 25.0, f64::from(k * 10)))
            .collect();
        let fig = AlignmentFigure {
            samples: &samples,
            sample_rate: 16_000,
            truth: &truth,
            found: &found,
            fap3: &fap3,
            title: "test",
        };
        let pm = alignment_figure(&fig, 640, 400).expect("drawn");
        // The true onset (black) and the found one (orange) are drawn at their times.
        let x = |t: f64| ((t / 1.0) * 600.0) as u32;
        let column_has = |from: u32, to: u32, want: (u8, u8, u8)| {
            (from..to).any(|xx| {
                (40..200).any(|y| {
                    let p = pm.pixel(xx, y).expect("inside");
                    (p.red(), p.green(), p.blue()) == want
                })
            })
        };
        assert!(column_has(x(0.2), x(0.2) + 80, (0, 0, 0)));
        assert!(column_has(x(0.6), x(0.6) + 80, (213, 94, 0)));
        assert!(alignment_figure(&fig, 100, 100).is_err());
    }
}
