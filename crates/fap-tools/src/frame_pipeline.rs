//! Generated frames computed on several threads and written in order.
//!
//! The generator plans frames in order on the caller's thread ([`Generator::plan_frames`]),
//! into batches of [`BATCH_FRAMES`]. Worker threads compute each batch (Eq. 3 and the
//! rest, [`FrameBatch::compute`]) and, for `.fap` output, format its lines
//! ([`FrameLines`]); one writer thread puts the results in order and writes them. The
//! bytes are the ones a single thread writes. Memory is bounded by the batches in flight,
//! a few per worker, however long the stream.
//!
//! [`Generator::plan_frames`]: fap_blend::Generator::plan_frames

use std::collections::BTreeMap;
use std::io::Write;
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, SyncSender, channel, sync_channel};

use anyhow::Context as _;
use fap_blend::FrameBatch;
use fap_format::fap::{Frame, FrameLines};

use crate::convert::FrameSink;

/// Frames planned into one batch before it goes to a worker.
pub const BATCH_FRAMES: usize = 1024;

/// Batches waiting for a worker, and results waiting for the writer, per worker at most.
const QUEUED_PER_WORKER: usize = 2;

/// A computed batch on its way to the writer.
enum Done {
    /// The batch's `.fap` lines and how many frames they hold.
    Lines(Vec<u8>, u64),
    /// Its frames, for the other forms.
    Frames(Vec<Frame>),
}

/// The planning side of the pipeline: the batch being planned, and where full ones go.
pub struct Planner {
    current: FrameBatch,
    next_seq: u64,
    jobs: SyncSender<(u64, FrameBatch)>,
    spare: Receiver<FrameBatch>,
}

impl Planner {
    /// The batch to plan frames into ([`fap_blend::Generator::plan_frames`]).
    pub fn batch(&mut self) -> &mut FrameBatch {
        &mut self.current
    }

    /// Hands the current batch to the workers once it holds [`BATCH_FRAMES`] frames.
    ///
    /// # Errors
    /// The workers or the writer stopped (the writer's error says why).
    pub fn send_if_full(&mut self) -> anyhow::Result<()> {
        if self.current.len() >= BATCH_FRAMES {
            self.send()?;
        }
        Ok(())
    }

    /// Hands the current batch to the workers, if it holds any frame.
    ///
    /// # Errors
    /// As [`Planner::send_if_full`].
    pub fn send(&mut self) -> anyhow::Result<()> {
        if self.current.is_empty() {
            return Ok(());
        }
        let mut next = self.spare.try_recv().unwrap_or_default();
        next.clear();
        let full = std::mem::replace(&mut self.current, next);
        self.jobs
            .send((self.next_seq, full))
            .map_err(|_| anyhow::anyhow!("the frame workers stopped"))?;
        self.next_seq += 1;
        Ok(())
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
    sink: FrameSink<W>,
    workers: usize,
    plan: impl FnOnce(&mut Planner) -> Result<T, E>,
) -> Result<(T, W), RunError<E>>
where
    W: Write + Send,
{
    let workers = workers.max(1);
    let lines = sink.frame_lines();
    let (job_tx, job_rx) = sync_channel::<(u64, FrameBatch)>(workers * QUEUED_PER_WORKER);
    let (done_tx, done_rx) =
        sync_channel::<(u64, anyhow::Result<Done>)>(workers * QUEUED_PER_WORKER);
    let (spare_tx, spare_rx) = channel::<FrameBatch>();
    // The workers share the queue's receiving end; the scope outlives them.
    let job_rx = Mutex::new(job_rx);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            let job_rx = &job_rx;
            let done_tx = done_tx.clone();
            let spare_tx = spare_tx.clone();
            let mut lines = lines.clone();
            scope.spawn(move || {
                let mut frames = Vec::with_capacity(BATCH_FRAMES);
                loop {
                    // The lock is held only while waiting for the next batch.
                    let job = match job_rx.lock() {
                        Ok(rx) => rx.recv(),
                        Err(_) => return,
                    };
                    let Ok((seq, batch)) = job else { return };
                    frames.clear();
                    batch.compute_all(&mut frames);
                    let done = match &mut lines {
                        Some(lines) => format_lines(lines, &frames),
                        None => Ok(Done::Frames(std::mem::take(&mut frames))),
                    };
                    let _ = spare_tx.send(batch);
                    if done_tx.send((seq, done)).is_err() {
                        return;
                    }
                }
            });
        }
        drop((done_tx, spare_tx));
        let writer = scope.spawn(move || write_in_order(sink, &done_rx));
        let mut planner = Planner {
            current: FrameBatch::new(),
            next_seq: 0,
            jobs: job_tx,
            spare: spare_rx,
        };
        let planned = plan(&mut planner).map_err(RunError::Plan);
        let sent = planned.is_ok().then(|| planner.send());
        // Closing the queue lets the workers, then the writer, finish.
        drop(planner);
        let written = writer
            .join()
            .unwrap_or_else(|_| Err(anyhow::anyhow!("the writer thread failed")));
        let sink = written.map_err(RunError::Write)?;
        if let Some(Err(e)) = sent {
            return Err(RunError::Write(e));
        }
        let t = planned?;
        let out = sink
            .finish(&[])
            .context("cannot end the stream")
            .map_err(RunError::Write)?;
        Ok((t, out))
    })
}

/// The `.fap` lines of `frames`.
fn format_lines(lines: &mut FrameLines, frames: &[Frame]) -> anyhow::Result<Done> {
    let mut out = Vec::with_capacity(frames.len() * 256);
    for f in frames {
        lines.push_frame(f, &mut out)?;
    }
    Ok(Done::Lines(out, frames.len() as u64))
}

/// Receives computed batches, puts them in order and writes them, until every batch is in.
fn write_in_order<W: Write>(
    mut sink: FrameSink<W>,
    done: &Receiver<(u64, anyhow::Result<Done>)>,
) -> anyhow::Result<FrameSink<W>> {
    let mut waiting = BTreeMap::new();
    let mut next = 0u64;
    for (seq, result) in done {
        waiting.insert(seq, result);
        while let Some(result) = waiting.remove(&next) {
            match result? {
                Done::Lines(bytes, frames) => sink.write_lines(&bytes, frames)?,
                Done::Frames(frames) => {
                    for f in &frames {
                        sink.write_frame(f)?;
                    }
                }
            }
            next += 1;
        }
    }
    anyhow::ensure!(waiting.is_empty(), "a frame worker stopped early");
    Ok(sink)
}
