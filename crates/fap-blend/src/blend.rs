//! Eq. 3, the dominance-weighted blend, and the rule that combines its layers: the one home
//! of both. The generator's frames ([`crate::batch::FrameBatch`]) and the trace's
//! recomputation ([`crate::generate::Trace::recompute`]) blend through it.
//!
//! For FAP p at time t, over the segments i that define p (dominance D_ip, target T_ip, see
//! [`crate::dominance`]):
//!
//! ```text
//! F_p(t) = Σ_i D_ip(t) · T_ip / Σ_i D_ip(t)
//! ```
//!
//! - [`BlendMode::Paper`]: one sum over all segments.
//! - [`BlendMode::Layered`]: one sum over the speech segments (visemes, silences) and one
//!   over the face segments (neutral, expressions) ([`BlendMode::layer`]). A FAP defined by
//!   one layer takes that layer's value; a FAP defined by both takes the speech value plus
//!   the face value, except the vertical lip FAPs 3, 4, 5, 8, 9, 10, 11 ([`CLOSURE_FAPS`]),
//!   where the face value is scaled by (1 − c), c twice the strongest b/p/m dominance there
//!   relative to its own magnitude, at most 1 (so 1 while that dominance is above half its
//!   peak, the frames around the b/p/m's target time, then fading with its flanks): under a
//!   smile or a surprised jaw, b/p/m still close the lips fully.
//!
//! [`Sums`] holds one FAP's sums; the generator's batches hold every FAP's, laid out for
//! their inner loop, and give them back as [`Sums`] to combine.

use fap_format::FapId;
use serde::{Deserialize, Serialize};

/// The vertical lip FAPs whose face-layer value yields to b/p/m closure in layered mode.
pub const CLOSURE_FAPS: [FapId; 7] = [
    FapId::OPEN_JAW,
    FapId::LOWER_T_MIDLIP,
    FapId::RAISE_B_MIDLIP,
    FapId::LOWER_T_LIP_LM,
    FapId::LOWER_T_LIP_RM,
    FapId::RAISE_B_LIP_LM,
    FapId::RAISE_B_LIP_RM,
];

/// How visemes and expressions are combined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BlendMode {
    /// The paper: one Eq. 3 over all segments.
    Paper,
    /// Speech and face blended apart, then added with the closure rule. Default: the
    /// expression's mouth stays visible through speech (see `docs/model.md`).
    #[default]
    Layered,
}

/// The sums a segment's terms go to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// Visemes and silences, and in paper mode every segment.
    Speech = 0,
    /// The neutral face and the expressions, in layered mode.
    Face = 1,
}

impl Layer {
    /// The layer's index in per-layer arrays (0 speech, 1 face).
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }
}

impl BlendMode {
    /// The layer of a segment: a speech segment (viseme, silence) is in the speech layer;
    /// a face segment (neutral, expression) is in the face layer in layered mode and in
    /// the one sum of paper mode otherwise.
    #[inline]
    pub fn layer(self, speech: bool) -> Layer {
        if speech || self == BlendMode::Paper {
            Layer::Speech
        } else {
            Layer::Face
        }
    }
}

/// The Eq. 3 sums of one FAP at one time: a numerator and a denominator for each layer, and
/// the strongest b/p/m dominance of the speech layer relative to its own magnitude.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sums {
    num: [f64; 2],
    den: [f64; 2],
    bpm_peak: f64,
}

impl Sums {
    /// Adds a segment's term: its dominance `d` (of magnitude `alpha`) and `target`, in
    /// `layer` (`bpm` for a b/p/m viseme). A dominance of 0 adds nothing.
    pub fn add(&mut self, layer: Layer, bpm: bool, d: f64, target: f64, alpha: f64) {
        if d == 0.0 {
            return;
        }
        let l = layer.index();
        self.num[l] += d * target;
        self.den[l] += d;
        if bpm && layer == Layer::Speech && alpha > 0.0 {
            self.bpm_peak = self.bpm_peak.max(d / alpha);
        }
    }

