//! Planned frames: everything a run of final frames needs from the [`Generator`], so that
//! they can be blended apart from it, on other threads for example.
//!
//! [`Generator::plan_frames`] does the part of each frame that must go in order (which
//! segments reach it, blinks, head motion, the trace's record of them) and gives a
//! [`FrameBatch`]; [`FrameBatch::compute`] does the rest (Eq. 3 over those segments, the
//! layers, the additions, rounding). The frames are the ones [`Generator::poll`] gives, bit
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

use crate::dominance::{FapTarget, LN_INV_EPSILON};
use crate::generate::{BlendMode, CLOSURE_FAPS};

/// The Eq. 3 sums of one FAP at one time: speech numerator and denominator, face numerator
/// and denominator (in paper mode everything goes to the first pair), and the strongest
/// b/p/m dominance relative to its own magnitude.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sums {
    speech_num: f64,
    speech_den: f64,
    face_num: f64,
    face_den: f64,
    bpm_peak: f64,
}

impl Sums {
    /// Adds a segment's dominance `d` (of magnitude `alpha`) and target.
    pub(crate) fn add(
        &mut self,
        mode: BlendMode,
        speech: bool,
        bpm: bool,
        d: f64,
        target: f64,
        alpha: f64,
    ) {
        if d == 0.0 {
            return;
        }
        if speech || mode == BlendMode::Paper {
            self.speech_num += d * target;
            self.speech_den += d;
            if bpm && alpha > 0.0 {
                self.bpm_peak = self.bpm_peak.max(d / alpha);
            }
        } else {
            self.face_num += d * target;
            self.face_den += d;
        }
    }

    pub(crate) fn combine(&self, mode: BlendMode, fap: FapId) -> f64 {
        let v = (self.speech_den > 0.0).then(|| self.speech_num / self.speech_den);
        let e = (self.face_den > 0.0).then(|| self.face_num / self.face_den);
        match (mode, v, e) {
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

/// The Eq. 3 sums of every FAP at one time, as [`Sums`] holds them for one, laid out by
/// field (slot = `FapId::index`) so that a segment's terms are a multiply and two adds each.
#[derive(Clone, Debug)]
struct SumsByFap {
    /// Numerators: `[0]` the speech layer (everything in paper mode), `[1]` the face layer.
    num: [[f64; FapId::COUNT]; 2],
    /// Denominators, by layer as `num`.
    den: [[f64; FapId::COUNT]; 2],
    /// The strongest b/p/m dominance relative to its magnitude.
    bpm_peak: [f64; FapId::COUNT],
}

impl SumsByFap {
    fn new() -> SumsByFap {
        SumsByFap {
            num: [[0.0; FapId::COUNT]; 2],
            den: [[0.0; FapId::COUNT]; 2],
            bpm_peak: [0.0; FapId::COUNT],
        }
    }

    /// Sets the sums of slot `i` to 0.
    fn reset(&mut self, i: usize) {
        for layer in 0..2 {
            self.num[layer][i] = 0.0;
            self.den[layer][i] = 0.0;
        }
        self.bpm_peak[i] = 0.0;
    }

    /// The sums of slot `i`.
    fn get(&self, i: usize) -> Sums {
        Sums {
            speech_num: self.num[0][i],
            speech_den: self.den[0][i],
            face_num: self.num[1][i],
            face_den: self.den[1][i],
            bpm_peak: self.bpm_peak[i],
        }
    }

    /// Adds the terms of one segment at one time, as [`Sums::add`] would for each of its
    /// targets: `layer` 0 or 1, `bpm` for a b/p/m viseme, and `weight(ft)` its dominance
    /// (the same value [`Dominance::cut_at`] gives).
    #[inline]
    fn add_segment(
        &mut self,
        layer: usize,
        bpm: bool,
        targets: &[FapTarget],
        mut weight: impl FnMut(&FapTarget) -> f64,
    ) {
        let (num, den) = (&mut self.num[layer], &mut self.den[layer]);
        for ft in targets {
            let d = weight(ft);
            if d == 0.0 {
                continue;
            }
            let i = ft.fap.index();
            num[i] += d * ft.target;
            den[i] += d;
            if bpm && layer == 0 && ft.dominance.alpha > 0.0 {
                self.bpm_peak[i] = self.bpm_peak[i].max(d / ft.dominance.alpha);
            }
        }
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

/// One segment as a batch holds it: its plateau, its layer and its targets.
#[derive(Clone, Debug)]
pub(crate) struct BatchSeg<'m> {
    pub(crate) t_on: f64,
    pub(crate) t_off: f64,
    /// 0 for the speech layer (everything in paper mode), 1 for the face layer.
    pub(crate) layer: usize,
    /// A b/p/m viseme.
    pub(crate) bpm: bool,
    pub(crate) targets: Targets<'m>,
}

/// A run of consecutive final frames, planned by [`Generator::plan_frames`]. Computing them
/// needs nothing else: a batch is `Send` and `Sync`, so threads can share one and each
/// compute a part of it.
///
/// [`Generator::plan_frames`]: crate::generate::Generator::plan_frames
#[derive(Clone, Debug)]
pub struct FrameBatch<'m> {
    /// Unique among the batches of the process, so that a segment knows whether it is in
    /// this one; 0 for a batch that was never planned into.
    id: u64,
    first: u32,
    fps: f64,
    mode: BlendMode,
    /// Every FAP a frame holds, in order, and as a mask.
    defined: Arc<[FapId]>,
    defined_mask: FapMask,
    /// The segments that reach some frame of the batch, in the generator's order.
    segs: Vec<BatchSeg<'m>>,
    /// The segments of frame `k` (positions in `segs`, in summation order) are
    /// `active[active_ends[k - 1]..active_ends[k]]`.
    active: Vec<u32>,
    active_ends: Vec<u32>,
    /// What frame `k` adds after blending (slot, value), in order, likewise.
    additions: Vec<(u8, f64)>,
    addition_ends: Vec<u32>,
}

impl Default for FrameBatch<'_> {
    fn default() -> Self {
        FrameBatch::new()
    }
}

/// The last batch id given out.
static LAST_BATCH_ID: AtomicU64 = AtomicU64::new(0);

impl<'m> FrameBatch<'m> {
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
            segs: Vec::new(),
            active: Vec::new(),
            active_ends: Vec::new(),
            additions: Vec::new(),
            addition_ends: Vec::new(),
        }
    }

