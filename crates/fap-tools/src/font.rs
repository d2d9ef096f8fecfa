//! A 3×5 pixel font for the digits and `.`, `:`, `-` (frame counters, time codes,
//! feature-point names, plot ticks). Other characters draw as a gap.

use tiny_skia::Pixmap;

/// Rows of each glyph, 3 bits per row (bit 2 = left column).
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        ':' => [0b000, 0b010, 0b000, 0b010, 0b000],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        _ => return None,
    })
}

/// Draws `text` with its top-left corner at (x, y), each font pixel `scale` pixels wide,
/// with a one-pixel dark outline so that it reads on any background.
pub(crate) fn draw(pixmap: &mut Pixmap, text: &str, x: i32, y: i32, scale: u32, rgb: [u8; 3]) {
    let s = scale.max(1) as i32;
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let data = pixmap.data_mut();
    let mut put = |px: i32, py: i32, c: [u8; 3]| {
        if px >= 0 && py >= 0 && px < w && py < h {
            let i = ((py * w + px) * 4) as usize;
            data[i..i + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
        }
    };
    for pass in 0..2 {
        let mut cx = x;
        for ch in text.chars() {
            if let Some(rows) = glyph(ch) {
                for (r, bits) in rows.iter().enumerate() {
                    for col in 0..3 {
                        if bits & (0b100 >> col) == 0 {
                            continue;
                        }
                        for dy in 0..s {
                            for dx in 0..s {
                                let px = cx + col * s + dx;
                                let py = y + r as i32 * s + dy;
                                if pass == 0 {
                                    for (ox, oy) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                                        put(px + ox, py + oy, [20, 20, 20]);
                                    }
                                } else {
                                    put(px, py, rgb);
                                }
                            }
                        }
                    }
                }
            }
            cx += 4 * s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_draw_and_unknown_characters_do_not() {
        let mut p = Pixmap::new(40, 10).expect("pixmap");
        draw(&mut p, "8", 1, 1, 1, [255, 255, 255]);
        let lit = p.data().chunks(4).filter(|c| c[0] == 255).count();
        assert_eq!(lit, 13);
        let mut q = Pixmap::new(40, 10).expect("pixmap");
        draw(&mut q, "x", 1, 1, 1, [255, 255, 255]);
        assert!(q.data().iter().all(|&b| b == 0));
    }
}
