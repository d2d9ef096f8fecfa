//! The trace: every segment, mark, syllable and addition of a generated stream, enough to
//! recompute each frame ([`Trace::recompute`]).

use std::collections::BTreeMap;

use fap_format::FapId;
use serde::{Deserialize, Serialize};

use crate::blend::{BlendMode, Sums};
use crate::dominance::Dominance;
use crate::viseme::Viseme;

/// What a segment is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SegmentKind {
    /// A viseme of a syllable.
    Viseme,
    /// A silence (label `left` or `right` for its parameter set).
    Silence,
    /// The neutral face over a span.
    Neutral,
    /// An expression over a span.
    Expression,
}

/// One FAP's target and dominance in a trace.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceTarget {
    /// T_ip.
    pub target: f64,
    /// α_ip.
    pub alpha: f64,
    /// θ_ip(−), 1/s.
    pub theta_minus: f64,
    /// θ_ip(+), 1/s.
    pub theta_plus: f64,
}

/// A placed segment as a trace records it: one entry of `segments` in `fap-gen --trace`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceSegment {
    /// Its kind.
    pub kind: SegmentKind,
    /// Viseme label (`b`, `a`, ...), `left`/`right` for silences, expression name.
    pub label: String,
    /// The syllable a viseme belongs to (`ba1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub syllable: Option<String>,
    /// Plateau start, seconds.
    pub t_on: f64,
    /// Target time, seconds.
    pub t_c: f64,
    /// Plateau end, seconds.
    pub t_off: f64,
    /// Expression intensity (spans only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity: Option<f64>,
    /// Per-FAP parameters, keyed by FAP (written as its number, `"3"`).
    pub fap: BTreeMap<FapId, TraceTarget>,
}

/// A `<mark>` and its time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceMark {
    /// The mark's name.
    pub name: String,
    /// Seconds.
    pub t: f64,
}

/// A syllable and its span.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceSyllable {
    /// Tone-numbered pinyin (`ba1`).
    pub syllable: String,
    /// Start, seconds.
    pub start: f64,
    /// End, seconds.
    pub end: f64,
}

/// Everything needed to recompute a stream: `fap-gen --trace`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Frames per second; frame n is at n / fps seconds.
    pub fps: f64,
    /// Blending mode.
    pub mode: BlendMode,
    /// Dominance cut-off ([`EPSILON`](super::EPSILON)).
    pub epsilon: f64,
    /// Seed of blinks and head motion.
    pub seed: u64,
    /// Number of frames.
    pub frames: u32,
    /// Stream length, seconds.
    pub duration_s: f64,
    /// The segments, in the order they are summed.
    pub segments: Vec<TraceSegment>,
    /// Marks.
    pub marks: Vec<TraceMark>,
    /// Every syllable with its span: from the duration model, a timing file, or where it
    /// sounds in the audio ([`Generator::push_sounded`](super::Generator::push_sounded)).
    #[serde(default)]
    pub syllables: Vec<TraceSyllable>,
    /// Values added after blending: FAP number -> `[frame, value]` for every frame where
    /// the addition is not 0.
    pub additive: BTreeMap<FapId, Vec<(u32, f64)>>,
}

impl Trace {
    /// Recomputes the blended (pre-rounding) value of every FAP at frame `n` from the trace
    /// alone: each segment's dominance by Eq. 2 with its cut-off ([`Dominance::cut_at`]),
    /// blended by Eq. 3 in the trace's mode ([`crate::blend`]), plus the additions. Every
    /// segment is visited (no windows), so this checks the generator's bookkeeping as well
    /// as its arithmetic.
    pub fn recompute(&self, n: u32) -> BTreeMap<FapId, f64> {
        let t = f64::from(n) / self.fps;
        let mut sums: BTreeMap<FapId, Sums> = BTreeMap::new();
        for s in &self.segments {
            let speech = s.kind.is_speech();
            let bpm = s.kind.closes_lips(&s.label);
            for (&fap, p) in &s.fap {
                let d = Dominance {
                    alpha: p.alpha,
                    theta_minus: p.theta_minus,
                    theta_plus: p.theta_plus,
                }
                .cut_at(s.t_on, s.t_off, t);
                sums.entry(fap).or_default().add(
                    self.mode.layer(speech),
                    bpm,
                    d,
                    p.target,
                    p.alpha,
                );
            }
        }
        let mut out: BTreeMap<FapId, f64> = sums
            .into_iter()
            .map(|(f, s)| (f, s.value(self.mode, f)))
            .collect();
        for (&fap, list) in &self.additive {
            if let Ok(i) = list.binary_search_by_key(&n, |e| e.0) {
                *out.entry(fap).or_default() += list[i].1;
            }
        }
        out
    }
}

impl SegmentKind {
    /// Visemes and silences (the speech layer), as opposed to the face layer.
    pub fn is_speech(self) -> bool {
        matches!(self, SegmentKind::Viseme | SegmentKind::Silence)
    }

    /// Whether a segment of this kind labelled `label` is a b/p/m viseme, the one that
    /// closes the lips: in layered mode the face layer yields to it on the closure FAPs
    /// ([`crate::blend::CLOSURE_FAPS`]). The generator's segments and the trace's
    /// recomputation both ask this.
    pub(crate) fn closes_lips(self, label: &str) -> bool {
        self == SegmentKind::Viseme && label == Viseme::B.label()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_b_p_m_viseme_closes_the_lips() {
        for v in Viseme::ALL {
            assert_eq!(
                SegmentKind::Viseme.closes_lips(v.label()),
                v == Viseme::B,
                "{v:?}"
            );
        }
        for kind in [
            SegmentKind::Silence,
            SegmentKind::Neutral,
            SegmentKind::Expression,
        ] {
            assert!(!kind.closes_lips("b"), "{kind:?}");
        }
    }
}
