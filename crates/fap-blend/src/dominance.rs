//! The dominance function: the paper's Eq. 2 (after Cohen and Massaro, 1993), with two
//! extensions defined exactly so that a stream can be recomputed from its trace. The blend
//! of Eq. 3 that weighs the targets by it, and the combination of its layers, are
//! [`crate::blend`]'s.
//!
//! For segment i and FAP p, with times in seconds:
//!
//! ```text
//! D_ip(t) = α_ip · exp(−θ_ip(−) · (t_on − t))   for t < t_on
//! D_ip(t) = α_ip                                for t_on ≤ t ≤ t_off
//! D_ip(t) = α_ip · exp(−θ_ip(+) · (t − t_off))  for t > t_off
//! ```
//!
//! The paper's form is α = 1 and t_on = t_off = t_c. The magnitude α (Cohen and Massaro's
//! original) lets b/p/m dominate their neighbours so that the lips close; the plateau lets
//! an expression hold its target between attainment and release.
//!
//! The generator and the trace use [`Dominance::cut_at`]: that function set to exactly 0
//! where θ·Δt exceeds [`LN_INV_EPSILON`] (where it has fallen below [`EPSILON`] of its
//! magnitude), so that every segment has a bounded support ([`Dominance::support`]): that
//! bounds the lookahead of incremental generation and the cost of a frame.

use fap_format::FapId;

/// Dominance below this fraction of its magnitude is taken as 0 by [`Dominance::cut_at`].
pub const EPSILON: f64 = 1e-4;

/// `ln(1 / EPSILON)`: [`Dominance::cut_at`] is 0 where θ·Δt is larger.
pub const LN_INV_EPSILON: f64 = 9.210_340_371_976_184;

/// Added to [`Dominance::support`] so that float rounding can never make a window narrower
/// than the set where [`Dominance::cut_at`] is not 0, seconds.
const SUPPORT_MARGIN_S: f64 = 1e-6;

/// The dominance parameters of one segment for one FAP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dominance {
    /// Magnitude α (the paper: 1).
    pub alpha: f64,
    /// Anticipatory rate θ(−), per second: how fast dominance rises before t_on.
    pub theta_minus: f64,
    /// Carry-over rate θ(+), per second: how fast it falls after t_off.
    pub theta_plus: f64,
}

impl Dominance {
    /// The dominance at time `t` of a segment whose plateau is `[t_on, t_off]` (the module's
    /// D_ip(t)), with the cut-off: exactly 0 where θ·Δt > [`LN_INV_EPSILON`].
    pub fn cut_at(&self, t_on: f64, t_off: f64, t: f64) -> f64 {
        let x = if t < t_on {
            self.theta_minus * (t_on - t)
        } else if t <= t_off {
            return self.alpha;
        } else {
            self.theta_plus * (t - t_off)
        };
        if x > LN_INV_EPSILON {
            0.0
        } else {
            self.alpha * (-x).exp()
        }
    }

    /// How far before t_on and after t_off [`Dominance::cut_at`] can be non-zero, seconds
    /// (with a small safety margin; 0 for a magnitude of 0).
    pub fn support(&self) -> (f64, f64) {
        if self.alpha <= 0.0 {
            return (0.0, 0.0);
        }
        (
            LN_INV_EPSILON / self.theta_minus + SUPPORT_MARGIN_S,
            LN_INV_EPSILON / self.theta_plus + SUPPORT_MARGIN_S,
        )
    }
}

/// A target and its dominance for one FAP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FapTarget {
    /// The FAP.
    pub fap: FapId,
    /// The target value T_ip, in FAP units.
    pub target: f64,
    /// Its dominance.
    pub dominance: Dominance,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. 2 without the cut-off, written from the module documentation.
    fn eq2(d: &Dominance, t_on: f64, t_off: f64, t: f64) -> f64 {
        if t < t_on {
            d.alpha * (-d.theta_minus * (t_on - t)).exp()
        } else if t <= t_off {
            d.alpha
        } else {
            d.alpha * (-d.theta_plus * (t - t_off)).exp()
        }
    }

    #[test]
    fn dominance_has_a_plateau_and_exponential_flanks() {
        let d = Dominance {
            alpha: 2.0,
            theta_minus: 10.0,
            theta_plus: 5.0,
        };
        assert_eq!(d.cut_at(1.0, 2.0, 1.5), 2.0);
        assert_eq!(d.cut_at(1.0, 2.0, 1.0), 2.0);
        assert_eq!(d.cut_at(1.0, 2.0, 2.0), 2.0);
        assert!((d.cut_at(1.0, 2.0, 0.9) - 2.0 * (-1.0f64).exp()).abs() < 1e-12);
        assert!((d.cut_at(1.0, 2.0, 2.2) - 2.0 * (-1.0f64).exp()).abs() < 1e-12);
        // The support without its margin ends where the dominance falls to EPSILON of α.
        let (before, after) = d.support();
        let edge = |t: f64| eq2(&d, 1.0, 2.0, t);
        assert!((edge(1.0 - (before - SUPPORT_MARGIN_S)) - 2.0 * EPSILON).abs() < 1e-12);
        assert!((edge(2.0 + (after - SUPPORT_MARGIN_S)) - 2.0 * EPSILON).abs() < 1e-12);
    }

    #[test]
    fn the_cut_off_is_exact_and_inside_the_support() {
        assert_eq!(LN_INV_EPSILON, (1.0 / EPSILON).ln());
        let d = Dominance {
            alpha: 3.0,
            theta_minus: 8.0,
            theta_plus: 20.0,
        };
        let (before, after) = d.support();
        // Inside the support the cut function is Eq. 2; just outside it is 0.
        assert_eq!(d.cut_at(1.0, 1.0, 0.95), eq2(&d, 1.0, 1.0, 0.95));
        assert!(d.cut_at(1.0, 1.0, 1.0 - before + 2e-6) > 0.0);
        assert_eq!(d.cut_at(1.0, 1.0, 1.0 - before - 1e-9), 0.0);
        assert_eq!(d.cut_at(1.0, 1.0, 1.0 + after + 1e-9), 0.0);
        assert!(d.cut_at(1.0, 1.0, 1.0 + after - 2e-6) >= 3.0 * EPSILON * 0.99);
    }
}
