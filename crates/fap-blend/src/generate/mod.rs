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
//! The segments are blended by Eq. 3 in the [`BlendMode`](crate::BlendMode) of [`GenOptions::mode`]: one sum
//! over all of them (paper), or speech and face apart and then added (layered, the
//! default); [`crate::blend`] defines both.
//!
//! After blending, blinks (FAP 19-22) and optional head motion (FAP 48-50) are added; the
//! trace lists them per frame. Output values are rounded to integers.
//!
//! The modules, private and re-exported here: `options` ([`GenOptions`]), `error`
//! ([`GenError`]), `trace` ([`Trace`] and its parts), `segments` (the placed segments),
//! `blink` (seeded blinks) and `generator` ([`Generator`]).

mod blink;
mod error;
mod generator;
mod options;
mod segments;
mod trace;

use fap_format::fap::Stream;

pub use crate::dominance::EPSILON;
pub use error::GenError;
pub use generator::Generator;
pub use options::GenOptions;
pub use trace::{SegmentKind, Trace, TraceMark, TraceSegment, TraceSyllable, TraceTarget};

use crate::model::Model;
use crate::ssml::{Script, Style};
use crate::timing;

/// The longest stream generated, seconds (24 hours).
pub const MAX_DURATION_S: f64 = 86_400.0;

/// A generated stream with its trace.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The FAP stream.
    pub stream: Stream,
    /// How it was made.
    pub trace: Trace,
}

/// The stream name [`generate`] and [`generate_timed`] give.
pub const STREAM_NAME: &str = "fap-gen";

/// Generates a stream from a script, timed by the duration model.
///
/// # Errors
/// As [`Generator::new`] and [`Generator::push`].
pub fn generate(script: &Script, model: &Model, opts: GenOptions) -> Result<Generated, GenError> {
    let mut g = Generator::new(model, opts)?;
    for u in &script.units {
        g.push(u)?;
    }
    Ok(g.finish_output(STREAM_NAME))
}

/// Generates a stream from externally timed syllables, syllable k with style `styles(k)`.
///
/// # Errors
/// As [`Generator::push_timed`].
pub fn generate_timed(
    syllables: &[timing::TimedSyllable],
    styles: &dyn Fn(usize) -> Style,
    model: &Model,
    opts: GenOptions,
) -> Result<Generated, GenError> {
    let mut g = Generator::new(model, opts)?;
    for (k, s) in syllables.iter().enumerate() {
        g.push_timed(&s.syllable, s.start_s, s.end_s, styles(k))?;
    }
    Ok(g.finish_output(STREAM_NAME))
}
