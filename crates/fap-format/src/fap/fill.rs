//! Filling in missing FAPs from their symmetric counterparts.
//!
//! These are opt-in steps: the reader never changes what the file holds.

use super::frame::Frame;
use crate::tables::faps::FapId;
use crate::tables::groups::{INNER_OUTER_PAIRS, LEFT_RIGHT_PAIRS};

/// Which rules to fill by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FillRules {
    /// The standard decoder's rules: a FAP absent from the mask takes the value of its
    /// present counterpart; inner/outer lips both ways for all ten pairs. Default.
    #[default]
    Standard,
    /// Xface 1.0 (`adjustFAPs`): by value, not mask. If exactly one of a pair is non-zero it
    /// is copied to the other; both ways for FAPs 4-11/51-58, inner to outer only for
    /// 12/59 and 13/60.
    Xface,
}

fn id(n: u8) -> FapId {
    FapId::new(n).unwrap_or(FapId::VISEME)
}

/// Copies inner-lip FAPs (4-13) to their outer counterparts (51-60) and back where only
/// one of a pair is there. Returns how many values were filled in.
pub fn inner_outer(frame: &mut Frame, rules: FillRules) -> usize {
    let mut filled = 0;
    for &(inner, outer) in &INNER_OUTER_PAIRS {
        let (i, o) = (id(inner), id(outer));
        match rules {
            FillRules::Standard => filled += copy_missing(frame, i, o),
            FillRules::Xface => {
                let (vi, vo) = (frame.value_or_zero(i), frame.value_or_zero(o));
                let both_ways = inner <= 11;
                if vi != 0.0 && vo == 0.0 {
                    frame.put(o, vi);
                    filled += 1;
                } else if vo != 0.0 && vi == 0.0 && both_ways {
                    frame.put(i, vo);
                    filled += 1;
                }
            }
        }
    }
    filled
}

/// The standard decoder's whole fill, as a renderer applies it to every frame: left/right,
/// then inner/outer by [`FillRules::Standard`]. Returns how many values were filled in.
pub fn standard(frame: &mut Frame) -> usize {
    left_right(frame) + inner_outer(frame, FillRules::Standard)
}

/// Copies a present left/right FAP to its missing other side (standard decoder rule; Xface
/// does not do this). Returns how many values were filled in.
pub fn left_right(frame: &mut Frame) -> usize {
    LEFT_RIGHT_PAIRS
        .iter()
        .map(|&(l, r)| copy_missing(frame, id(l), id(r)))
        .sum()
}

fn copy_missing(frame: &mut Frame, a: FapId, b: FapId) -> usize {
    match (frame.get(a), frame.get(b)) {
        (Some(v), None) => {
            frame.put(b, v);
            1
        }
        (None, Some(v)) => {
            frame.put(a, v);
            1
        }
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(values: &[(u8, f32)]) -> Frame {
        let mut f = Frame::new(0);
        for &(n, v) in values {
            f.put(id(n), v);
        }
        f
    }

    #[test]
    fn standard_inner_outer_both_ways() {
        let mut f = frame(&[(5, -46.0), (57, 3.0), (12, 7.0), (60, 9.0)]);
        assert_eq!(inner_outer(&mut f, FillRules::Standard), 4);
        assert_eq!(f.get(id(52)), Some(-46.0));
        assert_eq!(f.get(id(10)), Some(3.0));
        assert_eq!(f.get(id(59)), Some(7.0));
        assert_eq!(f.get(id(13)), Some(9.0));
    }

    #[test]
    fn xface_rules_are_by_value_and_one_way_for_corners() {
        // The verified Xface example: FAP52 unmasked takes FAP5's -46; FAP57 takes FAP10's -48.
        let mut f = frame(&[(5, -46.0), (10, -48.0), (60, 9.0), (4, 0.0), (51, 2.0)]);
        assert_eq!(inner_outer(&mut f, FillRules::Xface), 3);
        assert_eq!(f.get(id(52)), Some(-46.0));
        assert_eq!(f.get(id(57)), Some(-48.0));
        assert_eq!(
            f.get(id(4)),
            Some(2.0),
            "a present zero counts as missing in Xface"
        );
        assert_eq!(
            f.get(id(13)),
            None,
            "outer to inner corner copies are off in Xface"
        );
    }

    #[test]
    fn left_right_copies_to_the_missing_side() {
        let mut f = frame(&[(31, 40.0), (36, -5.0), (19, 10.0), (20, 12.0)]);
        assert_eq!(left_right(&mut f), 2);
        assert_eq!(f.get(id(32)), Some(40.0));
        assert_eq!(f.get(id(35)), Some(-5.0));
        assert_eq!(f.get(id(20)), Some(12.0));
    }
}
