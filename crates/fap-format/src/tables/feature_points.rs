//! The 84 facial feature points.
//!
//! ISO/IEC 14496-2 (Visual), Annex C, the feature-point figure and table. Groups 2 to 11, with
//! 14, 14, 6, 4, 4, 1, 10, 15, 10 and 6 points. Left and right are the face's own sides.
//! Descriptions are our paraphrases; where only one source gave a point's location the
//! `confidence` field says so (see `docs/tables.md`).

use std::fmt;
use std::str::FromStr;

/// A feature point, written `group.index` (e.g. `2.1`, `9.15`).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FeaturePointId {
    group: u8,
    index: u8,
}

/// The number of points in each group, groups 2 to 11.
pub const GROUP_SIZES: [(u8, u8); 10] = [
    (2, 14),
    (3, 14),
    (4, 6),
    (5, 4),
    (6, 4),
    (7, 1),
    (8, 10),
    (9, 15),
    (10, 10),
    (11, 6),
];

impl FeaturePointId {
    /// The feature point `group.index`, or `None` if the standard defines no such point.
    pub fn new(group: u8, index: u8) -> Option<FeaturePointId> {
        let size = GROUP_SIZES.iter().find(|(g, _)| *g == group)?.1;
        (index >= 1 && index <= size).then_some(FeaturePointId { group, index })
    }

    /// Builds an id without checking it; for the crate's own tables (checked by tests).
    pub(crate) const fn from_parts(group: u8, index: u8) -> FeaturePointId {
        FeaturePointId { group, index }
    }

    /// The group, 2 to 11.
    pub const fn group(self) -> u8 {
        self.group
    }

    /// The 1-based index within the group.
    pub const fn index(self) -> u8 {
        self.index
    }

    /// This point's row of the table.
    pub fn info(self) -> &'static FeaturePointInfo {
        // Ids can only be made by `new` (checked) or by this crate's tables (tested), so the
        // point is always in the table; the fallback keeps this total anyway.
        FEATURE_POINTS
            .iter()
            .find(|p| p.id == self)
            .unwrap_or(&FEATURE_POINTS[0])
    }
}

impl fmt::Display for FeaturePointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.group, self.index)
    }
}

impl fmt::Debug for FeaturePointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FP{}.{}", self.group, self.index)
    }
}

/// The text is not the name of one of the 84 feature points.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not an MPEG-4 feature point (expected group.index, e.g. 2.1 or 9.15)")]
pub struct ParseFeaturePointError(pub String);

impl FromStr for FeaturePointId {
    type Err = ParseFeaturePointError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = || ParseFeaturePointError(s.to_owned());
        let (g, i) = s.split_once('.').ok_or_else(err)?;
        let all_digits =
            |t: &str| !t.is_empty() && t.len() <= 2 && t.bytes().all(|b| b.is_ascii_digit());
        if !all_digits(g) || !all_digits(i) {
            return Err(err());
        }
        let g: u8 = g.parse().map_err(|_| err())?;
        let i: u8 = i.parse().map_err(|_| err())?;
        FeaturePointId::new(g, i).ok_or_else(err)
    }
}

/// How well the public sources back a point's location.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Confidence {
    /// Two or more independent sources agree.
    High,
    /// One numbered source, or several that give the name without a number.
    Medium,
    /// From the standard's list as remembered; check before relying on the exact location.
    Low,
}

/// One row of the feature-point table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeaturePointInfo {
    /// The point.
    pub id: FeaturePointId,
    /// Where it is on the face.
    pub description: &'static str,
    /// How well this location is backed.
    pub confidence: Confidence,
}

use Confidence::{High as H, Low as L, Medium as M};

const fn p(
    group: u8,
    index: u8,
    description: &'static str,
    confidence: Confidence,
) -> FeaturePointInfo {
    FeaturePointInfo {
        id: FeaturePointId::from_parts(group, index),
        description,
        confidence,
    }
}

