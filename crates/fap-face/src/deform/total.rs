//! [`Total`]: an `f32` ordered by [`f32::total_cmp`], so that distances and heights can key
//! the priority queues of the walks over a mesh's edges (`lip_fill`, `slope`).

use std::cmp::Ordering;

/// An `f32` with a total order (`f32::total_cmp`: NaN sorts past every number).
#[derive(Clone, Copy, Debug)]
pub(super) struct Total(pub(super) f32);

impl PartialEq for Total {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Total {}

impl PartialOrd for Total {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Total {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// A strip of quads along x, one unit apart: columns 0..n, rows y = 0 and y = 1 (the
/// walks' tests' mesh).
#[cfg(test)]
pub(super) fn strip(n: u32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for i in 0..n {
        p.push([i as f32, 0.0, 0.0]);
        p.push([i as f32, 1.0, 0.0]);
    }
    let mut t = Vec::new();
    for i in 0..n - 1 {
        let (a, b, c, d) = (2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1);
        t.push([a, b, c]);
        t.push([a, c, d]);
    }
    (p, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn totals_order_as_numbers_and_nan_sorts_last() {
        let mut v = [Total(2.0), Total(f32::NAN), Total(-1.0), Total(0.5)];
        v.sort();
        assert_eq!(v[0].0, -1.0);
        assert_eq!(v[2].0, 2.0);
        assert!(v[3].0.is_nan());
    }
}
