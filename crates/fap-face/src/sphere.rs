//! The sphere through a set of points: the eyeballs' shape, for the deformer's lids and for
//! the contact measures. The one home of that fit in this crate.
//!
//! An eyeball mesh is often only the visible cap of a sphere (Song's reaches 3.6 units
//! behind its centre and 12.9 in front), so the mean of its vertices lies well in front of
//! the sphere's centre. [`fit`] solves for the sphere in the least-squares sense instead
//! (the algebraic fit: `|p|² = 2 c·p + k` for every point p, solved for c and k).

use glam::{DVec3, Vec3};

/// The centre and radius of the sphere that best passes through `points` (least squares),
/// the radius the mean distance of the points from that centre. Points that fix no sphere
/// (all on one plane or line, or a cap so flat that its centre would lie more than
/// [`FLAT_CAP`] times the points' spread away) get the mean as centre instead. `None` when
/// there are no points, they are all at one place, or they are not finite.
pub(crate) fn fit(points: &[[f32; 3]]) -> Option<([f32; 3], f32)> {
    if points.is_empty() {
        return None;
    }
    let n = points.len() as f64;
    let p: Vec<DVec3> = points.iter().map(|p| Vec3::from(*p).as_dvec3()).collect();
    let mean = p.iter().copied().sum::<DVec3>() / n;
    let spread = p.iter().map(|q| q.distance(mean)).fold(0.0, f64::max);
    if !(spread.is_finite() && spread > 1e-6) {
        return None;
    }
    // In coordinates about the mean, scaled to the spread, for a well-conditioned system.
    let q: Vec<DVec3> = p.iter().map(|q| (*q - mean) / spread).collect();
    let centre = least_squares_centre(&q)
        .filter(|c| c.length() <= FLAT_CAP)
        .map_or(mean, |c| mean + c * spread);
    let radius = p.iter().map(|q| q.distance(centre)).sum::<f64>() / n;
    let (centre, radius) = (centre.as_vec3(), radius as f32);
    (centre.is_finite() && radius.is_finite() && radius > 1e-6).then_some((centre.into(), radius))
}

/// How far (in the points' spread) a fitted centre may lie from the points' mean before the
/// points count as too flat to fix a sphere.
pub(crate) const FLAT_CAP: f64 = 10.0;

/// The centre c of the sphere `|q|² = 2 c·q + k` nearest `q` in the least-squares sense,
/// from the 4×4 normal equations; `None` when they are singular (coplanar points).
fn least_squares_centre(q: &[DVec3]) -> Option<DVec3> {
    let mut a = [[0.0f64; 5]; 4];
    for p in q {
        let row = [2.0 * p.x, 2.0 * p.y, 2.0 * p.z, 1.0];
        let rhs = p.length_squared();
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] += row[i] * row[j];
            }
            a[i][4] += row[i] * rhs;
        }
    }
    // Gauss-Jordan elimination with partial pivoting.
    let scale = a
        .iter()
        .map(|r| r[..4].iter().fold(0.0, |m: f64, v| m.max(v.abs())))
        .fold(0.0, f64::max);
    for c in 0..4 {
        let pivot = (c..4).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        a.swap(c, pivot);
        if !a[c][c].is_finite() || a[c][c].abs() <= 1e-9 * scale {
            return None;
        }
        for r in 0..4 {
            if r != c {
                let f = a[r][c] / a[c][c];
                let pivot_row = a[c];
                for (x, y) in a[r].iter_mut().zip(pivot_row) {
                    *x -= f * y;
                }
            }
        }
    }
    let c = DVec3::new(a[0][4] / a[0][0], a[1][4] / a[1][1], a[2][4] / a[2][2]);
    c.is_finite().then_some(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points of the sphere of `centre` and `radius` whose z is at least `z_min` radii
    /// (a cap when above −1).
    fn cap(centre: [f32; 3], radius: f32, z_min: f32) -> Vec<[f32; 3]> {
        let mut out = Vec::new();
        for i in 0..=12 {
            for j in 0..24 {
                let theta = std::f32::consts::PI * i as f32 / 12.0;
                let phi = std::f32::consts::TAU * j as f32 / 24.0;
                let d = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                );
                if d.z >= z_min {
                    out.push((Vec3::from(centre) + radius * d).to_array());
                }
            }
        }
        out
    }

    #[test]
    fn a_cap_of_a_sphere_gives_the_whole_sphere() {
        for z_min in [-1.0, -0.3, 0.2] {
            let (c, r) = fit(&cap([1.0, 2.0, 3.0], 5.0, z_min)).expect("a sphere");
            assert!(
                Vec3::from(c).distance(Vec3::new(1.0, 2.0, 3.0)) < 1e-4,
                "{c:?}"
            );
            assert!((r - 5.0).abs() < 1e-4, "{r}");
        }
    }

    #[test]
    fn points_that_fix_no_sphere_fall_back_to_their_mean() {
        // A flat square: no sphere, the mean and the mean distance.
        let square = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [2.0, 2.0, 0.0],
        ];
        let (c, r) = fit(&square).expect("a fallback sphere");
        assert_eq!(c, [1.0, 1.0, 0.0]);
        assert!((r - 2f32.sqrt()).abs() < 1e-6);
        assert_eq!(fit(&[]), None);
        assert_eq!(fit(&[[1.0, 1.0, 1.0]; 3]), None);
        assert_eq!(fit(&[[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]]), None);
    }
}
