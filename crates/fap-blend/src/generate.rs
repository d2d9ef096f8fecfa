//! The generator: timed syllables and expression spans to segments, segments to FAP frames
//! by dominance blending, incrementally.
//!
//! [`Generator`] takes script units (or externally timed syllables) as they arrive and
//! yields every frame that no later input can change; [`generate`] is the same machine fed
//! all at once. Both give the same frames, bit for bit, because a frame is only computed
//! once the set of segments that reach it is complete.
//!
//! Segments (see `docs/model.md` for the definitions, in seconds):
//! - each viseme of each syllable, with t_on = t_off = t_c ([`crate::timing`] places them);
//! - a left silence before the first syllable, plateau `[0, t_c]`, t_c = start − 0.15 s;
//! - a silence in every pause of at least 0.15 s, t_c in its middle, plateau from 0.15 s after
//!   the pause starts to 0.15 s before it ends (right-silence parameters);
//! - a right silence after the last syllable, t_c = end + 0.15 s, plateau to the stream end;
//! - one span per run of units with the same expression and intensity: the neutral face or
//!   the expression, plateau from the run's start to its end (the first from 0, the last to
//!   the stream end), targets scaled by the intensity.
//!
//! Dominance (Eq. 2 with magnitude and plateau, [`crate::dominance`]) is cut to exactly 0
//! where θ·Δt exceeds ln(1/[`EPSILON`]), i.e. where it has fallen below `EPSILON` of its
//! magnitude. That bounds how far a segment reaches, hence the lookahead of incremental
//! generation, and keeps the cost per frame independent of the utterance length.
//!
//! Modes:
//! - [`Mode::Paper`]: Eq. 3 over all segments that define a FAP.
//! - [`Mode::Layered`]: Eq. 3 separately over the speech segments (visemes, silences) and
//!   over the face segments (neutral, expressions). A FAP defined by one layer takes that
//!   layer's value. A FAP defined by both takes the speech value plus the face value, except
//!   the vertical lip FAPs 3, 4, 5, 8, 9, 10, 11, where the face value is scaled by
//!   (1 − c), c the share of b/p/m segments in the speech layer's dominance sum for that
//!   FAP: under a smile or a surprised jaw, b/p/m still close the lips.
//!
//! After blending, blinks (FAP 19-22) and optional head motion (FAP 48-50) are added; the
//! trace lists them per frame. Output values are rounded to integers.

use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};

use fap_format::FapId;
use fap_format::fap::{Frame, Header, Stream};
use serde::{Deserialize, Serialize};

use crate::dominance::{Dominance, FapTarget};
use crate::duration::{self, LEAD_S, TAIL_S};
use crate::model::Model;
use crate::pinyin::Syllable;
use crate::ssml::{Script, Style, Unit};
use crate::timing::{self, EDGE_SILENCE_S, MIN_PAUSE_S, VisemeEvent};
use crate::viseme::Viseme;

/// Dominance below this fraction of its magnitude is taken as 0.
pub const EPSILON: f64 = 1e-4;

/// The longest stream generated, seconds (24 hours).
pub const MAX_DURATION_S: f64 = 86_400.0;

/// The vertical lip FAPs whose face-layer value yields to b/p/m closure in layered mode.
pub const CLOSURE_FAPS: [u8; 7] = [3, 4, 5, 8, 9, 10, 11];

/// How visemes and expressions are combined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The paper: one Eq. 3 over all segments.
    #[default]
    Paper,
    /// Speech and face blended apart, then added with the closure rule.
    Layered,
}

/// Generation options.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct GenOptions {
    /// Frames per second (default 25).
    pub fps: f64,
    /// Blending mode (default paper).
    pub mode: Mode,
    /// Seed of the blink and head-motion generator (default 1).
    pub seed: u64,
    /// Random blinks (default on).
    pub blinks: bool,
    /// Subtle head motion (default off).
    pub head_motion: bool,
}

impl Default for GenOptions {
    fn default() -> Self {
        GenOptions {
            fps: 25.0,
            mode: Mode::Paper,
            seed: 1,
            blinks: true,
            head_motion: false,
        }
    }
}

