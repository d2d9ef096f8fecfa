//! Generated frames computed on several threads and written in order.
//!
//! The generator plans frames in order on the caller's thread ([`Generator::plan_frames`]),
//! into batches of [`BATCH_FRAMES`]. The threads of an [`ordered_parallel`] pool compute
//! each batch (Eq. 3 and the rest, [`FrameBatch::compute`]) and, for `.fap` output,
//! format its lines ([`FrameLines`]); the caller's thread writes the results in order
//! between planning steps. The bytes are the ones a single thread writes. Memory is
//! bounded by the batches in flight, [`ordered_parallel::IN_FLIGHT_PER_THREAD`] per
//! thread, however long the stream.
//!
//! [`Generator::plan_frames`]: fap_blend::Generator::plan_frames

use std::io::Write;

use anyhow::Context as _;
use fap_blend::FrameBatch;
use fap_format::FrameSink;
use fap_format::fap::{Frame, FrameLines};

use crate::ordered_parallel::{self, Stopped, Submitter};

/// Frames planned into one batch before it goes to a worker.
pub const BATCH_FRAMES: usize = 1024;

/// A computed batch on its way to the writer.
enum Done {
    /// The batch's `.fap` lines and how many frames they hold.
    Lines(Vec<u8>, u64),
    /// Its frames, for the other forms.
    Frames(Vec<Frame>),
}

/// What a worker thread keeps between batches.
struct Worker {
    /// The sink's `.fap` line formatter, when it writes `.fap`.
    lines: Option<FrameLines>,
    /// The frames of the batch at hand.
    frames: Vec<Frame>,
}

/// The planning side of the pipeline: the batch being planned, and where full ones go.
pub struct Planner<'a> {
    current: FrameBatch,
    submitter: Submitter<'a, FrameBatch>,
}

impl Planner<'_> {
    /// The batch to plan frames into ([`fap_blend::Generator::plan_frames`]).
    pub fn batch(&mut self) -> &mut FrameBatch {
        &mut self.current
    }

    /// Hands the current batch to the workers once it holds [`BATCH_FRAMES`] frames.
    ///
    /// # Errors
    /// [`Stopped`]: computing or writing failed ([`run`] returns why).
    pub fn send_if_full(&mut self) -> Result<(), Stopped> {
        if self.current.len() >= BATCH_FRAMES {
            self.send()?;
        }
        Ok(())
    }

    /// Hands the current batch to the workers, if it holds any frame.
    ///
    /// # Errors
    /// As [`Planner::send_if_full`].
    pub fn send(&mut self) -> Result<(), Stopped> {
        if self.current.is_empty() {
            return Ok(());
        }
        let full = std::mem::take(&mut self.current);
        self.submitter.submit(full)
    }
}

/// Why [`run`] failed.
#[derive(Debug)]
pub enum RunError<E> {
    /// Planning failed, with its own error.
    Plan(E),
    /// A frame could not be written in the sink's form, or writing failed. When planning
    /// failed as well, this is the error given: it explains the other.
    Write(anyhow::Error),
}

/// Runs `plan` on this thread with a [`Planner`], computes what it plans on `workers`
/// threads and writes the frames to `sink` in order; gives back what `plan` returned and
/// the sink's output. Frames still in the planner's batch when `plan` returns are sent.
/// The stream is ended only when planning succeeded.
///
/// # Errors
/// See [`RunError`].
pub fn run<W, T, E>(
    mut sink: FrameSink<W>,
    workers: usize,
    plan: impl FnOnce(&mut Planner<'_>) -> Result<T, E>,
) -> Result<(T, W), RunError<E>>
where
    W: Write + Send,
{
    let lines = sink.frame_lines();
    let mut workers: Vec<Worker> = (0..workers.max(1))
        .map(|_| Worker {
            lines: lines.clone(),
            frames: Vec::with_capacity(BATCH_FRAMES),
        })
        .collect();
    let planned = ordered_parallel::run(
        "fap-gen-frames",
        &mut workers,
        |worker, batch: FrameBatch| {
            worker.frames.clear();
            batch.compute_all(&mut worker.frames);
            match &mut worker.lines {
                Some(lines) => format_lines(lines, &worker.frames),
                None => Ok(Done::Frames(std::mem::take(&mut worker.frames))),
            }
        },
        |done| write(&mut sink, done),
        |submitter| {
            let mut planner = Planner {
                current: FrameBatch::new(),
                submitter,
            };
            let planned = plan(&mut planner).map_err(Some)?;
            planner.send().map_err(|Stopped| None)?;
            Ok(planned)
        },
    );
    let t = match planned {
        Ok(t) => t,
        Err(ordered_parallel::RunError::Work(e)) => return Err(RunError::Write(e)),
        Err(ordered_parallel::RunError::Produce(Some(e))) => return Err(RunError::Plan(e)),
        // The last batch was refused, so writing failed, and that error is the one given.
        Err(ordered_parallel::RunError::Produce(None)) => {
            return Err(RunError::Write(Stopped.into()));
        }
    };
    let out = sink
        .finish(&[])
        .context("cannot end the stream")
        .map_err(RunError::Write)?;
    Ok((t, out))
}

/// The `.fap` lines of `frames`.
fn format_lines(lines: &mut FrameLines, frames: &[Frame]) -> anyhow::Result<Done> {
    let mut out = Vec::with_capacity(frames.len() * 256);
    for f in frames {
        lines.push_frame(f, &mut out)?;
    }
    Ok(Done::Lines(out, frames.len() as u64))
}

/// Writes one computed batch.
fn write<W: Write>(sink: &mut FrameSink<W>, done: Done) -> anyhow::Result<()> {
    match done {
        Done::Lines(bytes, frames) => sink.write_lines(&bytes, frames)?,
        Done::Frames(frames) => {
            for f in &frames {
                sink.write_frame(f)?;
            }
        }
    }
    Ok(())
}
