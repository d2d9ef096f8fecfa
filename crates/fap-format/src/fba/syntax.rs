//! What the encoder and decoder share: start codes, the group walk, ranges, quantisation and
//! the frame-rate fields.

use crate::FapId;
use crate::tables::groups::FAP_GROUPS;

/// `fba_object_start_code`: the stream's first four bytes are `00 00 01 BA`.
pub const OBJECT_START: u8 = 0xBA;
/// `fba_object_plane_start_code`, before every intra plane.
pub const PLANE_START: u8 = 0xBB;
/// The visual-object-sequence end code that ends the stream.
pub const END: u8 = 0xB1;

/// The stream's first four bytes.
pub const MAGIC: [u8; 4] = [0, 0, 1, OBJECT_START];

/// A new range bound is its 5-bit field times this, in steps at `fap_quant` 1.
pub const RANGE_DELTA: u32 = 60;

/// The largest 5-bit range field.
pub const MAX_RANGE_FIELD: u32 = 31;

/// The most frames a stream's frame numbers may reach (as the text reader's limit).
pub const MAX_FRAME_NUMBER: u64 = 10_000_000;

/// `viseme_select` values: 0 to 14.
pub const VISEME_MAX: u32 = 14;
/// `expression_select` values: 0 to 6.
pub const EXPRESSION_MAX: u32 = 6;
/// `viseme_blend` and `expression_intensity`: 0 to 63.
pub const BLEND_MAX: u32 = 63;

/// The low-level FAPs (3 to 68) group by group, with whether a marker bit precedes each in
/// a range walk (before the 1st, 5th, 9th, … FAP of every group).
pub fn range_walk() -> impl Iterator<Item = (FapId, bool)> {
    FAP_GROUPS[1..]
        .iter()
        .flat_map(|g| g.faps().enumerate().map(|(k, f)| (f, k % 4 == 0)))
}

/// A symbol bound in steps of `QP · fap_quant`, from a bound in steps at `fap_quant` 1.
pub fn scaled(bound: u32, quant: u32) -> u32 {
    (bound + quant / 2) / quant
}

/// The bound a 5-bit range field gives at `quant`.
pub fn field_bound(v: u32, quant: u32) -> u32 {
    scaled(v * RANGE_DELTA, quant)
}

/// The smallest 5-bit field whose bound covers `need`, if any.
pub fn field_for(need: u32, quant: u32) -> Option<u32> {
    (0..=MAX_RANGE_FIELD).find(|&v| field_bound(v, quant) >= need)
}

/// The quantised blend or intensity range at `quant`: 0 to this.
pub fn blend_max(quant: u32) -> u32 {
    scaled(BLEND_MAX, quant)
}

/// The quantiser: 0 within half a step of 0, otherwise the nearest step, halves away from 0.
pub fn quantize(x: f64, step: f64) -> i64 {
    if x.abs() <= step / 2.0 {
        0
    } else {
        let q = ((x.abs() + step / 2.0) / step).floor();
        (q as i64) * (x.signum() as i64)
    }
}

/// The step of a low-level FAP at `quant`.
pub fn step(fap: FapId, quant: u32) -> f64 {
    f64::from(fap.info().quant_step) * f64::from(quant)
}

/// Symbol ranges of the low-level FAPs for one group of pictures: `[max, min]` magnitudes,
/// intra values from `-i[1]` to `i[0]`, predicted differences from `-p[1]` to `p[0]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ranges {
    /// Intra bounds `[max, min]` per FAP slot.
    pub i: [[u32; 2]; FapId::COUNT],
    /// Predicted bounds `[max, min]` per FAP slot.
    pub p: [[u32; 2]; FapId::COUNT],
}