impl GenOptions {
    /// Sets the frame rate.
    pub fn fps(mut self, fps: f64) -> Self {
        self.fps = fps;
        self
    }
    /// Sets the mode.
    pub fn mode(mut self, mode: Mode) -> Self {
        self.mode = mode;
        self
    }
    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Turns blinks on or off.
    pub fn blinks(mut self, on: bool) -> Self {
        self.blinks = on;
        self
    }
    /// Turns head motion on or off.
    pub fn head_motion(mut self, on: bool) -> Self {
        self.head_motion = on;
        self
    }
}

/// Input the generator cannot take.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenError {
    /// The frame rate is not a positive number up to 1000.
    #[error("the frame rate {0} is not a number from 1 to 1000")]
    Fps(f64),
    /// A timed syllable starts before the previous one ended, or ends before it starts.
    #[error(
        "the syllable `{syllable}` at {start_s} s to {end_s} s overlaps what came before (which ends at {cursor_s} s) or ends before it starts"
    )]
    Order {
        /// The syllable.
        syllable: String,
        /// Its start.
        start_s: f64,
        /// Its end.
        end_s: f64,
        /// Where the previous input ended.
        cursor_s: f64,
    },
    /// The stream would be longer than [`MAX_DURATION_S`].
    #[error("the stream would last more than {MAX_DURATION_S} s")]
    TooLong,
}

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

/// One segment in a trace.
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
    /// Per-FAP parameters, keyed by FAP number.
    pub fap: BTreeMap<String, TraceTarget>,
}

/// A `<mark>` and its time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceMark {
    /// The mark's name.
    pub name: String,
    /// Seconds.
    pub t: f64,
}

/// Everything needed to recompute a stream: `fap-gen --trace`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Frames per second; frame n is at n / fps seconds.
    pub fps: f64,
    /// Blending mode.
    pub mode: Mode,
    /// Dominance cut-off ([`EPSILON`]).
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
    /// Values added after blending: FAP number -> `[frame, value]` for every frame where
    /// the addition is not 0.
    pub additive: BTreeMap<String, Vec<(u32, f64)>>,
}

impl Trace {
    /// Recomputes the blended (pre-rounding) value of every FAP at frame `n` from the trace
    /// alone, by the formulas of the module documentation.
    pub fn recompute(&self, n: u32) -> BTreeMap<u8, f64> {
        let t = f64::from(n) / self.fps;
        let mut sums: BTreeMap<u8, [f64; 5]> = BTreeMap::new();
        for s in &self.segments {
            let speech = matches!(s.kind, SegmentKind::Viseme | SegmentKind::Silence);
            let bpm = s.kind == SegmentKind::Viseme && s.label == "b";
            for (k, p) in &s.fap {
                let Ok(fap) = k.parse::<u8>() else { continue };
                let d = dominance(
                    &Dominance {
                        alpha: p.alpha,
                        theta_minus: p.theta_minus,
                        theta_plus: p.theta_plus,
                    },
                    s.t_on,
                    s.t_off,
                    t,
                );
                if d == 0.0 {
                    continue;
                }
                let e = sums.entry(fap).or_default();
                if speech || self.mode == Mode::Paper {
                    e[0] += d * p.target;
                    e[1] += d;
                    if bpm {
                        e[4] += d;
                    }
                } else {
                    e[2] += d * p.target;
                    e[3] += d;
                }
            }
        }
        let mut out: BTreeMap<u8, f64> = sums
            .into_iter()
            .map(|(f, s)| (f, combine(self.mode, f, &s)))
            .collect();
        for (k, list) in &self.additive {
            if let (Ok(f), Ok(i)) = (k.parse::<u8>(), list.binary_search_by_key(&n, |e| e.0)) {
                *out.entry(f).or_default() += list[i].1;
            }
        }
        out
    }
}

/// `ln(1/EPSILON)`: the cut-off of θ·Δt.
fn cutoff() -> f64 {
    (1.0 / EPSILON).ln()
}

/// Eq. 2 with magnitude, plateau and the cut-off.
fn dominance(d: &Dominance, t_on: f64, t_off: f64, t: f64) -> f64 {
    let x = if t < t_on {
        d.theta_minus * (t_on - t)
    } else if t <= t_off {
        return d.alpha;
    } else {
        d.theta_plus * (t - t_off)
    };
    if x > cutoff() {
        0.0
    } else {
        d.alpha * (-x).exp()
    }
}

