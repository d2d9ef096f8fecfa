//! The one way text is drawn: DejaVu Sans, embedded (so no system font library is
//! needed), through plotters. Plots ([`crate::plot`]) draw with [`FONT`] on their own
//! bitmap; overlays on a rendered face (frame counter, feature-point names) draw with
//! [`draw_outlined`].

use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use tiny_skia::Pixmap;

/// The family name the embedded font is registered under.
pub(crate) const FONT: &str = "sans-serif";

/// The outline colour of [`draw_outlined`].
const OUTLINE: RGBColor = RGBColor(20, 20, 20);

/// Registers the embedded font under [`FONT`], once; drawing text calls it first.
pub(crate) fn register_embedded_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans is a valid TrueType font; should it ever fail to load, text is
        // simply not drawn (plotters skips text with no font).
        let _ = register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// A drawing failure, as text (plotters' errors borrow its backend).
fn failed(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("the text could not be drawn: {e}")
}

/// Draws each `(text, (x, y))` of `labels` with its top-left corner at (x, y), `size`
/// pixels high, in `rgb` with a one-pixel dark outline so that it reads on any
/// background. Pixels the text does not touch keep their values.
///
/// # Errors
/// plotters failed to draw.
pub(crate) fn draw_outlined(
    pixmap: &mut Pixmap,
    labels: &[(String, (i32, i32))],
    size: u32,
    rgb: [u8; 3],
) -> anyhow::Result<()> {
    if labels.is_empty() {
        return Ok(());
    }
    register_embedded_font();
    let (width, height) = (pixmap.width(), pixmap.height());
    let before: Vec<u8> = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let mut after = before.clone();
    {
        let root = BitMapBackend::with_buffer(&mut after, (width, height)).into_drawing_area();
        let font = (FONT, f64::from(size)).into_font();
        let (dark, light) = (
            font.color(&OUTLINE),
            font.color(&RGBColor(rgb[0], rgb[1], rgb[2])),
        );
        for (text, (x, y)) in labels {
            for (dx, dy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                root.draw_text(text, &dark, (x + dx, y + dy))
                    .map_err(failed)?;
            }
        }
        for (text, at) in labels {
            root.draw_text(text, &light, *at).map_err(failed)?;
        }
        root.present().map_err(failed)?;
    }
    let pixels = pixmap.data_mut().chunks_exact_mut(4);
    for ((px, was), now) in pixels
        .zip(before.chunks_exact(3))
        .zip(after.chunks_exact(3))
    {
        if was != now {
            px.copy_from_slice(&[now[0], now[1], now[2], 255]);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixels whose colour channels are all within `range`.
    fn count(p: &Pixmap, range: std::ops::RangeInclusive<u8>) -> usize {
        p.data()
            .chunks(4)
            .filter(|c| c[..3].iter().all(|v| range.contains(v)))
            .count()
    }

    #[test]
    fn text_draws_in_its_colour_with_an_outline_and_leaves_the_rest() {
        let mut p = Pixmap::new(60, 30).expect("pixmap");
        p.fill(tiny_skia::Color::from_rgba8(90, 90, 200, 255));
        let labels = [("8".to_owned(), (2, 2))];
        draw_outlined(&mut p, &labels, 24, [255, 255, 255]).expect("draws");
        assert!(count(&p, 230..=255) > 10, "{}", count(&p, 230..=255));
        assert!(count(&p, 0..=60) > 10, "{}", count(&p, 0..=60));
        // Nothing right of the glyph changed.
        let untouched = p
            .data()
            .chunks(4)
            .enumerate()
            .filter(|(i, _)| i % 60 >= 24)
            .all(|(_, c)| c == [90, 90, 200, 255]);
        assert!(untouched);
    }

    #[test]
    fn no_labels_change_nothing() {
        let mut p = Pixmap::new(8, 8).expect("pixmap");
        draw_outlined(&mut p, &[], 12, [255, 255, 255]).expect("draws");
        assert!(p.data().iter().all(|&b| b == 0));
    }
}