    /// Empties the batch, keeping its memory for the next frames planned into it.
    pub fn clear(&mut self) {
        self.id = 0;
        self.segs.clear();
        self.active.clear();
        self.active_ends.clear();
        self.additions.clear();
        self.addition_ends.clear();
    }

    /// Empties the batch and starts it again at frame `first`, under a new id.
    pub(crate) fn restart(&mut self, first: u32, fps: f64, mode: BlendMode, defined: Arc<[FapId]>) {
        self.clear();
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
        defined: &[FapId],
    ) -> bool {
        self.id != 0
            && !self.is_empty()
            && u64::from(self.first) + self.len() as u64 == u64::from(next)
            && self.fps.to_bits() == fps.to_bits()
            && self.mode == mode
            && *self.defined == *defined
    }

    /// The batch's id (see the field).
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// Adds a segment; returns its position for [`FrameBatch::push_active`].
    pub(crate) fn push_seg(&mut self, seg: BatchSeg<'m>) -> u32 {
        self.segs.push(seg);
        (self.segs.len() - 1) as u32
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
        let range = range.start.min(self.len())..range.end.min(self.len());
        let mut sums = SumsByFap::new();
        out.reserve(range.len());
        for k in range {
            out.push(self.compute_one(k, &mut sums));
        }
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
        // Only the FAPs some target or addition defines are ever touched: reset those.
        for f in self.defined.iter() {
            sums.reset(f.index());
        }
        for &pos in &self.active[Self::span(&self.active_ends, k)] {
            let s = &self.segs[pos as usize];
            if t >= s.t_on && t <= s.t_off {
                sums.add_segment(s.layer, s.bpm, &s.targets, |ft| ft.dominance.alpha);
                continue;
            }
            // A segment's targets mostly share their rates: exp(−θ·Δt) is computed once
            // for each run of equal θ (the same value `Dominance::cut_at` gives).
            let before = t < s.t_on;
            let side_dt = if before { s.t_on - t } else { t - s.t_off };
            let (mut memo_theta, mut memo_e) = (f64::NAN, 0.0);
            sums.add_segment(s.layer, s.bpm, &s.targets, |ft| {
                let theta = if before {
                    ft.dominance.theta_minus
                } else {
                    ft.dominance.theta_plus
                };
                if theta.to_bits() != memo_theta.to_bits() {
                    memo_theta = theta;
                    let x = theta * side_dt;
                    memo_e = if x > LN_INV_EPSILON { 0.0 } else { (-x).exp() };
                }
                let d = if memo_e == 0.0 {
                    0.0
                } else {
                    ft.dominance.alpha * memo_e
                };
                debug_assert_eq!(
                    d.to_bits(),
                    ft.dominance.cut_at(s.t_on, s.t_off, t).to_bits()
                );
                d
            });
        }
        let mut values = [0.0f64; FapId::COUNT];
        for f in self.defined.iter() {
            values[f.index()] = sums.get(f.index()).combine(self.mode, *f);
        }
        for &(slot, v) in &self.additions[Self::span(&self.addition_ends, k)] {
            values[usize::from(slot)] += v;
        }
        let mut slots = [0.0f32; FapId::COUNT];
        for f in self.defined.iter() {
            let v = fap_format::fap::round_half_away(values[f.index()]).clamp(-1e6, 1e6);
            slots[f.index()] = v as f32;
        }
        Frame::with_values(n, self.defined_mask, &slots).expect("low-level FAPs")
    }
}