/// Combines the sums `[speech num, speech den, face num, face den, b/p/m den]` of one FAP.
fn combine(mode: Mode, fap: u8, s: &[f64; 5]) -> f64 {
    let v = (s[1] > 0.0).then(|| s[0] / s[1]);
    let e = (s[3] > 0.0).then(|| s[2] / s[3]);
    match (mode, v, e) {
        (_, None, None) => 0.0,
        (Mode::Paper, Some(v), _) => v,
        (_, Some(v), None) => v,
        (_, None, Some(e)) => e,
        (Mode::Layered, Some(v), Some(e)) => {
            if CLOSURE_FAPS.contains(&fap) {
                let c = (s[4] / s[1]).clamp(0.0, 1.0);
                v + e * (1.0 - c)
            } else {
                v + e
            }
        }
    }
}

#[derive(Clone, Debug)]
struct Seg {
    t_on: f64,
    t_off: f64,
    speech: bool,
    bpm: bool,
    targets: Vec<FapTarget>,
    /// Largest reach after t_off over the targets, seconds.
    reach_plus: f64,
    trace: TraceSegment,
}

/// A small deterministic generator (SplitMix64), so that the same seed gives the same
/// blinks on every platform.
#[derive(Clone, Debug)]
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[derive(Clone, Debug)]
struct Blinks {
    rng: SplitMix,
    /// Start times of the blinks generated so far.
    starts: Vec<f64>,
    next: f64,
}

impl Blinks {
    fn new(seed: u64, model: &Model) -> Blinks {
        let mut rng = SplitMix(seed ^ 0xB11C_0000);
        let b = &model.blink;
        let next = 0.5 + rng.unit() * (b.interval_max_s - 0.5).max(0.0);
        Blinks {
            rng,
            starts: Vec::new(),
            next,
        }
    }

    /// Closure 0..1 at `t` (times only ever increase).
    fn closure(&mut self, model: &Model, t: f64) -> f64 {
        let b = &model.blink;
        while self.next <= t {
            self.starts.push(self.next);
            self.next += b.interval_min_s + self.rng.unit() * (b.interval_max_s - b.interval_min_s);
        }
        let total = b.close_s + b.hold_s + b.open_s;
        let smooth = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let mut c: f64 = 0.0;
        for &s in self.starts.iter().rev() {
            let dt = t - s;
            if dt > total {
                break;
            }
            let v = if dt < b.close_s {
                smooth(dt / b.close_s.max(1e-9))
            } else if dt < b.close_s + b.hold_s {
                1.0
            } else {
                1.0 - smooth((dt - b.close_s - b.hold_s) / b.open_s.max(1e-9))
            };
            c = c.max(v);
        }
        c
    }
}

/// The incremental generator. Feed it [`Unit`]s ([`Generator::push`]) or timed syllables
/// ([`Generator::push_timed`]); take the frames that are final with
/// [`Generator::poll`]; end with [`Generator::finish`].
#[derive(Clone, Debug)]
pub struct Generator<'m> {
    model: &'m Model,
    opts: GenOptions,
    /// Everything before this time is placed; later input starts here or after.
    cursor: f64,
    /// End of the last placed syllable.
    last_end: Option<f64>,
    syllables: usize,
    /// A syllable waiting to learn whether it ends a phrase (duration model only).
    held: Option<(Syllable, String, Style)>,
    held_marks: Vec<String>,
    /// The open expression span: (expression, intensity, segment index).
    span: Option<(u8, f64, usize)>,
    segs: Vec<Seg>,
    /// Segments not yet reaching the next frame, by activation time.
    pending: BinaryHeap<Reverse<(OrdF64, usize)>>,
    /// Segments that may reach the next frame, in push order.
    active: Vec<usize>,
    next_frame: u32,
    /// The largest reach before t_on of any category: the lookahead.
    lookahead: f64,
    defined: Vec<FapId>,
    blinks: Blinks,
    head_phase: [f64; 6],
    marks: Vec<TraceMark>,
    additive: BTreeMap<String, Vec<(u32, f64)>>,
    timed_input: bool,
}

/// An f64 with a total order, for the heap (times are always finite).
#[derive(Clone, Copy, Debug, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

