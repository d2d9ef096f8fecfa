//! [`Generator`]: units or timed syllables in, final frames out.

use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};
use std::sync::Arc;

use fap_format::FapId;
use fap_format::fap::{Frame, Header, Stream};
use fap_format::tables::expressions::ExpressionId;

use super::blink::{Blinks, SplitMix};
use super::segments::{PlacedSegment, Segments};
use super::trace::{SegmentKind, Trace, TraceMark, TraceSegment, TraceSyllable};
use super::{EPSILON, GenError, GenOptions, Generated, MAX_DURATION_S};
use crate::batch::{BlendScratch, FrameBatch, Targets};
use crate::duration::{self, LEAD_S, TAIL_S};
use crate::model::Model;
use crate::pinyin::Syllable;
use crate::ssml::{Style, Unit};
use crate::timing::{self, VisemeEvent};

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

/// The incremental generator. Feed it [`Unit`]s ([`Generator::push`]) or timed syllables
/// ([`Generator::push_timed`]); take the frames that are final with [`Generator::poll`];
/// end the input with [`Generator::end_input`] (then [`Generator::frame_count`] is known and
/// `poll` drains the rest) and take the trace with [`Generator::into_trace`], or do all of
/// that at once with [`Generator::finish`].
#[derive(Clone, Debug)]
pub struct Generator<'m> {
    model: &'m Model,
    opts: GenOptions,
    /// Everything before this time is placed; later input starts here or after.
    cursor: f64,
    /// End of the last placed syllable.
    last_end: Option<f64>,
    /// The placed syllables, tone-numbered (for the trace).
    syllable_names: Vec<String>,
    /// Their spans, seconds.
    syllable_spans: Vec<(f64, f64)>,
    placed: Vec<crate::cues::PlacedSyllable>,
    /// A syllable waiting to learn whether it ends a phrase (duration model only), with
    /// its style.
    held: Option<(Syllable, Style)>,
    held_marks: Vec<String>,
    /// The open expression span: (expression, intensity, segment index).
    span: Option<(ExpressionId, f64, usize)>,
    segments: Segments<'m>,
    /// The syllable being placed (its visemes name it).
    current_syllable: Option<Arc<str>>,
    /// Segments not yet reaching the next frame, by activation time.
    pending: BinaryHeap<Reverse<(OrdF64, usize)>>,
    /// Segments that may reach the next frame, in push order.
    active: Vec<usize>,
    /// The earliest time after which one of `active` is done ([`PlacedSegment::retire_at`]).
    retire_at: f64,
    next_frame: u32,
    /// The number of frames, once the input has ended.
    total: Option<u32>,
    /// The largest support before t_on of any category: the lookahead.
    lookahead: f64,
    defined: Arc<[FapId]>,
    blinks: Blinks,
    head_phase: [f64; 6],
    marks: Vec<TraceMark>,
    additive: BTreeMap<FapId, Vec<(u32, f64)>>,
    timed_input: bool,
    /// A silence placed by [`Generator::rest_until`] whose plateau end waits for the next
    /// syllable (or the end of input).
    open_silence: Option<usize>,
    /// Frames before this one are final by [`Generator::commit_frames`].
    committed: u32,
    /// The batch [`Generator::poll_max`] plans into and computes, and its sums.
    poll_batch: FrameBatch,
    scratch: BlendScratch,
    /// Places no segment and gives no frame: only the timing ([`Generator::timing_only`]).
    timing_only: bool,
}

