//! Planned frames: everything a run of final frames needs from the [`Generator`], so that
//! they can be blended apart from it, on other threads for example.
//!
//! [`Generator::plan_frames`] does the part of each frame that must go in order (which
//! segments reach it, blinks, head motion, the trace's record of them) and gives a
//! [`FrameBatch`]; [`FrameBatch::compute`] does the rest (Eq. 3 over those segments and the
//! layers, through [`crate::blend`]; the additions; rounding). The frames are the ones [`Generator::poll`] gives, bit
//! for bit: `poll` is planning and computing in turn.
//!
//! [`Generator`]: crate::generate::Generator
//! [`Generator::plan_frames`]: crate::generate::Generator::plan_frames
//! [`Generator::poll`]: crate::generate::Generator::poll

use std::ops::Range;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use fap_format::FapId;
use fap_format::fap::{FapMask, Frame};

use crate::blend::{BlendMode, Layer, SumsByFap};
use crate::dominance::{FapTarget, LN_INV_EPSILON};

/// The sums [`FrameBatch::compute`] works in, kept between calls by the generator's own
/// polling (they are back to 0 after every frame).
#[derive(Clone, Debug)]
pub(crate) struct BlendScratch(Box<SumsByFap>);

impl BlendScratch {
    pub(crate) fn new() -> BlendScratch {
        BlendScratch(Box::new(SumsByFap::new()))
    }
}

/// The terms of the segments of a batch, by field: segment `k`'s are positions
/// `terms` of each vector, in its targets' order.
#[derive(Clone, Debug, Default)]
struct Terms {
    slot: Vec<u8>,
    alpha: Vec<f64>,
    target: Vec<f64>,
    /// Runs of equal θ(−), then of equal θ(+), of each segment: (end of the run, θ).
    runs: Vec<(u32, f64)>,
}

impl Terms {
    fn reserve(&mut self, terms: usize) {
        self.slot.reserve(terms);
        self.alpha.reserve(terms);
        self.target.reserve(terms);
        self.runs.reserve(terms / 4);
    }

    fn clear(&mut self) {
        self.slot.clear();
        self.alpha.clear();
        self.target.clear();
        self.runs.clear();
    }

    /// Appends `targets`; returns where their terms and their runs of θ(−) and θ(+) are.
    fn push(&mut self, targets: &[FapTarget]) -> (Range<u32>, Range<u32>, Range<u32>) {
        let start = self.slot.len() as u32;
        for ft in targets {
            self.slot.push(ft.fap.index() as u8);
            self.alpha.push(ft.dominance.alpha);
            self.target.push(ft.target);
        }
        let end = self.slot.len() as u32;
        let mut side = |theta: fn(&FapTarget) -> f64| {
            let first = self.runs.len() as u32;
            for (k, ft) in targets.iter().enumerate() {
                let at = start + k as u32;
                let open = self.runs.len() as u32 > first;
                match self.runs.last_mut() {
                    // The same θ as the previous target: its run goes on.
                    Some((run_end, t)) if open && t.to_bits() == theta(ft).to_bits() => {
                        *run_end = at + 1;
                    }
                    _ => self.runs.push((at + 1, theta(ft))),
                }
            }
            first..self.runs.len() as u32
        };
        let minus = side(|ft| ft.dominance.theta_minus);
        let plus = side(|ft| ft.dominance.theta_plus);
        (start..end, minus, plus)
    }
}

/// A segment's targets: the model's own, or scaled copies (an expression's intensity),
/// shared so that putting a segment in a batch copies no target.
#[derive(Clone, Debug)]
pub(crate) enum Targets<'m> {
    Model(&'m [FapTarget]),
    Scaled(Arc<[FapTarget]>),
}

impl std::ops::Deref for Targets<'_> {
    type Target = [FapTarget];
    fn deref(&self) -> &[FapTarget] {
        match self {
            Targets::Model(t) => t,
            Targets::Scaled(t) => t,
        }
    }
}

/// A placed segment as a batch holds it: only what blending needs, its plateau, its layer
/// and where its terms are in the batch's [`Terms`].
#[derive(Clone, Debug)]
struct BatchedSegment {
    t_on: f64,
    t_off: f64,
    /// Its layer ([`BlendMode::layer`]).
    layer: Layer,
    /// A b/p/m viseme.
    bpm: bool,
    terms: Range<u32>,
    runs_minus: Range<u32>,
    runs_plus: Range<u32>,
}

