//! The set of frame numbers seen so far, as sorted disjoint ranges.
//!
//! A stream numbered 0..N in order is one range, so memory stays constant for well-formed
//! files; it grows only with the number of gaps.

#[derive(Debug, Default)]
pub(crate) struct FrameSet {
    /// Sorted, disjoint, non-adjacent inclusive ranges.
    ranges: Vec<(u32, u32)>,
    len: u64,
}

impl FrameSet {
    /// Adds `n`; returns false if it was already there.
    pub(crate) fn insert(&mut self, n: u32) -> bool {
        // Fast path: extends the last range (in-order streams).
        if let Some(last) = self.ranges.last_mut() {
            if last.1 < n {
                if last.1 + 1 == n {
                    last.1 = n;
                } else {
                    self.ranges.push((n, n));
                }
                self.len += 1;
                return true;
            }
        } else {
            self.ranges.push((n, n));
            self.len = 1;
            return true;
        }
        // The first range whose end is >= n.
        let i = self.ranges.partition_point(|r| r.1 < n);
        if let Some(r) = self.ranges.get(i)
            && r.0 <= n
        {
            return false;
        }
        let joins_prev = i > 0 && self.ranges[i - 1].1 + 1 == n;
        let joins_next = self.ranges.get(i).is_some_and(|r| r.0 == n + 1);
        match (joins_prev, joins_next) {
            (true, true) => {
                self.ranges[i - 1].1 = self.ranges[i].1;
                self.ranges.remove(i);
            }
            (true, false) => self.ranges[i - 1].1 = n,
            (false, true) => self.ranges[i].0 = n,
            (false, false) => self.ranges.insert(i, (n, n)),
        }
        self.len += 1;
        true
    }

    /// How many distinct numbers.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_repeats_in_any_order() {
        let mut s = FrameSet::default();
        for n in [0, 1, 2, 5, 4, 3, 9, 7] {
            assert!(s.insert(n), "{n}");
        }
        assert_eq!(s.ranges, vec![(0, 5), (7, 7), (9, 9)]);
        for n in [0, 3, 5, 7, 9] {
            assert!(!s.insert(n), "{n}");
        }
        assert!(s.insert(8));
        assert_eq!(s.ranges, vec![(0, 5), (7, 9)]);
        assert_eq!(s.len(), 9);
    }
}