impl<'m> Generator<'m> {
    /// A generator with `model` and `opts`.
    ///
    /// # Errors
    /// [`GenError::Fps`]: the frame rate is not a [`fap_format::FrameRate`].
    pub fn new(model: &'m Model, opts: GenOptions) -> Result<Generator<'m>, GenError> {
        fap_format::FrameRate::new(opts.fps)?;
        let mut lookahead: f64 = 0.0;
        let mut defined = [false; FapId::COUNT];
        for (_, c) in model.categories() {
            for t in &c.targets {
                lookahead = lookahead.max(t.dominance.support().0);
                defined[t.fap.index()] = true;
            }
        }
        let extra = |on: bool, faps: std::ops::RangeInclusive<u8>, defined: &mut [bool]| {
            for f in faps.filter(|_| on).filter_map(FapId::new) {
                defined[f.index()] = true;
            }
        };
        extra(opts.blinks, 19..=22, &mut defined);
        extra(opts.head_motion, 48..=50, &mut defined);
        let mut rng = SplitMix(opts.seed ^ 0x4EAD_0000);
        let head_phase = std::array::from_fn(|_| rng.unit() * std::f64::consts::TAU);
        Ok(Generator {
            model,
            opts,
            cursor: 0.0,
            last_end: None,
            syllable_names: Vec::new(),
            syllable_spans: Vec::new(),
            placed: Vec::new(),
            held: None,
            held_marks: Vec::new(),
            span: None,
            segments: Segments::default(),
            current_syllable: None,
            pending: BinaryHeap::new(),
            active: Vec::new(),
            retire_at: f64::INFINITY,
            next_frame: 0,
            total: None,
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
            open_silence: None,
            committed: 0,
            poll_batch: FrameBatch::new(),
            scratch: BlendScratch::new(),
            timing_only: false,
        })
    }

    /// A generator that only times its input: it takes the same calls, places no segment
    /// and gives no frame, and knows the frame count once the input has ended. A writer
    /// whose header holds the frame count (`.fap`) runs one over the text first, then the
    /// real one, and so writes a stream of any length in constant memory.
    ///
    /// # Errors
    /// As [`Generator::new`].
    pub fn timing_only(model: &'m Model, opts: GenOptions) -> Result<Generator<'m>, GenError> {
        let mut g = Generator::new(model, opts.keep_trace(false))?;
        g.timing_only = true;
        Ok(g)
    }

    /// The lookahead, seconds: frames are final once the input has passed them by this much.
    pub fn lookahead_s(&self) -> f64 {
        self.lookahead
    }

    /// The FAPs every frame carries.
    pub fn faps(&self) -> &[FapId] {
        &self.defined
    }

    /// The number of frames, known once the input has ended.
    pub fn frame_count(&self) -> Option<u32> {
        self.total
    }

    /// The syllables placed so far with their visemes, when [`GenOptions::keep_visemes`] is
    /// on (else none).
    pub fn placed_syllables(&self) -> &[crate::cues::PlacedSyllable] {
        &self.placed
    }

    /// The stream's length once the input has ended (the last frame's time), seconds.
    pub fn duration_s(&self) -> Option<f64> {
        self.total.map(|n| self.frame_time(n.saturating_sub(1)))
    }

    fn add_segment(
        &mut self,
        kind: SegmentKind,
        label: &'static str,
        (t_on, t_c, t_off): (f64, f64, f64),
        targets: Targets<'m>,
        intensity: Option<f64>,
    ) -> usize {
        if self.timing_only {
            return self.segments.skip();
        }
        let (mut before, mut after) = (0.0f64, 0.0f64);
        for t in targets.iter() {
            let (b, a) = t.dominance.support();
            before = before.max(b);
            after = after.max(a);
        }
        let idx = self.segments.push(PlacedSegment {
            kind,
            label,
            syllable: if kind == SegmentKind::Viseme {
                self.current_syllable.clone()
            } else {
                None
            },
            t_on,
            t_c,
            t_off,
            intensity,
            targets,
            bpm: kind.closes_lips(label),
            reach_plus: after,
            done: false,
            number: 0,
            batch: (0, 0),
        });
        self.pending.push(Reverse((OrdF64(t_on - before), idx)));
        idx
    }

    fn silence(&mut self, label: &'static str, span: timing::SilenceSpan) -> usize {
        let set = if label == "left" {
            &self.model.left_silence
        } else {
            &self.model.right_silence
        };
        self.add_segment(
            SegmentKind::Silence,
            label,
            span,
            Targets::Model(&set.targets),
            None,
        )
    }

    /// Sets the target time and plateau end of the open silence, closing it.
    fn close_open_silence(&mut self, idx: usize, (t_on, t_c, t_off): timing::SilenceSpan) {
        let Some(seg) = self.segments.at_mut(idx) else {
            return; // timing only
        };
        debug_assert!(
            (seg.t_on - t_on).abs() < 1e-9,
            "an open silence keeps its start"
        );
        seg.t_c = t_c;
        seg.t_off = t_off.max(seg.t_on);
    }

    /// Switches the expression span at time `t` if `style` differs from the open one.
    fn style_at(&mut self, style: Style, t: f64) {
        let key = (style.expression, style.intensity);
        let start = match self.span {
            Some((e, i, _)) if (e, i) == key => return,
            Some((_, _, idx)) => {
                if let Some(seg) = self.segments.at_mut(idx) {
                    seg.t_off = t;
                }
                t
            }
            None => 0.0,
        };
        let (kind, label, intensity) = match style.expression {
            ExpressionId::Neutral => (SegmentKind::Neutral, "neutral", None),
            e => (SegmentKind::Expression, e.name(), Some(style.intensity)),
        };
        let category = self.model.expression(style.expression);
        let targets = match intensity {
            None => Targets::Model(category.targets.as_slice()),
            Some(k) => Targets::Scaled(category.scaled(k).into()),
        };
        let idx = self.add_segment(
            kind,
            label,
            (start, start, f64::INFINITY),
            targets,
            intensity,
        );
        self.span = Some((key.0, key.1, idx));
    }

    fn place_syllable(&mut self, s: &Syllable, start: f64, end: f64, style: Style) {
        let mut events: Vec<VisemeEvent> = Vec::new();
        timing::syllable_events(s, start, end, None, &mut events);
        self.place_events(s, start, end, style, events);
    }

    /// Places a syllable's viseme events (already timed), with the silences before it.
    fn place_events(
        &mut self,
        s: &Syllable,
        start: f64,
        end: f64,
        style: Style,
        events: Vec<VisemeEvent>,
    ) {
        self.style_at(style, start);
        let open = self.open_silence.take();
        match (self.last_end, open) {
            (None, Some(idx)) => self.close_open_silence(idx, timing::left_silence(start)),
            (None, None) => {
                self.silence("left", timing::left_silence(start));
            }
            (Some(a), open) => match (timing::pause_silence(a, start), open) {
                (Some(span), Some(idx)) => self.close_open_silence(idx, span),
                (Some(span), None) => {
                    self.silence("right", span);
                }
                // Not reached: a silence is opened only in a pause long enough for one.
                (None, Some(idx)) => self.close_open_silence(idx, (a, a, a)),
                (None, None) => {}
            },
        }
        let name: Arc<str> = Arc::from(s.to_string());
        if self.opts.keep_trace {
            self.syllable_names.push(name.to_string());
            self.syllable_spans.push((start, end));
        }
        if self.opts.keep_visemes {
            self.placed.push(crate::cues::PlacedSyllable {
                syllable: name.to_string(),
                start,
                end,
                visemes: events.iter().map(|ev| (ev.viseme, ev.t_c)).collect(),
            });
        }
        self.current_syllable = Some(name);
        for ev in events {
            let targets = Targets::Model(self.model.viseme(ev.viseme).targets.as_slice());
            self.add_segment(
                SegmentKind::Viseme,
                ev.viseme.label(),
                (ev.t_c, ev.t_c, ev.t_c),
                targets,
                None,
            );
        }
        self.last_end = Some(end);
        self.cursor = end;
    }

    fn release_held(&mut self, phrase_final: bool) {
        if let Some((s, style)) = self.held.take() {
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
    /// The stream would exceed [`MAX_DURATION_S`], or the input was ended.
    pub fn push(&mut self, unit: &Unit) -> Result<(), GenError> {
        if self.total.is_some() {
            return Err(GenError::Ended);
        }
        if self.segments.is_empty() && !self.timed_input && self.cursor == 0.0 {
            self.cursor = LEAD_S;
        }
        match unit {
            Unit::Syllable {
                syllable, style, ..
            } => {
                self.release_held(false);
                self.held = Some((syllable.clone(), *style));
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
    /// The syllable starts before the previous input ended, ends before it starts, the
    /// stream would exceed [`MAX_DURATION_S`], or the input was ended.
    pub fn push_timed(
        &mut self,
        syllable: &Syllable,
        start_s: f64,
        end_s: f64,
        style: Style,
    ) -> Result<(), GenError> {
        if self.total.is_some() {
            return Err(GenError::Ended);
        }
        self.accept_timed(syllable, start_s, end_s, true, style)?;
        self.place_syllable(syllable, start_s, end_s, style);
        Ok(())
    }

    /// The checks and bookkeeping before a timed syllable reaching from `from_s` (its start,
    /// or its closure's) to `end_s` is placed; `valid` adds the caller's own conditions.
    fn accept_timed(
        &mut self,
        syllable: &Syllable,
        from_s: f64,
        end_s: f64,
        valid: bool,
        style: Style,
    ) -> Result<(), GenError> {
        self.timed_input = true;
        self.release_held(false);
        let ordered = from_s.is_finite()
            && end_s.is_finite()
            && from_s >= self.cursor - 1e-9
            && end_s >= from_s;
        if !(valid && ordered) {
            return Err(GenError::Order {
                syllable: syllable.to_string(),
                start_s: from_s,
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
        Ok(())
    }

    /// Adds a syllable timed by where it sounds in audio (see [`timing::Sounded`]): a
    /// stop's closure is placed in the silence before `start_s`, a nasal's during its
    /// murmur. The trace records `start_s..end_s`.
    ///
    /// # Errors
    /// As [`Generator::push_timed`]; the closure may not reach back before the previous
    /// syllable's end.
    pub fn push_sounded(
        &mut self,
        syllable: &Syllable,
        times: timing::Sounded,
        style: Style,
    ) -> Result<(), GenError> {
        if self.total.is_some() {
            return Err(GenError::Ended);
        }
        let timing::Sounded {
            start_s,
            release_s,
            end_s,
            closure_s,
        } = times;
        let valid =
            release_s.is_finite() && closure_s.is_finite() && closure_s >= 0.0 && end_s >= start_s;
        self.accept_timed(syllable, start_s - closure_s.max(0.0), end_s, valid, style)?;
        let mut events: Vec<VisemeEvent> = Vec::new();
        timing::sounded_events(syllable, times, None, &mut events);
        self.place_events(syllable, start_s, end_s, style, events);
        Ok(())
    }

    /// Adds a mark at `t_s` seconds, for input whose marks have times of their own (a
    /// `<mark>` where it falls in audio, [`crate::feed::SoundedItem::Mark`]). The trace lists
    /// it at that time. It places no segment and moves nothing: where the next syllable may
    /// start, and the frames, are as without it, except that a mark after the end of the
    /// input and its tail is still in the stream: the rest at the end lasts to it. (A
    /// [`Unit::Mark`] given to [`Generator::push`] is at the end of the input before it,
    /// timed by the duration model.)
    ///
    /// # Errors
    /// `t_s` is not a time from 0 to [`MAX_DURATION_S`], or the input was ended.
    pub fn push_mark(&mut self, name: &str, t_s: f64) -> Result<(), GenError> {
        if self.total.is_some() {
            return Err(GenError::Ended);
        }
        if !(0.0..=MAX_DURATION_S).contains(&t_s) {
            return Err(GenError::MarkTime {
                name: name.to_owned(),
                t_s,
            });
        }
        self.marks.push(TraceMark {
            name: name.to_owned(),
            t: t_s,
        });
        Ok(())
    }

    /// Declares that no text comes before `t_s` (seconds): the input rests until then in
    /// `style`, as if a pause lasting to `t_s` had been pushed (the held syllable ends a
    /// phrase), and the frames that no later input can reach become final, so that a live
    /// caller can go on showing the face — the mouth at rest, blinks going on, the
    /// expression of `style` held — while it waits for text.
    ///
    /// Text pushed afterwards starts at [`Generator::input_end_s`] or later. A stream fed
    /// this way gives the same frames as one fed the same units with `Unit::Pause`s of the
    /// same lengths (bit for bit in the default layered mode). A `t_s` before
    /// [`Generator::input_end_s`] changes nothing but the held syllable and the style.
    ///
    /// Returns the pause this added, `(from, to)` in seconds (`from` after the held
    /// syllable and, before any text, the lead silence), or `None` if it added none.
    ///
    /// # Errors
    /// `t_s` is not finite or past [`MAX_DURATION_S`], or the input was ended.
    pub fn rest_until(&mut self, t_s: f64, style: Style) -> Result<Option<(f64, f64)>, GenError> {
        if self.total.is_some() {
            return Err(GenError::Ended);
        }
        if !t_s.is_finite() || t_s + 1.0 > MAX_DURATION_S {
            return Err(GenError::TooLong);
        }
        if self.segments.is_empty() && !self.timed_input && self.cursor == 0.0 {
            self.cursor = LEAD_S;
        }
        self.release_held(true);
        self.style_at(style, self.cursor);
        let from = self.cursor;
        self.cursor = self.cursor.max(t_s);
        if self.open_silence.is_none() {
            self.open_silence = match self.last_end {
                None => Some(self.silence("left", (0.0, 0.0, f64::INFINITY))),
                // Long enough that the silence's plateau starts EDGE_SILENCE_S after the
                // last syllable, wherever the next one starts.
                Some(a)
                    if self.cursor - a >= 2.0 * timing::EDGE_SILENCE_S.max(timing::MIN_PAUSE_S) =>
                {
                    let (t_on, t_c, _) = timing::pause_silence(a, self.cursor).unwrap_or((a, a, a));
                    Some(self.silence("right", (t_on, t_c, f64::INFINITY)))
                }
                Some(_) => None,
            };
        }
        Ok((self.cursor > from).then_some((from, self.cursor)))
    }

    /// Makes the frames before frame `n` final now, for a caller that must show them at a
    /// wall-clock time (`fap-gen --stream --realtime`). Where they are final already (the
    /// input reaches far enough past them), nothing changes. Otherwise the input rests in
    /// `style` until `lead_s` after frame `n` (at least [`timing::EDGE_SILENCE_S`] plus a
    /// frame), so text pushed next starts there; its anticipatory coarticulation before
    /// frame `n` is cut, since those frames are out. With `lead_s` of at least
    /// [`Generator::lookahead_s`] nothing is cut and the frames are those of
    /// [`Generator::rest_until`].
    ///
    /// Returns the pause added, as [`Generator::rest_until`] does.
    ///
    /// # Errors
    /// As [`Generator::rest_until`].
    pub fn commit_frames(
        &mut self,
        n: u32,
        lead_s: f64,
        style: Style,
    ) -> Result<Option<(f64, f64)>, GenError> {
        if self.total.is_some() {
            return Err(GenError::Ended);
        }
        if n == 0 || self.ready(n - 1) {
            return Ok(None);
        }
        let lead = lead_s.max(timing::EDGE_SILENCE_S + 1.0 / self.opts.fps);
        let rest = self.rest_until(self.frame_time(n) + lead, style)?;
        self.committed = self.committed.max(n);
        Ok(rest)
    }

    /// Where the input stands, seconds: the next syllable starts here or later.
    pub fn input_end_s(&self) -> f64 {
        self.cursor
    }

    /// The number of frames polled so far: the next frame [`Generator::poll`] gives.
    pub fn next_frame(&self) -> u32 {
        self.next_frame
    }

    /// The number of segments placed so far (see [`Generator::segment`]).
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// Segment `k` as placed so far, in the trace's form (a silence or span may still
    /// lengthen: its `t_off` is infinite while it is open).
    pub fn segment(&self, k: usize) -> Option<TraceSegment> {
        self.segments.get(k).map(PlacedSegment::trace)
    }

    fn frame_time(&self, n: u32) -> f64 {
        f64::from(n) / self.opts.fps
    }

    /// Drops the finished segments (see [`Segments::compact`]) and renumbers the
    /// positions that point at the others. The order of the active ones, hence the order
    /// of every sum, is kept: the frames do not change.
    fn compact(&mut self) {
        let Some(map) = self.segments.compact() else {
            return;
        };
        for i in &mut self.active {
            *i = map[*i];
        }
        self.pending = self
            .pending
            .drain()
            .map(|Reverse((t, i))| Reverse((t, map[i])))
            .collect();
        if let Some((_, _, idx)) = &mut self.span {
            *idx = map[*idx];
        }
        if let Some(idx) = &mut self.open_silence {
            *idx = map[*idx];
        }
    }

    /// Brings the active segments up to time `t`: those whose reach begins are added (in
    /// placement order), those no frame from `t` on can reach are marked done and left.
    fn activate(&mut self, t: f64) {
        while let Some(Reverse((OrdF64(act), idx))) = self.pending.peek().copied() {
            if act > t {
                break;
            }
            self.pending.pop();
            let pos = self.active.partition_point(|&i| i < idx);
            self.active.insert(pos, idx);
            self.retire_at = self.retire_at.min(self.segments[idx].retire_at());
        }
        // Only when some active segment may be done (its reach ended before `t`, or one
        // was changed since) are they all looked at.
        if !(self.segments.changed || t > self.retire_at) {
            return;
        }
        let segments = &mut self.segments;
        let mut retire_at = f64::INFINITY;
        self.active.retain(|&i| {
            let s = &mut segments.held[i];
            s.done = s.t_off.is_finite() && t > s.t_off + s.reach_plus;
            segments.done += usize::from(s.done);
            if !s.done {
                retire_at = retire_at.min(s.retire_at());
            }
            !s.done
        });
        segments.changed = false;
        self.retire_at = retire_at;
    }

    /// Records in `batch` what frame `n` at time `t` adds after blending: blinks and head
    /// motion (and, for the trace, every addition that is not 0).
    fn plan_additions(&mut self, n: u32, t: f64, batch: &mut FrameBatch) {
        let keep_trace = self.opts.keep_trace;
        let additive = &mut self.additive;
        let mut add = |fap: u8, v: f64| {
            if v != 0.0
                && let Some(f) = FapId::new(fap)
            {
                batch.push_addition(f.index(), v);
                if keep_trace {
                    additive.entry(f).or_default().push((n, v));
                }
            }
        };
        if self.opts.blinks {
            let c = self.blinks.closure(self.model, t);
            for (fap, v) in self.model.blink.additions(c) {
                add(fap.number(), v);
            }
        }
        if self.opts.head_motion {
            let h = self.model.head;
            let p = &self.head_phase;
            let w = std::f64::consts::TAU;
            let wave = |a: f64, f1: f64, f2: f64, p1: f64, p2: f64| {
                a * (0.6 * (w * f1 * t + p1).sin() + 0.4 * (w * f2 * t + p2).sin())
            };
            add(48, wave(h.pitch, 0.11, 0.29, p[0], p[1]));
            add(49, wave(h.yaw, 0.07, 0.23, p[2], p[3]));
            add(50, wave(h.roll, 0.09, 0.31, p[4], p[5]));
        }
    }

    /// Plans up to `max` of the frames that no later input can change, from the next one
    /// on, into `batch`, and moves past them; returns how many. [`FrameBatch::compute`]
    /// then gives them, the same as [`Generator::poll_max`] would.
    ///
    /// The frames are added to `batch` when its frames end just before this generator's
    /// next one (a batch it planned before); otherwise `batch` is emptied first.
    /// Planning is the part of a frame that must go in order (which segments reach it,
    /// blinks, head motion, the trace); computing the batch is the rest, most of the work,
    /// and needs nothing from the generator.
    pub fn plan_frames(&mut self, batch: &mut FrameBatch, max: usize) -> usize {
        if self.timing_only || max == 0 || !self.ready(self.next_frame) {
            return 0;
        }
        if !self.opts.keep_trace {
            self.compact();
        }
        let mode = self.opts.mode;
        if !batch.continues(self.next_frame, self.opts.fps, mode, &self.defined) {
            batch.restart(self.next_frame, self.opts.fps, mode, self.defined.clone());
        }
        let id = batch.id();
        let mut planned = 0;
        while planned < max && self.ready(self.next_frame) {
            let n = self.next_frame;
            let t = self.frame_time(n);
            self.activate(t);
            for &i in &self.active {
                let s = &mut self.segments.held[i];
                if s.batch.0 != id {
                    let layer = mode.layer(s.kind.is_speech());
                    let pos = batch.push_segment((s.t_on, s.t_off), layer, s.bpm, &s.targets);
                    s.batch = (id, pos);
                }
                batch.push_active(s.batch.1);
            }
            self.plan_additions(n, t, batch);
            batch.end_frame();
            self.next_frame += 1;
            planned += 1;
        }
        planned
    }

    /// Appends to `out` every frame that no later input can change (after
    /// [`Generator::end_input`]: every frame left).
    pub fn poll(&mut self, out: &mut Vec<Frame>) {
        self.poll_max(out, usize::MAX);
    }

    /// [`Generator::poll`], at most `max` frames; returns how many were appended.
    pub fn poll_max(&mut self, out: &mut Vec<Frame>, max: usize) -> usize {
        /// Frames planned at a time, so that a batch stays small however many are asked.
        const PLAN_FRAMES: usize = 1024;
        /// Segments the polling batch holds before it starts again empty.
        const MAX_SEGMENTS: usize = 1024;
        // One batch goes on from call to call, so that a segment is copied into it once,
        // not at every call (callers often poll after each unit, a few frames at a time).
        let mut batch = std::mem::take(&mut self.poll_batch);
        if batch.segment_count() > MAX_SEGMENTS {
            batch.clear();
        }
        let mut n = 0;
        while n < max {
            let planned = self.plan_frames(&mut batch, (max - n).min(PLAN_FRAMES));
            if planned == 0 {
                break;
            }
            batch.compute_with(0..planned, out, &mut self.scratch);
            batch.forget_frames();
            n += planned;
        }
        self.poll_batch = batch;
        n
    }

    /// Whether frame `n` is final.
    ///
    /// Before the input ends, a segment not placed yet starts (t_on) no earlier than the end
    /// of the last placed syllable: the next syllable starts at or after it, and the
    /// silence of a pause between the two — placed only when the next syllable arrives —
    /// starts at or after it too. (Not at the cursor: a long pause moves the cursor far past
    /// where that silence begins.) Before the first syllable nothing is final, since the
    /// left silence it brings starts at 0.
    ///
    /// While a silence opened by [`Generator::rest_until`] waits, later input starts at the
    /// cursor or after, and the silence's plateau ends at most [`timing::EDGE_SILENCE_S`]
    /// before that; so frames before the cursor minus the larger of the two are final.
    fn ready(&self, n: u32) -> bool {
        if let Some(total) = self.total {
            return n < total;
        }
        if n < self.committed {
            return true;
        }
        let horizon = match (self.open_silence, self.last_end) {
            (Some(_), _) => self.cursor - self.lookahead.max(timing::EDGE_SILENCE_S),
            (None, Some(end)) => end - self.lookahead,
            (None, None) => return false,
        };
        self.frame_time(n) < horizon
    }

    /// Ends the input: places the held syllable and the trailing silence, closes the
    /// expression span, and fixes the frame count. Later `push` calls fail; `poll` then
    /// returns every remaining frame. Calling it again does nothing.
    pub fn end_input(&mut self) {
        if self.total.is_some() {
            return;
        }
        self.release_held(true);
        let end = self
            .last_end
            .map_or(self.cursor, |e| (e + TAIL_S).max(self.cursor));
        // A mark with a time of its own (`push_mark`) after that is in the stream too: the
        // rest lasts to it. (A mark from `push` is never after the cursor.)
        let end = self.marks.iter().fold(end, |end, m| end.max(m.t));
        let frames = (end * self.opts.fps + 1e-9).floor() as u32 + 1;
        let end_t = self.frame_time(frames - 1);
        if self.span.is_none() {
            self.style_at(Style::default(), 0.0);
        }
        match (self.last_end, self.open_silence.take()) {
            (Some(last), Some(idx)) => {
                self.close_open_silence(idx, timing::right_silence(last, end_t));
            }
            (Some(last), None) => {
                self.silence("right", timing::right_silence(last, end_t));
            }
            (None, Some(idx)) => self.close_open_silence(idx, (0.0, 0.0, end_t)),
            (None, None) => {
                self.silence("left", (0.0, 0.0, end_t));
            }
        }
        if let Some((_, _, idx)) = self.span
            && let Some(seg) = self.segments.at_mut(idx)
        {
            seg.t_off = end_t.max(seg.t_on);
        }
        self.total = Some(frames);
    }

    /// The trace (ends the input first if that was not done). Frames not polled yet are
    /// computed, so that the additive part is complete, and dropped.
    pub fn into_trace(mut self) -> Trace {
        self.end_input();
        let mut rest = Vec::new();
        self.poll(&mut rest);
        let frames = self.total.unwrap_or(0);
        Trace {
            fps: self.opts.fps,
            mode: self.opts.mode,
            epsilon: EPSILON,
            seed: self.opts.seed,
            frames,
            duration_s: self.frame_time(frames.saturating_sub(1)),
            // Without keep_trace the segments are partly forgotten: none is given.
            segments: if self.opts.keep_trace {
                self.segments.iter().map(PlacedSegment::trace).collect()
            } else {
                Vec::new()
            },
            marks: self.marks,
            syllables: self
                .syllable_names
                .into_iter()
                .zip(self.syllable_spans)
                .map(|(syllable, (start, end))| TraceSyllable {
                    syllable,
                    start,
                    end,
                })
                .collect(),
            additive: self.additive,
        }
    }

    /// Ends the input, appends the remaining frames to `out`, and returns the trace.
    pub fn finish(mut self, out: &mut Vec<Frame>) -> Trace {
        self.end_input();
        self.poll(out);
        self.into_trace()
    }

    /// [`Generator::finish`] into a stream named `name`, with the trace.
    pub fn finish_output(self, name: &str) -> Generated {
        let mut frames = Vec::new();
        let trace = self.finish(&mut frames);
        let header = Header::new(name, trace.fps, frames.len() as u64);
        Generated {
            stream: Stream {
                header,
                frames,
                trailing_comments: Vec::new(),
            },
            trace,
        }
    }
}
