//! Dominance blending: the paper's Eq. 2 and Eq. 3 (after Cohen and Massaro, 1993), with
//! two extensions defined exactly so that a stream can be recomputed from its trace.
//!
//! For segment i and FAP p, with times in seconds:
//!
//! ```text
//! D_ip(t) = α_ip · exp(−θ_ip(−) · (t_on − t))   for t < t_on
//! D_ip(t) = α_ip                                for t_on ≤ t ≤ t_off
//! D_ip(t) = α_ip · exp(−θ_ip(+) · (t − t_off))  for t > t_off
//!
//! F_p(t) = Σ_i D_ip(t) · T_ip / Σ_i D_ip(t)     over the segments that define p
//! ```
//!
//! The paper's form is α = 1 and t_on = t_off = t_c. The magnitude α (Cohen and Massaro's
//! original) lets b/p/m dominate their neighbours so that the lips close; the plateau lets
//! an expression hold its target between attainment and release.
//!
//! [`Dominance::at`] is that function exactly. The generator uses [`Dominance::cut_at`],
//! the same function set to exactly 0 where θ·Δt exceeds [`LN_INV_EPSILON`] (where it has
//! fallen below [`EPSILON`] of its magnitude), so that every segment has a bounded support
//! ([`Dominance::support`]): that bounds the lookahead of incremental generation and the
//! cost of a frame.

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
    /// The dominance at time `t` of a segment whose plateau is `[t_on, t_off]`.
    pub fn at(&self, t_on: f64, t_off: f64, t: f64) -> f64 {
        if t < t_on {
            self.alpha * (-self.theta_minus * (t_on - t)).exp()
        } else if t <= t_off {
            self.alpha
        } else {
            self.alpha * (-self.theta_plus * (t - t_off)).exp()
        }
    }

    /// [`Dominance::at`] with the cut-off: exactly 0 where θ·Δt > [`LN_INV_EPSILON`].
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

    /// How long before t_on and after t_off the dominance stays above `epsilon` (in
    /// seconds; infinite for a rate of 0). Beyond that a segment cannot change a blend by
    /// more than `epsilon` relative to its neighbours, which bounds the lookahead of
    /// incremental generation.
    pub fn reach(&self, epsilon: f64) -> (f64, f64) {
        let span = |theta: f64| {
            if self.alpha <= epsilon {
                0.0
            } else if theta > 0.0 {
                (self.alpha / epsilon).ln() / theta
            } else {
                f64::INFINITY
            }
        };
        (span(self.theta_minus), span(self.theta_plus))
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

/// One segment: a viseme occurrence, a silence, the neutral face, or an expression span.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Start of the plateau, seconds.
    pub t_on: f64,
    /// End of the plateau, seconds (equal to `t_on` for visemes).
    pub t_off: f64,
    /// The FAPs this segment defines.
    pub targets: Vec<FapTarget>,
}

/// Eq. 3 for one FAP at time `t`: the dominance-weighted mean of the targets of the
/// segments that define it. `None` when no segment defines it, or all dominances are 0.
pub fn blend(segments: &[Segment], fap: FapId, t: f64) -> Option<f64> {
    let (mut num, mut den) = (0.0, 0.0);
    for s in segments {
        for ft in s.targets.iter().filter(|ft| ft.fap == fap) {
            let d = ft.dominance.at(s.t_on, s.t_off, t);
            num += d * ft.target;
            den += d;
        }
    }
    (den > 0.0 && den.is_finite()).then(|| num / den)
}