/// A run of consecutive final frames, planned by [`Generator::plan_frames`]. Computing them
/// needs nothing else: a batch is `Send` and `Sync`, so threads can share one and each
/// compute a part of it.
///
/// [`Generator::plan_frames`]: crate::generate::Generator::plan_frames
#[derive(Clone, Debug)]
pub struct FrameBatch {
    /// Unique among the batches of the process, so that a segment knows whether it is in
    /// this one; 0 for a batch that was never planned into.
    id: u64,
    first: u32,
    fps: f64,
    mode: BlendMode,
    /// Every FAP a frame holds, in order, and as a mask.
    defined: Arc<[FapId]>,
    defined_mask: FapMask,
    /// The segments that reach some frame of the batch, in the generator's order, and
    /// their terms.
    segments: Vec<BatchedSegment>,
    terms: Terms,
    /// The segments of frame `k` (positions in `segments`, in summation order) are
    /// `active[active_ends[k - 1]..active_ends[k]]`.
    active: Vec<u32>,
    active_ends: Vec<u32>,
    /// What frame `k` adds after blending (slot, value), in order, likewise.
    additions: Vec<(u8, f64)>,
    addition_ends: Vec<u32>,
}

impl Default for FrameBatch {
    fn default() -> Self {
        FrameBatch::new()
    }
}

/// The last batch id given out.
static LAST_BATCH_ID: AtomicU64 = AtomicU64::new(0);

impl FrameBatch {
    /// An empty batch, for [`Generator::plan_frames`].
    ///
    /// [`Generator::plan_frames`]: crate::generate::Generator::plan_frames
    pub fn new() -> Self {
        FrameBatch {
            id: 0,
            first: 0,
            fps: 25.0,
            mode: BlendMode::default(),
            defined: Arc::from([]),
            defined_mask: FapMask::EMPTY,
            segments: Vec::new(),
            terms: Terms::default(),
            active: Vec::new(),
            active_ends: Vec::new(),
            additions: Vec::new(),
            addition_ends: Vec::new(),
        }
    }

    /// Empties the batch, keeping its memory for the next frames planned into it.
    pub fn clear(&mut self) {
        self.id = 0;
        self.segments.clear();
        self.terms.clear();
        self.active.clear();
        self.active_ends.clear();
        self.additions.clear();
        self.addition_ends.clear();
    }

    /// Empties the batch and starts it again at frame `first`, under a new id.
    pub(crate) fn restart(&mut self, first: u32, fps: f64, mode: BlendMode, defined: Arc<[FapId]>) {
        self.clear();
        if self.segments.capacity() == 0 {
            // Room for a typical first batch, so that it grows by few steps.
            self.segments.reserve(32);
            self.terms.reserve(32 * 12);
            self.active.reserve(32 * 16);
            self.active_ends.reserve(32);
            self.additions.reserve(32 * 4);
            self.addition_ends.reserve(32);
        }
        self.id = LAST_BATCH_ID.fetch_add(1, Ordering::Relaxed) + 1;
        self.first = first;
        self.fps = fps;
        self.mode = mode;
        self.defined_mask = FapMask::EMPTY;
        for f in defined.iter() {
            self.defined_mask.insert(*f);
        }
        self.defined = defined;
    }

    /// True when frames from `next` on, with these settings, can be added to this batch.
    pub(crate) fn continues(
        &self,
        next: u32,
        fps: f64,
        mode: BlendMode,
        defined: &Arc<[FapId]>,
    ) -> bool {
        self.id != 0
            && u64::from(self.first) + self.len() as u64 == u64::from(next)
            && self.fps.to_bits() == fps.to_bits()
            && self.mode == mode
            // The generator hands out its own list: the pointers are mostly equal.
            && (Arc::ptr_eq(&self.defined, defined) || *self.defined == **defined)
    }

    /// The batch's id (see the field).
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// Adds a segment with plateau `[t_on, t_off]` in `layer` (`bpm` for a b/p/m viseme);
    /// returns its position for [`FrameBatch::push_active`].
    pub(crate) fn push_segment(
        &mut self,
        (t_on, t_off): (f64, f64),
        layer: Layer,
        bpm: bool,
        targets: &[FapTarget],
    ) -> u32 {
        let (terms, runs_minus, runs_plus) = self.terms.push(targets);
        self.segments.push(BatchedSegment {
            t_on,
            t_off,
            layer,
            bpm,
            terms,
            runs_minus,
            runs_plus,
        });
        (self.segments.len() - 1) as u32
    }

    /// Adds segment `pos` to the frame being planned.
    pub(crate) fn push_active(&mut self, pos: u32) {
        self.active.push(pos);
    }

    /// Adds `value` to slot `slot` of the frame being planned, after blending.
    pub(crate) fn push_addition(&mut self, slot: usize, value: f64) {
        self.additions.push((slot as u8, value));
    }

    /// Ends the frame being planned.
    pub(crate) fn end_frame(&mut self) {
        self.active_ends.push(self.active.len() as u32);
        self.addition_ends.push(self.additions.len() as u32);
    }

    /// The number of the first frame.
    pub fn first_frame(&self) -> u32 {
        self.first
    }

    /// The number of frames.
    pub fn len(&self) -> usize {
        self.active_ends.len()
    }

    /// True when the batch holds no frame.
    pub fn is_empty(&self) -> bool {
        self.active_ends.is_empty()
    }

    /// Appends to `out` the frames at positions `range` of the batch (frame numbers
    /// `first_frame() + range`); positions past the end are ignored.
    pub fn compute(&self, range: Range<usize>, out: &mut Vec<Frame>) {
        self.compute_with(range, out, &mut BlendScratch::new());
    }

