//! Live generation for dialog systems: text pushed as it arrives, frames out as soon as
//! they are final, or, in real time, when the wall clock reaches them.
//!
//! [`Session`] is the machine without threads: a [`FragmentReader`] feeding a
//! [`Generator`]. [`spawn`] runs one on a worker thread and gives a push side for text
//! ([`TextSender`]) and an iterator of [`Event`]s ([`LiveFrames`]); `fap-gen --stream` is
//! that, written to standard output.
//!
//! Without real time, frames come out as soon as no later text can change them, and the
//! frames of the whole input are those of [`crate::generate()`] on the fragments
//! concatenated. In real time ([`LiveOptions::realtime`]), frame n comes out at t0 + n/fps
//! (t0 when the worker starts). When text has not come by the time the face must move on,
//! the input rests ([`Generator::commit_frames`]): rest frames — the mouth at rest, blinks
//! going on, the expression of the open elements held — and text that arrives later starts
//! [`LiveOptions::lead_s`] after the next frame still to come.
//!
//! ```
//! use fap_blend::live::{self, Event, LiveOptions};
//! use fap_blend::model::Model;
//! let (text, frames) = live::spawn(Model::default_model(), LiveOptions::default())?;
//! text.send("你好。".into())?;
//! drop(text); // the end of the input
//! let n = frames.filter(|e| matches!(e, Event::Frame(_))).count();
//! assert!(n > 20);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use fap_format::fap::Frame;

use crate::error::{TextError, TextWarning};
use crate::generate::{GenError, GenOptions, Generator, SegmentKind};
use crate::model::Model;
use crate::ssml::{FragmentReader, TextOptions};

/// The lead of text that arrives during a rest, seconds (see [`LiveOptions::lead_s`]).
pub const DEFAULT_LEAD_S: f64 = 0.2;

/// Events waiting for the reader before the worker blocks.
const EVENT_QUEUE: usize = 1024;

/// The most frames the worker takes from the generator before it hands them on, so that a
/// long run of frames made final at once (a run of pauses ended by a syllable, or by the
/// end of the input) goes through in constant memory.
const POLL_FRAMES: usize = 256;

/// How a live session runs.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct LiveOptions {
    /// Generation options.
    pub generation: GenOptions,
    /// How the text is read.
    pub read: TextOptions,
    /// Frames paced to the wall clock, with rest frames while no text comes.
    pub realtime: bool,
    /// In real time, how far after the next frame to come text that arrives during a rest
    /// starts, seconds (at least 0.15 s and a frame). Its anticipatory coarticulation
    /// before that frame is cut, since the frames are out; from the model's lookahead
    /// ([`Generator::lookahead_s`]) up nothing is cut, at the cost of that much delay.
    pub lead_s: f64,
    /// Also report each viseme and each rest as it is placed.
    pub events: bool,
}

impl Default for LiveOptions {
    fn default() -> Self {
        LiveOptions {
            generation: GenOptions::default(),
            read: TextOptions::default(),
            realtime: false,
            lead_s: DEFAULT_LEAD_S,
            events: false,
        }
    }
}

impl LiveOptions {
    /// Sets the generation options.
    pub fn generation(mut self, generation: GenOptions) -> Self {
        self.generation = generation;
        self
    }
    /// Sets how the text is read.
    pub fn read(mut self, read: TextOptions) -> Self {
        self.read = read;
        self
    }
    /// Turns real-time pacing on or off.
    pub fn realtime(mut self, on: bool) -> Self {
        self.realtime = on;
        self
    }
    /// Sets the lead of text after a rest.
    pub fn lead_s(mut self, lead_s: f64) -> Self {
        self.lead_s = lead_s;
        self
    }
    /// Turns viseme and rest events on or off.
    pub fn events(mut self, on: bool) -> Self {
        self.events = on;
        self
    }
}

/// What a live session gives.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // frames are nearly every event; boxing costs more
pub enum Event {
    /// A final frame.
    Frame(Frame),
    /// A viseme placed ([`LiveOptions::events`]).
    Viseme {
        /// Its syllable, tone-numbered (`ni3`).
        syllable: String,
        /// The viseme's label (`n`, `i`, ...).
        viseme: String,
        /// Its target time, seconds (t_on = t_c = t_off for a viseme).
        t_on: f64,
        /// Equal to `t_on`.
        t_off: f64,
    },
    /// The input rested from `from_s` to `to_s` ([`LiveOptions::events`]): a pause of that
    /// length stands there. Consecutive rests are reported as one, when text comes or the
    /// input ends.
    Rest {
        /// Start, seconds.
        from_s: f64,
        /// End, seconds.
        to_s: f64,
    },
    /// A fallback taken in the text.
    Warning(TextWarning),
    /// A fragment that could not be read; it is skipped and the session goes on.
    Rejected(TextError),
    /// An element still open when the input ended (the error is at its start tag): its
    /// text was read and said, and the element ends with the input.
    Unclosed(TextError),
}