/// The feature-point table in group order. ISO/IEC 14496-2 Annex C.
#[rustfmt::skip]
pub static FEATURE_POINTS: [FeaturePointInfo; 84] = [
    p(2, 1, "bottom of the chin", H),
    p(2, 2, "middle of the inner upper-lip contour", H),
    p(2, 3, "middle of the inner lower-lip contour", H),
    p(2, 4, "left corner of the inner lip contour", H),
    p(2, 5, "right corner of the inner lip contour", H),
    p(2, 6, "inner upper lip, midway between 2.2 and 2.4", H),
    p(2, 7, "inner upper lip, midway between 2.2 and 2.5", H),
    p(2, 8, "inner lower lip, midway between 2.3 and 2.4", H),
    p(2, 9, "inner lower lip, midway between 2.3 and 2.5", H),
    p(2, 10, "chin boss", H),
    p(2, 11, "chin, left corner", L),
    p(2, 12, "chin, right corner", L),
    p(2, 13, "left corner of the jaw bone", L),
    p(2, 14, "right corner of the jaw bone", L),
    p(3, 1, "centre of the left upper eyelid (inner contour)", H),
    p(3, 2, "centre of the right upper eyelid (inner contour)", H),
    p(3, 3, "centre of the left lower eyelid (inner contour)", H),
    p(3, 4, "centre of the right lower eyelid (inner contour)", H),
    p(3, 5, "centre of the left pupil", H),
    p(3, 6, "centre of the right pupil", H),
    p(3, 7, "left eye, outer corner", M),
    p(3, 8, "right eye, inner corner", M),
    p(3, 9, "centre of the left lower eyelid, outer contour", L),
    p(3, 10, "centre of the right lower eyelid, outer contour", L),
    p(3, 11, "left eye, inner corner", M),
    p(3, 12, "right eye, outer corner", M),
    p(3, 13, "centre of the left upper eyelid, outer contour", L),
    p(3, 14, "centre of the right upper eyelid, outer contour", L),
    p(4, 1, "left eyebrow, inner end", H),
    p(4, 2, "right eyebrow, inner end", H),
    p(4, 3, "left eyebrow, middle (uppermost point)", H),
    p(4, 4, "right eyebrow, middle (uppermost point)", H),
    p(4, 5, "left eyebrow, outer end", H),
    p(4, 6, "right eyebrow, outer end", H),
    p(5, 1, "centre of the left cheek", H),
    p(5, 2, "centre of the right cheek", H),
    p(5, 3, "left cheek bone", H),
    p(5, 4, "right cheek bone", H),
    p(6, 1, "tongue tip", H),
    p(6, 2, "centre of the tongue body", H),
    p(6, 3, "left border of the tongue", M),
    p(6, 4, "right border of the tongue", M),
    p(7, 1, "top of the spine (centre of head rotation)", H),
    p(8, 1, "middle of the outer upper-lip contour", H),
    p(8, 2, "middle of the outer lower-lip contour", H),
    p(8, 3, "left corner of the outer lip contour", H),
    p(8, 4, "right corner of the outer lip contour", H),
    p(8, 5, "outer upper lip, midway between 8.3 and 8.1", H),
    p(8, 6, "outer upper lip, midway between 8.4 and 8.1", H),
    p(8, 7, "outer lower lip, midway between 8.3 and 8.2", H),
    p(8, 8, "outer lower lip, midway between 8.4 and 8.2", H),
    p(8, 9, "right high point of the Cupid's bow", L),
    p(8, 10, "left high point of the Cupid's bow", L),
    p(9, 1, "left nostril border", H),
    p(9, 2, "right nostril border", H),
    p(9, 3, "nose tip", H),
    p(9, 4, "bottom right edge of the nose", L),
    p(9, 5, "bottom left edge of the nose", L),
    p(9, 6, "right upper edge of the nose bone", L),
    p(9, 7, "left upper edge of the nose bone", L),
    p(9, 8, "top of the upper teeth", L),
    p(9, 9, "bottom of the lower teeth", L),
    p(9, 10, "bottom of the upper teeth", L),
    p(9, 11, "top of the lower teeth", L),
    p(9, 12, "middle lower edge of the nose bone (nose bump)", L),
    p(9, 13, "left lower edge of the nose bone", L),
    p(9, 14, "right lower edge of the nose bone", L),
    p(9, 15, "bottom middle edge of the nose (nose-lip junction)", H),
    p(10, 1, "top of the left ear", H),
    p(10, 2, "top of the right ear", H),
    p(10, 3, "back of the left ear", M),
    p(10, 4, "back of the right ear", M),
    p(10, 5, "bottom of the left ear lobe", L),
    p(10, 6, "bottom of the right ear lobe", L),
    p(10, 7, "lower contact point between the left lobe and the face", L),
    p(10, 8, "lower contact point between the right lobe and the face", L),
    p(10, 9, "upper contact point between the left ear and the face", L),
    p(10, 10, "upper contact point between the right ear and the face", L),
    p(11, 1, "middle of the hair-forehead border (trichion)", M),
    p(11, 2, "right hair-forehead border", L),
    p(11, 3, "left hair-forehead border", L),
    p(11, 4, "top of the skull (vertex)", M),
    p(11, 5, "hair thickness above 11.4", L),
    p(11, 6, "back of the skull", L),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_group_sizes() {
        assert_eq!(FEATURE_POINTS.len(), 84);
        let total: u32 = GROUP_SIZES.iter().map(|(_, n)| u32::from(*n)).sum();
        assert_eq!(total, 84);
        let mut k = 0;
        for (g, n) in GROUP_SIZES {
            for i in 1..=n {
                assert_eq!(FEATURE_POINTS[k].id, FeaturePointId::from_parts(g, i));
                assert_eq!(FeaturePointId::new(g, i), Some(FEATURE_POINTS[k].id));
                k += 1;
            }
            assert_eq!(FeaturePointId::new(g, n + 1), None);
            assert_eq!(FeaturePointId::new(g, 0), None);
        }
    }

    #[test]
    fn parse_and_print() {
        for p in &FEATURE_POINTS {
            let text = p.id.to_string();
            assert_eq!(text.parse::<FeaturePointId>(), Ok(p.id));
            assert_eq!(p.id.info().id, p.id);
        }
        for bad in [
            "", "2", "2.", ".1", "1.1", "2.15", "12.1", "2.1.1", "+2.1", "2.01x", "2.0",
        ] {
            assert!(bad.parse::<FeaturePointId>().is_err(), "{bad}");
        }
    }
}