    /// [`FrameBatch::compute`] with the sums kept from call to call.
    pub(crate) fn compute_with(
        &self,
        range: Range<usize>,
        out: &mut Vec<Frame>,
        scratch: &mut BlendScratch,
    ) {
        let range = range.start.min(self.len())..range.end.min(self.len());
        out.reserve(range.len());
        for k in range {
            out.push(self.compute_one(k, &mut scratch.0));
        }
    }

    /// Forgets the frames planned so far (once they are computed) but keeps the segments,
    /// so that the frames planned next go on in the same batch without copying them again.
    pub(crate) fn forget_frames(&mut self) {
        self.first += self.len() as u32;
        self.active.clear();
        self.active_ends.clear();
        self.additions.clear();
        self.addition_ends.clear();
    }

    /// The number of segments held.
    pub(crate) fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// Appends every frame of the batch to `out`.
    pub fn compute_all(&self, out: &mut Vec<Frame>) {
        self.compute(0..self.len(), out);
    }

    fn span(ends: &[u32], k: usize) -> Range<usize> {
        let start = if k == 0 { 0 } else { ends[k - 1] as usize };
        start..ends[k] as usize
    }

    fn compute_one(&self, k: usize, sums: &mut SumsByFap) -> Frame {
        let n = self.first + k as u32;
        let t = f64::from(n) / self.fps;
        let terms = &self.terms;
        for &pos in &self.active[Self::span(&self.active_ends, k)] {
            let s = &self.segments[pos as usize];
            let add = |sums: &mut SumsByFap, run: Range<usize>, e: Option<f64>| {
                let (slot, alpha, target) = (
                    &terms.slot[run.clone()],
                    &terms.alpha[run.clone()],
                    &terms.target[run],
                );
                sums.add_terms(s.layer, s.bpm, slot, alpha, target, e);
            };
            let range = s.terms.start as usize..s.terms.end as usize;
            if t >= s.t_on && t <= s.t_off {
                add(sums, range, None);
                continue;
            }
            // exp(−θ·Δt) once for each run of equal θ: the value `Dominance::cut_at` gives.
            let before = t < s.t_on;
            let (side_dt, runs) = if before {
                (s.t_on - t, &s.runs_minus)
            } else {
                (t - s.t_off, &s.runs_plus)
            };
            let mut at = range.start;
            for &(end, theta) in &terms.runs[runs.start as usize..runs.end as usize] {
                let run = at..end as usize;
                at = run.end;
                let x = theta * side_dt;
                // Beyond the cut-off every term of the run is 0: nothing to add.
                if x > LN_INV_EPSILON {
                    continue;
                }
                let e = (-x).exp();
                if e != 0.0 {
                    add(sums, run, Some(e));
                }
            }
        }
        // Only the FAPs some target or addition defines are ever touched: taking their
        // sums sets them to 0 for the next frame.
        let mut values = [0.0f64; FapId::COUNT];
        for f in self.defined.iter() {
            values[f.index()] = sums.take(f.index()).value(self.mode, *f);
        }
        for &(slot, v) in &self.additions[Self::span(&self.addition_ends, k)] {
            values[usize::from(slot)] += v;
        }
        let mut slots = [0.0f32; FapId::COUNT];
        for f in self.defined.iter() {
            slots[f.index()] = round_clamped(values[f.index()]);
        }
        Frame::with_values(n, self.defined_mask, &slots).expect("low-level FAPs")
    }
}

/// The output value of a blended `x`: `round_half_away(x).clamp(-1e6, 1e6) as f32`
/// ([`fap_format::fap::round_half_away`]), clamped first (the same, since every bound is
/// whole; a zero keeps the sign of `x`, and NaN gives `f32::NAN`).
#[inline]
pub(crate) fn round_clamped(x: f64) -> f32 {
    let c = x.clamp(-1e6, 1e6);
    if c.is_nan() {
        return f32::NAN;
    }
    fap_format::fap::round_half_away(c) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_batch_can_be_shared_between_threads() {
        fn shared<T: Send + Sync>() {}
        shared::<FrameBatch>();
    }

    #[test]
    fn rounding_and_clamping_are_the_libraries() {
        let want = |x: f64| fap_format::fap::round_half_away(x).clamp(-1e6, 1e6) as f32;
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            0.499_999_999_999_999_94,
            -0.499_999_999_999_999_94,
            2.5,
            -2.5,
            999_999.5,
            -999_999.5,
            1e6,
            1e6 + 0.5,
            -1e6 - 0.5,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ];
        let mut x = -1_100_000.0;
        while x < 1_100_000.0 {
            cases.extend([x, x + 0.5, x + 0.499_999_9, x - 0.25]);
            x += 997.3;
        }
        for x in cases {
            assert_eq!(round_clamped(x).to_bits(), want(x).to_bits(), "{x}");
        }
        assert!(round_clamped(f64::NAN).is_nan());
    }
}