/// The live machine without threads: fragments in, events out.
#[derive(Debug)]
pub struct Session<'m> {
    reader: FragmentReader<'static>,
    generator: Generator<'m>,
    opts: LiveOptions,
    /// Segments already reported as events.
    reported: usize,
    /// A rest not yet reported.
    rest: Option<(f64, f64)>,
    frames: Vec<Frame>,
}

impl<'m> Session<'m> {
    /// A session with `model` and `opts`.
    ///
    /// # Errors
    /// As [`Generator::new`].
    pub fn new(model: &'m Model, opts: LiveOptions) -> Result<Session<'m>, GenError> {
        Ok(Session {
            reader: FragmentReader::new(opts.read),
            // A session never gives its trace: finished segments are forgotten, so that
            // memory stays flat through a long session.
            generator: Generator::new(model, opts.generation.keep_trace(false))?,
            opts,
            reported: 0,
            rest: None,
            frames: Vec::new(),
        })
    }

    /// The generator.
    pub fn generator(&self) -> &Generator<'m> {
        &self.generator
    }

    /// Reads one fragment and pushes its units (the frames that become final are left for
    /// [`Session::poll`]). A fragment that cannot be read is reported as
    /// [`Event::Rejected`] and changes nothing.
    ///
    /// # Errors
    /// The generator refuses a unit (the stream would be too long, or it has ended).
    pub fn push_text(&mut self, fragment: &str, out: &mut Vec<Event>) -> Result<(), GenError> {
        let script = match self.reader.read(fragment) {
            Ok(s) => s,
            Err(e) => {
                out.push(Event::Rejected(e));
                return Ok(());
            }
        };
        out.extend(script.warnings.into_iter().map(Event::Warning));
        self.flush_rest(out);
        for u in &script.units {
            self.generator.push(u)?;
        }
        self.report(out);
        Ok(())
    }

    /// Makes the frames before `n` final (see [`Generator::commit_frames`]); poll them.
    ///
    /// # Errors
    /// As [`Generator::commit_frames`].
    pub fn commit_frames(&mut self, n: u32, out: &mut Vec<Event>) -> Result<(), GenError> {
        if let Some((from, to)) =
            self.generator
                .commit_frames(n, self.opts.lead_s, self.reader.style())?
        {
            self.rest = Some(match self.rest {
                Some((a, _)) => (a, to),
                None => (from, to),
            });
        }
        self.report(out);
        Ok(())
    }

    /// Appends the frames that are final now.
    pub fn poll(&mut self, out: &mut Vec<Event>) {
        self.generator.poll(&mut self.frames);
        out.extend(self.frames.drain(..).map(Event::Frame));
    }

    /// Appends at most `max` of the frames that are final now; returns how many.
    pub fn poll_max(&mut self, out: &mut Vec<Event>, max: usize) -> usize {
        let got = self.generator.poll_max(&mut self.frames, max);
        out.extend(self.frames.drain(..).map(Event::Frame));
        got
    }

    /// Appends frame [`Generator::next_frame`] if it is final; returns whether it was.
    pub fn poll_one(&mut self, out: &mut Vec<Event>) -> bool {
        let got = self.generator.poll_max(&mut self.frames, 1) == 1;
        out.extend(self.frames.drain(..).map(Event::Frame));
        got
    }

    /// Ends the input: an element still open is reported as [`Event::Unclosed`] (and
    /// closed), and every frame that is left becomes final (`poll` gives them).
    pub fn end_input(&mut self, out: &mut Vec<Event>) {
        if let Err(e) = self.reader.finish() {
            out.push(Event::Unclosed(e));
        }
        self.flush_rest(out);
        self.generator.end_input();
        self.report(out);
    }

    fn flush_rest(&mut self, out: &mut Vec<Event>) {
        if let Some((from_s, to_s)) = self.rest.take()
            && self.opts.events
        {
            out.push(Event::Rest { from_s, to_s });
        }
    }

    /// Reports the visemes placed since the last call.
    fn report(&mut self, out: &mut Vec<Event>) {
        let placed = self.generator.segment_count();
        if self.opts.events {
            for k in self.reported..placed {
                if let Some(s) = self.generator.segment(k)
                    && s.kind == SegmentKind::Viseme
                {
                    out.push(Event::Viseme {
                        syllable: s.syllable.unwrap_or_default(),
                        viseme: s.label,
                        t_on: s.t_on,
                        t_off: s.t_off,
                    });
                }
            }
        }
        self.reported = placed;
    }
}

/// What the push side sends the worker.
#[derive(Debug)]
enum Input {
    /// A fragment of text.
    Text(String),
    /// A fragment the caller could not read itself.
    Rejected(TextError),
}

/// The push side of a live session: text fragments (a line, or an SSML fragment).
/// Dropping it ends the input.
#[derive(Debug)]
pub struct TextSender {
    tx: mpsc::Sender<Input>,
}

