//! The segments a generator has placed ([`PlacedSegment`]), held by position ([`Segments`]).
//!
//! A segment is one viseme, silence, neutral span or expression span on the time line: its
//! plateau (`t_on`..`t_off`, target time `t_c`) and, for each FAP it drives, a target and a
//! dominance function (Eq. 2). The generator holds it as a [`PlacedSegment`]; a
//! [`FrameBatch`](crate::batch::FrameBatch) holds only what blending needs of it (a
//! `BatchedSegment`); a [`Trace`](super::Trace) records it as a [`TraceSegment`].

use std::sync::Arc;

use super::trace::{SegmentKind, TraceSegment, TraceTarget};
use crate::batch::Targets;

/// A segment the generator has placed on the time line (a viseme, silence, neutral span or
/// expression span with its targets and their dominance), with the generator's bookkeeping:
/// whether a frame can still reach it and which batch holds a copy. Its trace entry
/// ([`TraceSegment`]) is made from it at the end.
#[derive(Clone, Debug)]
pub(super) struct PlacedSegment<'m> {
    pub(super) kind: SegmentKind,
    pub(super) label: &'static str,
    /// The syllable of a viseme, tone-numbered.
    pub(super) syllable: Option<Arc<str>>,
    pub(super) t_on: f64,
    pub(super) t_c: f64,
    pub(super) t_off: f64,
    pub(super) intensity: Option<f64>,
    /// The model's targets (borrowed), or scaled copies for expressions.
    pub(super) targets: Targets<'m>,
    pub(super) bpm: bool,
    /// Largest support after t_off over the targets, seconds.
    pub(super) reach_plus: f64,
    /// No frame to come can reach it any more.
    pub(super) done: bool,
    /// Its number in placement order.
    pub(super) number: usize,
    /// The batch it was last put in ([`FrameBatch::id`](crate::batch::FrameBatch::id)) and its position there.
    pub(super) batch: (u64, u32),
}

/// The segments placed, numbered from 0 in placement order. Held in a vector addressed by
/// position (what `active`, `pending`, the open span and the open silence hold); without
/// [`GenOptions::keep_trace`](super::GenOptions::keep_trace), the finished ones are dropped now and then and the positions
/// of the others renumbered ([`Generator::compact`](super::Generator::compact)), so that memory stays flat.
#[derive(Clone, Debug, Default)]
pub(super) struct Segments<'m> {
    /// How many were placed (dropped ones and uncounted timing-only ones included).
    pub(super) placed: usize,
    pub(super) held: Vec<PlacedSegment<'m>>,
    /// How many of `held` are done.
    pub(super) done: usize,
    /// A segment was changed ([`Segments::at_mut`]) since the active ones were last
    /// looked at for being done.
    pub(super) changed: bool,
}

impl<'m> Segments<'m> {
    /// The number of segments placed so far.
    pub(super) fn len(&self) -> usize {
        self.placed
    }

    pub(super) fn is_empty(&self) -> bool {
        self.placed == 0
    }

    /// Holds `seg`; returns its position.
    pub(super) fn push(&mut self, mut seg: PlacedSegment<'m>) -> usize {
        seg.number = self.placed;
        self.placed += 1;
        self.held.push(seg);
        self.held.len() - 1
    }

    /// Counts a segment without holding it (a timing-only generator); its position is
    /// `usize::MAX`, which holds nothing.
    pub(super) fn skip(&mut self) -> usize {
        self.placed += 1;
        usize::MAX
    }

    /// Segment number `k`, if it is held.
    pub(super) fn get(&self, k: usize) -> Option<&PlacedSegment<'m>> {
        let i = self.held.binary_search_by_key(&k, |s| s.number).ok()?;
        self.held.get(i)
    }

    /// The segment at position `pos`, to change it. It leaves the batch it is in (see
    /// [`PlacedSegment::batch`]): frames planned from now on take a fresh copy, while those planned
    /// before keep the one they had.
    pub(super) fn at_mut(&mut self, pos: usize) -> Option<&mut PlacedSegment<'m>> {
        let seg = self.held.get_mut(pos)?;
        seg.batch = (0, 0);
        self.changed = true;
        Some(seg)
    }

    /// Drops the done segments when they are most of those held; returns the new position
    /// of every old one (`usize::MAX` for the dropped), in the same order.
    pub(super) fn compact(&mut self) -> Option<Vec<usize>> {
        if self.done < 256 || self.done * 2 < self.held.len() {
            return None;
        }
        let mut map = vec![usize::MAX; self.held.len()];
        let mut kept = 0;
        for (i, s) in self.held.iter().enumerate() {
            if !s.done {
                map[i] = kept;
                kept += 1;
            }
        }
        self.held.retain(|s| !s.done);
        self.done = 0;
        Some(map)
    }

    pub(super) fn iter(&self) -> impl Iterator<Item = &PlacedSegment<'m>> {
        self.held.iter()
    }
}

impl<'m> std::ops::Index<usize> for Segments<'m> {
    type Output = PlacedSegment<'m>;
    fn index(&self, pos: usize) -> &PlacedSegment<'m> {
        &self.held[pos]
    }
}

impl std::ops::IndexMut<usize> for Segments<'_> {
    fn index_mut(&mut self, pos: usize) -> &mut Self::Output {
        &mut self.held[pos]
    }
}

impl PlacedSegment<'_> {
    /// The time after which no frame can reach it (infinite while its plateau is open).
    pub(super) fn retire_at(&self) -> f64 {
        if self.t_off.is_finite() {
            self.t_off + self.reach_plus
        } else {
            f64::INFINITY
        }
    }

    pub(super) fn trace(&self) -> TraceSegment {
        TraceSegment {
            kind: self.kind,
            label: self.label.to_owned(),
            syllable: self.syllable.as_deref().map(str::to_owned),
            t_on: self.t_on,
            t_c: self.t_c,
            t_off: self.t_off,
            intensity: self.intensity,
            fap: self
                .targets
                .iter()
                .map(|t| {
                    (
                        t.fap,
                        TraceTarget {
                            target: t.target,
                            alpha: t.dominance.alpha,
                            theta_minus: t.dominance.theta_minus,
                            theta_plus: t.dominance.theta_plus,
                        },
                    )
                })
                .collect(),
        }
    }
}