    /// FAP `fap`'s blended value (before rounding) in `mode`; 0 when no term with a
    /// dominance above 0 was added.
    pub fn value(&self, mode: BlendMode, fap: FapId) -> f64 {
        let layer = |l: Layer| {
            let i = l.index();
            (self.den[i] > 0.0).then(|| self.num[i] / self.den[i])
        };
        match (mode, layer(Layer::Speech), layer(Layer::Face)) {
            (_, None, None) => 0.0,
            (BlendMode::Paper, Some(v), _) | (_, Some(v), None) => v,
            (_, None, Some(e)) => e,
            (BlendMode::Layered, Some(v), Some(e)) => {
                if CLOSURE_FAPS.contains(&fap) {
                    v + e * (1.0 - (2.0 * self.bpm_peak).clamp(0.0, 1.0))
                } else {
                    v + e
                }
            }
        }
    }
}

/// Slots of [`SumsByFap`]: a power of two above [`FapId::COUNT`], so that a term's slot,
/// taken modulo this, needs no bounds check (only the first `FapId::COUNT` are used).
const SLOTS: usize = 128;

/// The [`Sums`] of every FAP at one time, laid out by field (slot = `FapId::index`) so that
/// a segment's terms are a multiply and two adds each.
#[derive(Clone, Debug)]
pub(crate) struct SumsByFap {
    /// Numerators, by [`Layer::index`].
    num: [[f64; SLOTS]; 2],
    /// Denominators, by layer as `num`.
    den: [[f64; SLOTS]; 2],
    /// The strongest b/p/m dominance relative to its magnitude.
    bpm_peak: [f64; SLOTS],
}

impl SumsByFap {
    /// All sums 0.
    pub(crate) fn new() -> SumsByFap {
        SumsByFap {
            num: [[0.0; SLOTS]; 2],
            den: [[0.0; SLOTS]; 2],
            bpm_peak: [0.0; SLOTS],
        }
    }

    /// The sums of slot `i`, which are set to 0 for the next frame.
    pub(crate) fn take(&mut self, i: usize) -> Sums {
        let i = i % SLOTS;
        let sums = Sums {
            num: [self.num[0][i], self.num[1][i]],
            den: [self.den[0][i], self.den[1][i]],
            bpm_peak: self.bpm_peak[i],
        };
        for layer in 0..2 {
            self.num[layer][i] = 0.0;
            self.den[layer][i] = 0.0;
        }
        self.bpm_peak[i] = 0.0;
        sums
    }