/// The session has stopped (its reader went away or generation failed).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the live session has stopped")]
pub struct Stopped;

impl TextSender {
    /// Sends a fragment.
    ///
    /// # Errors
    /// The session has stopped.
    pub fn send(&self, fragment: String) -> Result<(), Stopped> {
        self.tx.send(Input::Text(fragment)).map_err(|_| Stopped)
    }

    /// Reports a fragment the caller could not read (a line that is not UTF-8, say): it
    /// comes out as [`Event::Rejected`] in its place among the events of the text around
    /// it, so that messages stay in input order.
    ///
    /// # Errors
    /// The session has stopped.
    pub fn reject(&self, error: TextError) -> Result<(), Stopped> {
        self.tx.send(Input::Rejected(error)).map_err(|_| Stopped)
    }
}

/// The events of a live session, in order; the iterator ends when the session does.
#[derive(Debug)]
pub struct LiveFrames {
    rx: Receiver<Event>,
    worker: Option<JoinHandle<Result<(), GenError>>>,
}

impl Iterator for LiveFrames {
    type Item = Event;

    fn next(&mut self) -> Option<Event> {
        self.rx.recv().ok()
    }
}

impl LiveFrames {
    /// The next event if one is waiting, without blocking.
    pub fn try_next(&mut self) -> Option<Event> {
        self.rx.try_recv().ok()
    }

    /// Waits for the session to end (drop the [`TextSender`] first, and read or drop the
    /// events) and returns how it ended.
    ///
    /// # Errors
    /// Generation failed (the stream would be longer than
    /// [`crate::generate::MAX_DURATION_S`]).
    pub fn finish(mut self) -> Result<(), GenError> {
        // Unblock a worker waiting for room in the queue.
        while self.rx.try_recv().is_ok() {}
        let worker = self.worker.take();
        drop(self.rx);
        match worker.map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            None => Ok(()),
        }
    }
}

/// Starts a live session on a worker thread.
///
/// # Errors
/// As [`Generator::new`].
pub fn spawn(model: Model, opts: LiveOptions) -> Result<(TextSender, LiveFrames), GenError> {
    // Fail here, not in the worker, on bad options.
    Session::new(&model, opts)?;
    let (text_tx, text_rx) = mpsc::channel::<Input>();
    let (event_tx, event_rx) = mpsc::sync_channel::<Event>(EVENT_QUEUE);
    let worker = std::thread::Builder::new()
        .name("fap-live".into())
        .spawn(move || run(&model, opts, &text_rx, &event_tx))
        .map_err(|_| GenError::Ended)?;
    Ok((
        TextSender { tx: text_tx },
        LiveFrames {
            rx: event_rx,
            worker: Some(worker),
        },
    ))
}

/// Sends `events`; false when the reader has gone.
fn send_all(events: &mut Vec<Event>, tx: &SyncSender<Event>) -> bool {
    events.drain(..).all(|e| tx.send(e).is_ok())
}

/// Sends `events`, then every frame that is final, [`POLL_FRAMES`] at a time; false when
/// the reader has gone.
fn send_final(s: &mut Session<'_>, events: &mut Vec<Event>, tx: &SyncSender<Event>) -> bool {
    loop {
        let got = s.poll_max(events, POLL_FRAMES);
        if !send_all(events, tx) {
            return false;
        }
        if got < POLL_FRAMES {
            return true;
        }
    }
}

fn run(
    model: &Model,
    opts: LiveOptions,
    text: &Receiver<Input>,
    events: &SyncSender<Event>,
) -> Result<(), GenError> {
    let mut s = Session::new(model, opts)?;
    let mut out = Vec::new();
    if !opts.realtime {
        for input in text {
            match input {
                Input::Text(fragment) => s.push_text(&fragment, &mut out)?,
                Input::Rejected(e) => out.push(Event::Rejected(e)),
            }
            if !send_final(&mut s, &mut out, events) {
                return Ok(());
            }
        }
        s.end_input(&mut out);
        send_final(&mut s, &mut out, events);
        return Ok(());
    }
    let t0 = Instant::now();
    let frame_s = 1.0 / opts.generation.fps;
    let mut open = true;
    loop {
        let n = s.generator().next_frame();
        let due = t0 + Duration::from_secs_f64(f64::from(n) * frame_s);
        if open {
            match text.recv_timeout(due.saturating_duration_since(Instant::now())) {
                Ok(input) => {
                    match input {
                        Input::Text(fragment) => s.push_text(&fragment, &mut out)?,
                        Input::Rejected(e) => out.push(Event::Rejected(e)),
                    }
                    if !send_all(&mut out, events) {
                        return Ok(());
                    }
                    continue;
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    open = false;
                    s.end_input(&mut out);
                    continue;
                }
            }
        } else if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        if open {
            s.commit_frames(n + 1, &mut out)?;
        }
        let more = s.poll_one(&mut out);
        if !send_all(&mut out, events) || !more && !open {
            return Ok(());
        }
    }
}