impl Ranges {
    /// The codec's default ranges at `quant`.
    pub fn defaults(quant: u32) -> Ranges {
        let mut r = Ranges {
            i: [[0; 2]; FapId::COUNT],
            p: [[0; 2]; FapId::COUNT],
        };
        for (f, _) in range_walk() {
            let info = f.info();
            let i = scaled(u32::from(info.i_max), quant);
            let p = scaled(u32::from(info.p_max), quant);
            r.i[f.index()] = [i, i];
            r.p[f.index()] = [p, p];
        }
        r
    }
}

/// The frame-rate fields `frame_rate` (8 bits), `seconds` (4 bits, sixteenths) and
/// `frequency_offset` (×1000/1001) that come nearest `fps`, if it is above 0 and below 256.
pub fn rate_fields(fps: f64) -> Option<(u32, u32, bool)> {
    if !(fps.is_finite() && fps > 0.0 && fps < 256.0) {
        return None;
    }
    let mut best: Option<((u32, u32, bool), f64)> = None;
    for offset in [false, true] {
        let plain = if offset { fps * 1001.0 / 1000.0 } else { fps };
        let sixteenths = (plain * 16.0).round() as u32;
        let (whole, frac) = (sixteenths / 16, sixteenths % 16);
        if whole == 0 && frac == 0 || whole > 255 {
            continue;
        }
        let err = (rate_of(whole, frac, offset) - fps).abs();
        if best.is_none_or(|(_, e)| err < e - 1e-12) {
            best = Some(((whole, frac, offset), err));
        }
    }
    best.map(|(f, _)| f)
}

/// The frame rate the fields give.
pub fn rate_of(frame_rate: u32, seconds: u32, frequency_offset: bool) -> f64 {
    let r = f64::from(frame_rate) + f64::from(seconds) / 16.0;
    if frequency_offset {
        r * 1000.0 / 1001.0
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_walk_covers_66_faps_with_markers_every_four() {
        let walk: Vec<(u8, bool)> = range_walk().map(|(f, m)| (f.number(), m)).collect();
        assert_eq!(walk.len(), 66);
        assert_eq!(walk[0], (3, true));
        assert_eq!(walk[4], (7, true));
        assert_eq!(walk[3], (6, false));
        // Group 3 starts at FAP 19 with a marker.
        assert!(walk.contains(&(19, true)));
    }

    #[test]
    fn quantiser_rounds_halves_away_from_zero_except_at_half_a_step() {
        assert_eq!(quantize(1.0, 2.0), 0);
        assert_eq!(quantize(-1.0, 2.0), 0);
        assert_eq!(quantize(1.01, 2.0), 1);
        assert_eq!(quantize(3.0, 2.0), 2);
        assert_eq!(quantize(-3.0, 2.0), -2);
        assert_eq!(quantize(120.0, 4.0), 30);
    }

    #[test]
    fn frame_rates() {
        assert_eq!(rate_fields(25.0), Some((25, 0, false)));
        assert_eq!(rate_fields(12.5), Some((12, 8, false)));
        let ntsc = rate_fields(30000.0 / 1001.0).expect("29.97");
        assert_eq!(ntsc, (30, 0, true));
        assert!((rate_of(30, 0, true) - 29.97).abs() < 0.001);
        assert_eq!(rate_fields(0.0), None);
        assert_eq!(rate_fields(300.0), None);
        assert_eq!(rate_fields(0.01), None);
    }

    #[test]
    fn range_fields() {
        // A 5-bit field v bounds v × RANGE_DELTA (60) steps at fap_quant 1, and
        // (v × 60 + q / 2) / q at fap_quant q: the largest, 31, bounds 1860. The blend range
        // is 63 steps, (63 + 1) / 2 = 32 at fap_quant 2.
        assert_eq!(field_for(0, 1), Some(0));
        assert_eq!(field_for(60, 1), Some(1));
        assert_eq!(field_for(61, 1), Some(2));
        assert_eq!(field_for(30, 2), Some(1));
        assert_eq!(field_for(1861, 1), None);
        assert_eq!(blend_max(1), 63);
        assert_eq!(blend_max(2), 32);
    }
}
