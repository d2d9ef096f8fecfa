//! `fap_mask_type` 2: the FAPs a group of pictures leaves out and the decoder fills in.
//!
//! A FAP group whose mask type is 2 sends a mask, and each FAP of that group left out of it
//! is interpolated by the decoder when its counterpart is sent: first from the other side of
//! a left/right pair, then, for lip FAPs still missing, from the inner/outer counterpart
//! (which may itself have been filled by the first pass). These are the standard decoder's
//! default interpolation rules (`../shared/docs/mpeg4-tables.md` §5.2 and §5.3), applied only
//! where the stream asks for them, so a group with mask type 1 keeps its absent FAPs absent.

use crate::FapId;
use crate::fap::{FapMask, Frame};
use crate::tables::groups::{
    FAP_GROUPS, INNER_OUTER_PAIRS, LEFT_RIGHT_PAIRS, lip_counterpart, mirror,
};

/// How many pairs a plan can copy within: the left/right and the inner/outer pairs.
pub const PAIRS: usize = LEFT_RIGHT_PAIRS.len() + INNER_OUTER_PAIRS.len();

/// Every pair a plan can copy within, with its index below [`PAIRS`].
pub fn pairs() -> impl Iterator<Item = (usize, FapId, FapId)> {
    LEFT_RIGHT_PAIRS
        .iter()
        .chain(&INNER_OUTER_PAIRS)
        .enumerate()
        .filter_map(|(k, &(a, b))| Some((k, FapId::new(a)?, FapId::new(b)?)))
}

/// The index of the pair of `a` and `b` (either way round), if they are one.
pub fn pair_index(a: FapId, b: FapId) -> Option<usize> {
    pairs().find_map(|(k, x, y)| ((x, y) == (a, b) || (x, y) == (b, a)).then_some(k))
}

/// A set of FAP groups, bit `n - 1` for group `n`.
pub type GroupSet = u16;

/// The group bit of a FAP.
pub fn group_bit(fap: FapId) -> GroupSet {
    1 << (fap.info().group - 1)
}

/// The FAPs a decoder fills in for one group of pictures, in the order it copies them.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Interpolation {
    /// `(target, source)`: the target takes the source's decoded value.
    copies: Vec<(FapId, FapId)>,
    filled: FapMask,
}

impl Interpolation {
    /// What the decoder fills when `sent` FAPs are coded and the groups in `groups` have
    /// mask type 2.
    pub fn plan(sent: FapMask, groups: GroupSet) -> Interpolation {
        let mut plan = Interpolation::default();
        if groups == 0 {
            return plan;
        }
        let targets = || {
            FAP_GROUPS
                .iter()
                .filter(|g| groups & (1 << (g.number - 1)) != 0)
                .flat_map(|g| g.faps())
                .filter(|f| !sent.contains(*f))
        };
        for t in targets() {
            if let Some(s) = mirror(t).filter(|s| sent.contains(*s)) {
                plan.push(t, s);
            }
        }
        let after_first = plan.filled;
        for t in targets().filter(|t| !after_first.contains(*t)) {
            if let Some(s) =
                lip_counterpart(t).filter(|s| sent.contains(*s) || after_first.contains(*s))
            {
                plan.push(t, s);
            }
        }
        plan
    }

    fn push(&mut self, target: FapId, source: FapId) {
        self.copies.push((target, source));
        self.filled.insert(target);
    }

    /// The `(target, source)` copies, in order.
    pub fn copies(&self) -> &[(FapId, FapId)] {
        &self.copies
    }

    /// The FAPs filled in.
    pub fn filled(&self) -> FapMask {
        self.filled
    }

    /// Fills `frame`'s missing FAPs from their sources.
    pub fn apply(&self, frame: &mut Frame) {
        for &(t, s) in &self.copies {
            if let Some(v) = frame.get(s) {
                frame.put(t, v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(n: u8) -> FapId {
        FapId::new(n).expect("a FAP")
    }

    fn mask(faps: &[u8]) -> FapMask {
        let mut m = FapMask::EMPTY;
        faps.iter().for_each(|&n| m.insert(id(n)));
        m
    }

    #[test]
    fn only_groups_with_type_2_are_filled() {
        let sent = mask(&[6, 12, 31]);
        assert_eq!(Interpolation::plan(sent, 0).filled(), FapMask::EMPTY);
        let plan = Interpolation::plan(sent, group_bit(id(6)));
        assert_eq!(plan.filled(), mask(&[7, 13]));
        assert_eq!(plan.copies(), &[(id(7), id(6)), (id(13), id(12))]);
    }

    #[test]
    fn lips_fill_from_the_other_contour_after_the_sides() {
        // 12 sent alone: 13 from 12 (left/right), then 59 from 12 and 60 from 13.
        let plan = Interpolation::plan(mask(&[12]), group_bit(id(12)) | group_bit(id(59)));
        assert_eq!(plan.filled(), mask(&[13, 59, 60]));
        let mut f = Frame::new(0);
        f.put(id(12), 7.0);
        plan.apply(&mut f);
        for n in [12, 13, 59, 60] {
            assert_eq!(f.get(id(n)), Some(7.0), "FAP {n}");
        }
        // Group 8 with type 2 and nothing sent still fills from the inner lips.
        let plan = Interpolation::plan(mask(&[4, 5]), group_bit(id(51)));
        assert_eq!(plan.filled(), mask(&[51, 52]));
    }

    #[test]
    fn every_copy_a_plan_makes_has_a_pair_index() {
        assert_eq!(pairs().count(), PAIRS);
        let everything = Interpolation::plan(mask(&[6, 8, 10, 12, 19, 31, 53, 61]), 0x3ff);
        assert!(!everything.copies().is_empty());
        for &(t, s) in everything.copies() {
            let i = pair_index(t, s).expect("a pair");
            assert!(i < PAIRS);
        }
        assert_eq!(pair_index(id(7), id(6)), Some(0));
        assert_eq!(pair_index(id(6), id(7)), Some(0));
        assert_eq!(pair_index(id(13), id(60)), Some(PAIRS - 1));
        assert_eq!(pair_index(id(3), id(4)), None);
    }

    #[test]
    fn nothing_fills_without_a_sent_counterpart() {
        let plan = Interpolation::plan(mask(&[3, 14]), group_bit(id(3)));
        assert_eq!(plan.filled(), FapMask::EMPTY);
    }
}