    /// Adds a segment's terms in `layer` (`bpm` for a b/p/m viseme), term k for slot
    /// `slot[k]` with magnitude `alpha[k]` and target `target[k]`, as [`Sums::add`] does
    /// for each: dominance α on the plateau (`e` is `None`), α·`e` off it. A term of
    /// dominance 0 adds nothing (a sum is never −0, so adding ±0 leaves it as it is), so
    /// none is tested for it.
    #[inline]
    pub(crate) fn add_terms(
        &mut self,
        layer: Layer,
        bpm: bool,
        slot: &[u8],
        alpha: &[f64],
        target: &[f64],
        e: Option<f64>,
    ) {
        let l = layer.index();
        let (num, den) = (&mut self.num[l], &mut self.den[l]);
        let weight = |a: f64| match e {
            Some(e) => a * e,
            None => a,
        };
        if bpm && layer == Layer::Speech {
            let peak = &mut self.bpm_peak;
            for ((&i, &a), &tv) in slot.iter().zip(alpha).zip(target) {
                let d = weight(a);
                let i = usize::from(i) % SLOTS;
                num[i] += d * tv;
                den[i] += d;
                if a > 0.0 && d != 0.0 {
                    peak[i] = peak[i].max(d / a);
                }
            }
        } else {
            for ((&i, &a), &tv) in slot.iter().zip(alpha).zip(target) {
                let d = weight(a);
                let i = usize::from(i) % SLOTS;
                num[i] += d * tv;
                den[i] += d;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dominance::Dominance;

    fn jaw() -> FapId {
        FapId::OPEN_JAW
    }

    /// Eq. 3 for the jaw at `t` over single-target segments `(t_c, target, α)`, all in the
    /// speech layer, none a b/p/m.
    fn blend(segments: &[(f64, f64, f64)], t: f64) -> f64 {
        let mut sums = Sums::default();
        for &(t_c, target, alpha) in segments {
            let d = Dominance {
                alpha,
                theta_minus: 10.0,
                theta_plus: 10.0,
            }
            .cut_at(t_c, t_c, t);
            sums.add(Layer::Speech, false, d, target, alpha);
        }
        sums.value(BlendMode::Paper, jaw())
    }

    #[test]
    fn eq3_is_the_dominance_weighted_mean() {
        let s = [(0.0, 0.0, 1.0), (0.2, 100.0, 1.0)];
        // Halfway, equal dominance: the mean.
        assert!((blend(&s, 0.1) - 50.0).abs() < 1e-9);
        // At a target time the other segment still pulls: exp(-2) / (1 + exp(-2)).
        let w = (-2.0f64).exp();
        assert!((blend(&s, 0.2) - 100.0 / (1.0 + w)).abs() < 1e-9);
        // Past the cut-off of every segment nothing defines the value: 0.
        assert_eq!(blend(&s, 50.0), 0.0);
    }

    #[test]
    fn a_large_magnitude_wins_at_its_target() {
        // A b/p/m-like closure (target 0, α 20) between two open vowels (target 300).
        let s = [(0.0, 300.0, 1.0), (0.1, 0.0, 20.0), (0.2, 300.0, 1.0)];
        let at_closure = blend(&s, 0.1);
        assert!(at_closure < 300.0 * 0.05, "{at_closure}");
        let paper = [(0.0, 300.0, 1.0), (0.1, 0.0, 1.0), (0.2, 300.0, 1.0)];
        assert!(
            blend(&paper, 0.1) > 50.0,
            "with α = 1 the lips do not close"
        );
    }

    #[test]
    fn the_layers_add_and_bpm_closes_the_lips_under_a_face() {
        assert_eq!(BlendMode::Paper.layer(false), Layer::Speech);
        assert_eq!(BlendMode::Layered.layer(false), Layer::Face);
        assert_eq!(BlendMode::Layered.layer(true), Layer::Speech);
        let mut sums = Sums::default();
        sums.add(Layer::Speech, false, 1.0, 10.0, 1.0);
        sums.add(Layer::Face, false, 2.0, 40.0, 2.0);
        // Not a closure FAP: speech plus face.
        assert_eq!(
            sums.value(BlendMode::Layered, FapId::STRETCH_L_CORNERLIP),
            50.0
        );
        // A closure FAP with no b/p/m: the same.
        assert_eq!(sums.value(BlendMode::Layered, jaw()), 50.0);
        // A b/p/m at a quarter of its magnitude halves the face value; at half, none is left.
        let mut quarter = sums;
        quarter.add(Layer::Speech, true, 0.5, 10.0, 2.0);
        let speech = (10.0 + 5.0) / 1.5;
        assert!((quarter.value(BlendMode::Layered, jaw()) - (speech + 20.0)).abs() < 1e-12);
        let mut half = sums;
        half.add(Layer::Speech, true, 1.0, 10.0, 2.0);
        assert_eq!(half.value(BlendMode::Layered, jaw()), 10.0);
        // A b/p/m in the face layer counts for nothing.
        let mut face_bpm = sums;
        face_bpm.add(Layer::Face, true, 0.0, 0.0, 1.0);
        assert_eq!(face_bpm, sums);
    }

    #[test]
    fn the_sums_by_fap_are_the_sums_of_each_fap() {
        let slot = [jaw().index() as u8, FapId::LOWER_T_MIDLIP.index() as u8];
        let alpha = [2.0, 0.5];
        let target = [100.0, -30.0];
        let mut by_fap = SumsByFap::new();
        by_fap.add_terms(Layer::Speech, true, &slot, &alpha, &target, Some(0.25));
        by_fap.add_terms(Layer::Face, false, &slot, &alpha, &target, None);
        for k in 0..2 {
            let mut one = Sums::default();
            one.add(Layer::Speech, true, alpha[k] * 0.25, target[k], alpha[k]);
            one.add(Layer::Face, false, alpha[k], target[k], alpha[k]);
            assert_eq!(by_fap.take(usize::from(slot[k])), one);
        }
        // Taking them set them to 0.
        assert_eq!(by_fap.take(jaw().index()), Sums::default());
    }
}