fn reach(d: &Dominance, theta: f64) -> f64 {
    if d.alpha <= 0.0 {
        0.0
    } else {
        cutoff() / theta
    }
}

impl<'m> Generator<'m> {
    /// A generator with `model` and `opts`.
    ///
    /// # Errors
    /// The frame rate is not between 1 and 1000.
    pub fn new(model: &'m Model, opts: GenOptions) -> Result<Generator<'m>, GenError> {
        if !(opts.fps.is_finite() && (1.0..=1000.0).contains(&opts.fps)) {
            return Err(GenError::Fps(opts.fps));
        }
        let mut lookahead: f64 = 0.0;
        let mut defined = [false; FapId::COUNT];
        for (_, c) in model.categories() {
            for t in &c.targets {
                lookahead = lookahead.max(reach(&t.dominance, t.dominance.theta_minus));
                defined[t.fap.index()] = true;
            }
        }
        if opts.blinks {
            for n in 19..=22 {
                if let Some(f) = FapId::new(n) {
                    defined[f.index()] = true;
                }
            }
        }
        if opts.head_motion {
            for n in 48..=50 {
                if let Some(f) = FapId::new(n) {
                    defined[f.index()] = true;
                }
            }
        }
        let mut rng = SplitMix(opts.seed ^ 0x4EAD_0000);
        let head_phase = std::array::from_fn(|_| rng.unit() * std::f64::consts::TAU);
        Ok(Generator {
            model,
            opts,
            cursor: 0.0,
            last_end: None,
            syllables: 0,
            held: None,
            held_marks: Vec::new(),
            span: None,
            segs: Vec::new(),
            pending: BinaryHeap::new(),
            active: Vec::new(),
            next_frame: 0,
            lookahead,
            defined: (0..FapId::COUNT)
                .filter(|&i| defined[i])
                .map(FapId::from_index)
                .collect(),
            blinks: Blinks::new(opts.seed, model),
            head_phase,
            marks: Vec::new(),
            additive: BTreeMap::new(),
            timed_input: false,
        })
    }

    /// The lookahead, seconds: frames are final once the input has passed them by this much.
    pub fn lookahead_s(&self) -> f64 {
        self.lookahead
    }

    /// The FAPs every frame carries.
    pub fn faps(&self) -> &[FapId] {
        &self.defined
    }

    fn add_seg(&mut self, seg: Seg) {
        let idx = self.segs.len();
        let act = seg
            .targets
            .iter()
            .map(|t| seg.t_on - reach(&t.dominance, t.dominance.theta_minus))
            .fold(seg.t_on, f64::min);
        self.segs.push(seg);
        self.pending.push(Reverse((OrdF64(act), idx)));
    }

    fn segment(
        &self,
        kind: SegmentKind,
        label: &str,
        syllable: Option<String>,
        (t_on, t_c, t_off): (f64, f64, f64),
        targets: Vec<FapTarget>,
        intensity: Option<f64>,
    ) -> Seg {
        let reach_plus = targets
            .iter()
            .map(|t| reach(&t.dominance, t.dominance.theta_plus))
            .fold(0.0, f64::max);
        let fap = targets
            .iter()
            .map(|t| {
                (
                    t.fap.number().to_string(),
                    TraceTarget {
                        target: t.target,
                        alpha: t.dominance.alpha,
                        theta_minus: t.dominance.theta_minus,
                        theta_plus: t.dominance.theta_plus,
                    },
                )
            })
            .collect();
        Seg {
            t_on,
            t_off,
            speech: matches!(kind, SegmentKind::Viseme | SegmentKind::Silence),
            bpm: kind == SegmentKind::Viseme && label == "b",
            targets,
            reach_plus,
            trace: TraceSegment {
                kind,
                label: label.to_owned(),
                syllable,
                t_on,
                t_c,
                t_off,
                intensity,
                fap,
            },
        }
    }

    /// Switches the expression span at time `t` if `style` differs from the open one.
    fn style_at(&mut self, style: Style, t: f64) {
        let key = (style.expression, style.intensity);
        if let Some((e, i, idx)) = self.span {
            if (e, i) == key {
                return;
            }
            self.segs[idx].t_off = t;
            self.segs[idx].trace.t_off = t;
        }
        let start = if self.span.is_none() { 0.0 } else { t };
        let (kind, label) = match style.expression {
            0 => (SegmentKind::Neutral, "neutral"),
            n => (
                SegmentKind::Expression,
                fap_format::tables::expressions::expression(n).map_or("neutral", |e| e.name),
            ),
        };
        let intensity = if style.expression == 0 {
            1.0
        } else {
            style.intensity
        };
        let targets = self.model.expression(style.expression).scaled(intensity);
        let seg = self.segment(
            kind,
            label,
            None,
            (start, start, f64::INFINITY),
            targets,
            (style.expression != 0).then_some(intensity),
        );
        let idx = self.segs.len();
        self.add_seg(seg);
        self.span = Some((key.0, key.1, idx));
    }

    fn place_syllable(&mut self, s: &Syllable, start: f64, end: f64, style: Style) {
        self.style_at(style, start);
        match self.last_end {
            None => {
                let t_c = (start - EDGE_SILENCE_S).max(0.0);
                let seg = self.segment(
                    SegmentKind::Silence,
                    "left",
                    None,
                    (0.0, t_c, t_c),
                    self.model.left_silence.targets.clone(),
                    None,
                );
                self.add_seg(seg);
            }
            Some(a) if start - a >= MIN_PAUSE_S => {
                let t_c = a + (start - a) / 2.0;
                let on = (a + EDGE_SILENCE_S).min(t_c);
                let off = (start - EDGE_SILENCE_S).max(t_c);
                let seg = self.segment(
                    SegmentKind::Silence,
                    "right",
                    None,
                    (on, t_c, off),
                    self.model.right_silence.targets.clone(),
                    None,
                );
                self.add_seg(seg);
            }
            Some(_) => {}
        }
        let mut events: Vec<VisemeEvent> = Vec::new();
        timing::syllable_events(s, start, end, Some(self.syllables), &mut events);
        let name = s.to_string();
        for ev in events {
            let seg = self.segment(
                SegmentKind::Viseme,
                ev.viseme.label(),
                Some(name.clone()),
                (ev.t_c, ev.t_c, ev.t_c),
                self.model.viseme(ev.viseme).targets.clone(),
                None,
            );
            self.add_seg(seg);
        }
        self.syllables += 1;
        self.last_end = Some(end);
        self.cursor = end;
    }

    fn release_held(&mut self, phrase_final: bool) {
        if let Some((s, _text, style)) = self.held.take() {
            let d = duration::syllable_seconds(&s, phrase_final, style.rate);
            let start = self.cursor;
            self.place_syllable(&s, start, start + d, style);
        }
        for name in std::mem::take(&mut self.held_marks) {
            self.marks.push(TraceMark {
                name,
                t: self.cursor,
            });
        }
    }

    /// Adds one unit of a script, timed by the duration model.
    ///
    /// # Errors
    /// The stream would exceed [`MAX_DURATION_S`].
    pub fn push(&mut self, unit: &Unit) -> Result<(), GenError> {
        if self.segs.is_empty() && !self.timed_input && self.cursor == 0.0 {
            self.cursor = LEAD_S;
        }
        match unit {
            Unit::Syllable {
                syllable,
                text,
                style,
                ..
            } => {
                self.release_held(false);
                self.held = Some((syllable.clone(), text.clone(), *style));
            }
            Unit::Pause { seconds, style, .. } => {
                self.release_held(true);
                self.style_at(*style, self.cursor);
                self.cursor += seconds / style.rate.clamp(0.2, 5.0);
            }
            Unit::Mark { name, .. } => {
                if self.held.is_some() {
                    self.held_marks.push(name.clone());
                } else {
                    self.marks.push(TraceMark {
                        name: name.clone(),
                        t: self.cursor,
                    });
                }
            }
        }
        if self.cursor + 1.0 > MAX_DURATION_S {
            return Err(GenError::TooLong);
        }
        Ok(())
    }

    /// Adds a syllable with its own timing (from a TTS). Times must not go backwards.
    ///
    /// # Errors
    /// The syllable starts before the previous input ended, ends before it starts, or the
    /// stream would exceed [`MAX_DURATION_S`].
    pub fn push_timed(
        &mut self,
        syllable: &Syllable,
        start_s: f64,
        end_s: f64,
        style: Style,
    ) -> Result<(), GenError> {
        self.timed_input = true;
        self.release_held(false);
        if !(start_s.is_finite() && end_s.is_finite()) || start_s < self.cursor || end_s < start_s {
            return Err(GenError::Order {
                syllable: syllable.to_string(),
                start_s,
                end_s,
                cursor_s: self.cursor,
            });
        }
        if end_s + 1.0 > MAX_DURATION_S {
            return Err(GenError::TooLong);
        }
        if self.last_end.is_none() {
            // The face before the first syllable has the style of the first syllable.
            self.style_at(style, 0.0);
        }
        self.place_syllable(syllable, start_s, end_s, style);
        Ok(())
    }

    fn frame_time(&self, n: u32) -> f64 {
        f64::from(n) / self.opts.fps
    }

    /// Computes frame `n` (all segments reaching it must be known).
    fn compute(&mut self, n: u32) -> Frame {
        let t = self.frame_time(n);
        while let Some(Reverse((OrdF64(act), idx))) = self.pending.peek().copied() {
            if act > t {
                break;
            }
            self.pending.pop();
            let pos = self.active.partition_point(|&i| i < idx);
            self.active.insert(pos, idx);
        }
        let segs = &self.segs;
        self.active
            .retain(|&i| !(segs[i].t_off.is_finite() && t > segs[i].t_off + segs[i].reach_plus));
        let mut sums = [[0.0f64; 5]; FapId::COUNT];
        for &i in &self.active {
            let s = &self.segs[i];
            for ft in &s.targets {
                let d = dominance(&ft.dominance, s.t_on, s.t_off, t);
                if d == 0.0 {
                    continue;
                }
                let e = &mut sums[ft.fap.index()];
                if s.speech || self.opts.mode == Mode::Paper {
                    e[0] += d * ft.target;
                    e[1] += d;
                    if s.bpm {
                        e[4] += d;
                    }
                } else {
                    e[2] += d * ft.target;
                    e[3] += d;
                }
            }
        }
        let mut values = [0.0f64; FapId::COUNT];
        for f in &self.defined {
            values[f.index()] = combine(self.opts.mode, f.number(), &sums[f.index()]);
        }
        let mut add = |fap: u8, v: f64, values: &mut [f64; FapId::COUNT]| {
            if v != 0.0
                && let Some(f) = FapId::new(fap)
            {
                values[f.index()] += v;
                self.additive
                    .entry(fap.to_string())
                    .or_default()
                    .push((n, v));
            }
        };
        if self.opts.blinks {
            let c = self.blinks.closure(self.model, t);
            let b = self.model.blink;
            for (fap, amp) in [(19, b.upper), (20, b.upper), (21, b.lower), (22, b.lower)] {
                add(fap, amp * c, &mut values);
            }
        }
        if self.opts.head_motion {
            let h = self.model.head;
            let p = &self.head_phase;
            let w = std::f64::consts::TAU;
            let wave = |a: f64, f1: f64, f2: f64, p1: f64, p2: f64| {
                a * (0.6 * (w * f1 * t + p1).sin() + 0.4 * (w * f2 * t + p2).sin())
            };
            add(48, wave(h.pitch, 0.11, 0.29, p[0], p[1]), &mut values);
            add(49, wave(h.yaw, 0.07, 0.23, p[2], p[3]), &mut values);
            add(50, wave(h.roll, 0.09, 0.31, p[4], p[5]), &mut values);
        }
        let mut frame = Frame::new(n);
        for f in &self.defined {
            let v = values[f.index()].round().clamp(-1e6, 1e6);
            frame.set(*f, v as f32);
        }
        frame
    }

    /// Appends to `out` every frame that no later input can change.
    pub fn poll(&mut self, out: &mut Vec<Frame>) {
        // Later input starts at or after the cursor (or the held syllable's start).
        let horizon = self.cursor - self.lookahead;
        while self.frame_time(self.next_frame) < horizon {
            let n = self.next_frame;
            let f = self.compute(n);
            out.push(f);
            self.next_frame += 1;
        }
    }

    /// Ends the input: places the trailing silence, closes the expression span, appends the
    /// remaining frames to `out`, and returns the trace.
    pub fn finish(mut self, out: &mut Vec<Frame>) -> Trace {
        self.release_held(true);
        let end = self
            .last_end
            .map_or(self.cursor, |e| (e + TAIL_S).max(self.cursor));
        let frames = (end * self.opts.fps + 1e-9).floor() as u32 + 1;
        let end_t = self.frame_time(frames - 1);
        if self.span.is_none() {
            self.style_at(Style::default(), 0.0);
        }
        match self.last_end {
            Some(last) => {
                let t_c = last + EDGE_SILENCE_S;
                let seg = self.segment(
                    SegmentKind::Silence,
                    "right",
                    None,
                    (t_c, t_c, end_t.max(t_c)),
                    self.model.right_silence.targets.clone(),
                    None,
                );
                self.add_seg(seg);
            }
            None => {
                let seg = self.segment(
                    SegmentKind::Silence,
                    "left",
                    None,
                    (0.0, 0.0, end_t),
                    self.model.left_silence.targets.clone(),
                    None,
                );
                self.add_seg(seg);
            }
        }
        if let Some((_, _, idx)) = self.span {
            let t_off = end_t.max(self.segs[idx].t_on);
            self.segs[idx].t_off = t_off;
            self.segs[idx].trace.t_off = t_off;
        }
        while self.next_frame < frames {
            let n = self.next_frame;
            let f = self.compute(n);
            out.push(f);
            self.next_frame += 1;
        }
        Trace {
            fps: self.opts.fps,
            mode: self.opts.mode,
            epsilon: EPSILON,
            seed: self.opts.seed,
            frames,
            duration_s: end_t,
            segments: self.segs.into_iter().map(|s| s.trace).collect(),
            marks: self.marks,
            additive: self.additive,
        }
    }
}

/// A generated stream with its trace.
#[derive(Clone, Debug)]
pub struct Output {
    /// The FAP stream.
    pub stream: Stream,
    /// How it was made.
    pub trace: Trace,
}

fn output(frames: Vec<Frame>, trace: Trace, name: &str) -> Output {
    let mut header = Header::new(name, trace.fps, frames.len() as u64);
    header.comments.push(format!(
        " fap-gen {}: mode {}, {} segments, {:.2} s",
        env!("CARGO_PKG_VERSION"),
        match trace.mode {
            Mode::Paper => "paper",
            Mode::Layered => "layered",
        },
        trace.segments.len(),
        trace.duration_s
    ));
    Output {
        stream: Stream {
            header,
            frames,
            trailing_comments: Vec::new(),
        },
        trace,
    }
}

/// Generates a stream from a script, timed by the duration model.
///
/// # Errors
/// As [`Generator::new`] and [`Generator::push`].
pub fn generate(script: &Script, model: &Model, opts: GenOptions) -> Result<Output, GenError> {
    let mut g = Generator::new(model, opts)?;
    for u in &script.units {
        g.push(u)?;
    }
    let mut frames = Vec::new();
    let trace = g.finish(&mut frames);
    Ok(output(frames, trace, "fap-gen"))
}

/// Generates a stream from externally timed syllables, all with style `style`.
///
/// # Errors
/// As [`Generator::push_timed`].
pub fn generate_timed(
    syllables: &[timing::TimedSyllable],
    styles: &dyn Fn(usize) -> Style,
    model: &Model,
    opts: GenOptions,
) -> Result<Output, GenError> {
    let mut g = Generator::new(model, opts)?;
    for (k, s) in syllables.iter().enumerate() {
        g.push_timed(&s.syllable, s.start_s, s.end_s, styles(k))?;
    }
    let mut frames = Vec::new();
    let trace = g.finish(&mut frames);
    Ok(output(frames, trace, "fap-gen"))
}

/// The visemes of a trace, as `(label, t_c)` (silences included as `sil`).
pub fn viseme_times(trace: &Trace) -> Vec<(Viseme, f64)> {
    trace
        .segments
        .iter()
        .filter_map(|s| match s.kind {
            SegmentKind::Viseme => Viseme::from_label(&s.label).map(|v| (v, s.t_c)),
            SegmentKind::Silence => Some((Viseme::Sil, s.t_c)),
            _ => None,
        })
        .collect()
}
