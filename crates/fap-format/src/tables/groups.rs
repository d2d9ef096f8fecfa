//! FAP groups and the symmetric pairs used for interpolation.
//!
//! ISO/IEC 14496-2 (Visual), Annex C, the FAP grouping (10 groups, the unit of masking in the
//! binary stream), and the decoder's default interpolation of missing FAPs from their
//! left/right and inner/outer counterparts (clause on FAP interpolation).

use super::faps::FapId;

/// One FAP group.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FapGroupInfo {
    /// The group number, 1 to 10.
    pub number: u8,
    /// What the group moves (descriptive; the ISO wording was not available).
    pub name: &'static str,
    /// The first FAP number of the group.
    pub first: u8,
    /// The last FAP number of the group.
    pub last: u8,
}

impl FapGroupInfo {
    /// The FAPs of this group, in order.
    pub fn faps(&self) -> impl Iterator<Item = FapId> + use<> {
        (self.first..=self.last).filter_map(FapId::new)
    }
}

const fn g(number: u8, name: &'static str, first: u8, last: u8) -> FapGroupInfo {
    FapGroupInfo {
        number,
        name,
        first,
        last,
    }
}

/// The ten FAP groups.
pub static FAP_GROUPS: [FapGroupInfo; 10] = [
    g(1, "visemes and expressions", 1, 2),
    g(2, "jaw, chin, inner lips", 3, 18),
    g(3, "eyeballs, pupils, eyelids", 19, 30),
    g(4, "eyebrows", 31, 38),
    g(5, "cheeks", 39, 42),
    g(6, "tongue", 43, 47),
    g(7, "head rotation", 48, 50),
    g(8, "outer lips", 51, 60),
    g(9, "nose", 61, 64),
    g(10, "ears", 65, 68),
];

/// Left/right pairs `(left, right)` by FAP number: a decoder copies a present side to a
/// missing one, value for value (the direction table already mirrors the sides).
pub const LEFT_RIGHT_PAIRS: [(u8, u8); 23] = [
    (6, 7),
    (8, 9),
    (10, 11),
    (12, 13),
    (19, 20),
    (21, 22),
    (23, 24),
    (25, 26),
    (27, 28),
    (29, 30),
    (31, 32),
    (33, 34),
    (35, 36),
    (37, 38),
    (39, 40),
    (41, 42),
    (53, 54),
    (55, 56),
    (57, 58),
    (59, 60),
    (61, 62),
    (65, 66),
    (67, 68),
];

/// Inner/outer lip pairs `(inner, outer)`: inner FAP n and outer FAP n + 47, n = 4 to 13.
pub const INNER_OUTER_PAIRS: [(u8, u8); 10] = [
    (4, 51),
    (5, 52),
    (6, 53),
    (7, 54),
    (8, 55),
    (9, 56),
    (10, 57),
    (11, 58),
    (12, 59),
    (13, 60),
];

/// The other side of a left/right pair, if `fap` belongs to one.
pub fn mirror(fap: FapId) -> Option<FapId> {
    partner(&LEFT_RIGHT_PAIRS, fap)
}

/// The other FAP of an inner/outer lip pair (inner n, outer n + 47), if `fap` belongs to one.
pub fn lip_counterpart(fap: FapId) -> Option<FapId> {
    partner(&INNER_OUTER_PAIRS, fap)
}

/// The other FAP of the pair in `pairs` that holds `fap`.
fn partner(pairs: &[(u8, u8)], fap: FapId) -> Option<FapId> {
    let n = fap.number();
    pairs.iter().find_map(|&(a, b)| match n {
        _ if n == a => FapId::new(b),
        _ if n == b => FapId::new(a),
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::faps::FAPS;

    #[test]
    fn groups_cover_all_faps_once() {
        let mut next = 1;
        for grp in &FAP_GROUPS {
            assert_eq!(grp.first, next);
            for f in grp.faps() {
                assert_eq!(f.info().group, grp.number);
            }
            next = grp.last + 1;
        }
        assert_eq!(next, 69);
    }

    #[test]
    fn left_right_pairs_are_symmetric() {
        for &(l, r) in &LEFT_RIGHT_PAIRS {
            let (li, ri) = (&FAPS[usize::from(l) - 1], &FAPS[usize::from(r) - 1]);
            assert_eq!(li.unit, ri.unit, "{l}/{r}");
            assert_eq!(li.group, ri.group, "{l}/{r}");
            // Names differ only in the side token: `l`/`r` or `lm`/`rm`.
            let side = |name: &str, from: char| -> String {
                name.split('_')
                    .map(|t| match t {
                        "l" | "r" if t.starts_with(from) => "side".to_owned(),
                        "lm" | "rm" if t.starts_with(from) => "side_m".to_owned(),
                        other => other.to_owned(),
                    })
                    .collect::<Vec<_>>()
                    .join("_")
            };
            assert_eq!(side(li.name, 'l'), side(ri.name, 'r'), "{l}/{r}");
            let (lf, rf) = (FapId::new(l), FapId::new(r));
            assert_eq!(lf.and_then(mirror), rf);
            assert_eq!(rf.and_then(mirror), lf);
            // A left point is on the face's left (+x half): its group.index is odd, as in
            // the feature-point table, for every pair but the eyeball rotations, whose two
            // FPs are 3.5 and 3.6.
            let (lp, rp) = (li.feature_points[0], ri.feature_points[0]);
            assert_eq!(lp.group(), rp.group());
            assert_ne!(lp, rp, "{l}/{r}");
        }
        assert_eq!(FapId::new(3).and_then(mirror), None);
    }

    #[test]
    fn inner_outer_pairs_share_unit_and_direction() {
        for &(i, o) in &INNER_OUTER_PAIRS {
            assert_eq!(o, i + 47);
            let (ii, oi) = (&FAPS[usize::from(i) - 1], &FAPS[usize::from(o) - 1]);
            assert_eq!(ii.unit, oi.unit, "{i}/{o}");
            assert_eq!(ii.direction, oi.direction, "{i}/{o}");
            assert_eq!(ii.group, 2);
            assert_eq!(oi.group, 8);
            let (fi, fo) = (FapId::new(i), FapId::new(o));
            assert_eq!(fi.and_then(lip_counterpart), fo);
            assert_eq!(fo.and_then(lip_counterpart), fi);
        }
        assert_eq!(FapId::new(3).and_then(lip_counterpart), None);
    }
}