/// Eq. 3 for every FAP at time `t` (slot = `FapId::index`).
pub fn blend_all(segments: &[Segment], t: f64) -> [Option<f64>; FapId::COUNT] {
    let mut num = [0.0f64; FapId::COUNT];
    let mut den = [0.0f64; FapId::COUNT];
    for s in segments {
        for ft in &s.targets {
            let d = ft.dominance.at(s.t_on, s.t_off, t);
            num[ft.fap.index()] += d * ft.target;
            den[ft.fap.index()] += d;
        }
    }
    std::array::from_fn(|i| (den[i] > 0.0 && den[i].is_finite()).then(|| num[i] / den[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jaw() -> FapId {
        FapId::OPEN_JAW
    }

    fn seg(t: f64, target: f64, alpha: f64) -> Segment {
        Segment {
            t_on: t,
            t_off: t,
            targets: vec![FapTarget {
                fap: jaw(),
                target,
                dominance: Dominance {
                    alpha,
                    theta_minus: 10.0,
                    theta_plus: 10.0,
                },
            }],
        }
    }

    #[test]
    fn dominance_has_a_plateau_and_exponential_flanks() {
        let d = Dominance {
            alpha: 2.0,
            theta_minus: 10.0,
            theta_plus: 5.0,
        };
        assert_eq!(d.at(1.0, 2.0, 1.5), 2.0);
        assert_eq!(d.at(1.0, 2.0, 1.0), 2.0);
        assert!((d.at(1.0, 2.0, 0.9) - 2.0 * (-1.0f64).exp()).abs() < 1e-12);
        assert!((d.at(1.0, 2.0, 2.2) - 2.0 * (-1.0f64).exp()).abs() < 1e-12);
        let (before, after) = d.reach(1e-6);
        assert!((d.at(1.0, 2.0, 1.0 - before) - 1e-6).abs() < 1e-12);
        assert!((d.at(1.0, 2.0, 2.0 + after) - 1e-6).abs() < 1e-12);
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
        assert_eq!(d.cut_at(1.0, 1.0, 0.95), d.at(1.0, 1.0, 0.95));
        assert!(d.cut_at(1.0, 1.0, 1.0 - before + 2e-6) > 0.0);
        assert_eq!(d.cut_at(1.0, 1.0, 1.0 - before - 1e-9), 0.0);
        assert_eq!(d.cut_at(1.0, 1.0, 1.0 + after + 1e-9), 0.0);
        assert!(d.cut_at(1.0, 1.0, 1.0 + after - 2e-6) >= 3.0 * EPSILON * 0.99);
    }

    #[test]
    fn eq3_is_the_dominance_weighted_mean() {
        let s = [seg(0.0, 0.0, 1.0), seg(0.2, 100.0, 1.0)];
        // Halfway, equal dominance: the mean.
        assert!((blend(&s, jaw(), 0.1).expect("defined") - 50.0).abs() < 1e-9);
        // At a target time the other segment still pulls: exp(-2) / (1 + exp(-2)).
        let w = (-2.0f64).exp();
        assert!((blend(&s, jaw(), 0.2).expect("defined") - 100.0 / (1.0 + w)).abs() < 1e-9);
        assert_eq!(blend_all(&s, 0.1)[jaw().index()], blend(&s, jaw(), 0.1));
        assert_eq!(
            blend(&s, FapId::LOWER_T_MIDLIP, 0.1),
            None,
            "no segment defines FAP 4"
        );
    }

    #[test]
    fn a_large_magnitude_wins_at_its_target() {
        // A b/p/m-like closure (target 0, α 20) between two open vowels (target 300).
        let s = [
            seg(0.0, 300.0, 1.0),
            seg(0.1, 0.0, 20.0),
            seg(0.2, 300.0, 1.0),
        ];
        let at_closure = blend(&s, jaw(), 0.1).expect("defined");
        assert!(at_closure < 300.0 * 0.05, "{at_closure}");
        let paper = [
            seg(0.0, 300.0, 1.0),
            seg(0.1, 0.0, 1.0),
            seg(0.2, 300.0, 1.0),
        ];
        assert!(
            blend(&paper, jaw(), 0.1).expect("defined") > 50.0,
            "with α = 1 the lips do not close"
        );
    }

    #[test]
    fn far_from_every_segment_the_blend_stays_defined_or_says_so() {
        let s = [seg(0.0, 10.0, 1.0)];
        // 50 s away, exp(-500) is tiny but not zero: a lone segment still defines the value.
        assert_eq!(blend(&s, jaw(), 50.0), Some(10.0));
        assert_eq!(blend(&s, jaw(), 1e6), None, "all dominance underflowed");
    }
}
