//! Work done on several threads (a rayon pool) and delivered in order.
//!
//! [`run`] lets a producer on the caller's thread submit items one at a time; the pool
//! works on them, each thread with its own state, and the results reach the consumer on
//! the caller's thread in the order the items were submitted. The results are the ones a
//! single thread gives, however many threads there are. At most [`IN_FLIGHT_PER_THREAD`]
//! items a thread are submitted and not yet consumed, so memory does not grow with the
//! stream. The first error in submission order, from the work or from the consumer, stops
//! the work and is the one returned; the consumer has then received exactly the results
//! before it.

use std::any::Any;
use std::collections::BTreeMap;
use std::panic::AssertUnwindSafe;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};

/// Items a thread may have submitted and not yet consumed.
pub const IN_FLIGHT_PER_THREAD: usize = 3;

/// The number of threads `--jobs` asks for: its value, or every core when it is absent.
pub fn threads(jobs: Option<u16>) -> usize {
    jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        usize::from,
    )
}

/// [`Submitter::submit`] refused an item: the work or the consumer failed, and [`run`]
/// returns that error. A producer stops at this and returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the parallel work stopped")]
pub struct Stopped;

/// Why [`run`] failed.
#[derive(Debug)]
pub enum RunError<Q> {
    /// The producer failed, with its own error, while the work and the consumer did not.
    Produce(Q),
    /// The work on an item, the consumer, or the thread pool failed. When the producer
    /// failed as well, this is the error given: it explains the other.
    Work(anyhow::Error),
}

/// The producer's handle: hands items to the pool, in order.
pub struct Submitter<'a, T> {
    inner: &'a mut dyn Submit<T>,
}

impl<T> Submitter<'_, T> {
    /// Hands `item` to the pool. When the window of items in flight is full, first waits
    /// for the oldest one and hands it, and any that follow it and are done, to the
    /// consumer.
    ///
    /// # Errors
    /// [`Stopped`] once the work on an item or the consumer has failed.
    pub fn submit(&mut self, item: T) -> Result<(), Stopped> {
        self.inner.submit(item)
    }
}

/// What [`Submitter`] hides: the pool's types.
trait Submit<T> {
    fn submit(&mut self, item: T) -> Result<(), Stopped>;
}

/// What became of one item.
enum Outcome<R> {
    /// The work's result.
    Done(anyhow::Result<R>),
    /// The work panicked, with this payload.
    Panicked(Box<dyn Any + Send>),
    /// Not worked on: an earlier item failed.
    Skipped,
}

/// An item's outcome with its sequence number.
type Numbered<R> = (u64, Outcome<R>);

/// Why the run stopped.
enum Failure {
    Error(anyhow::Error),
    Panic(Box<dyn Any + Send>),
}

/// What every task of the pool shares.
struct Shared<'s, S, W> {
    work: &'s W,
    /// One state a pool thread, by `rayon::current_thread_index`.
    states: &'s [Mutex<&'s mut S>],
    /// The lowest sequence number whose work failed (`u64::MAX`: none); later items are
    /// skipped.
    first_failure: &'s AtomicU64,
}

impl<S, W> Clone for Shared<'_, S, W> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S, W> Copy for Shared<'_, S, W> {}

/// The caller's side of a run.
struct Inner<'a, 'scope, S, R, W> {
    scope: &'a rayon::Scope<'scope>,
    shared: Shared<'scope, S, W>,
    /// Where the tasks send `(sequence number, outcome)`, and where they arrive.
    results: (Sender<Numbered<R>>, Receiver<Numbered<R>>),
    consume: &'a mut dyn FnMut(R) -> anyhow::Result<()>,
    window: u64,
    /// The sequence number the next item gets.
    submitted: u64,
    /// How many results went to the consumer.
    delivered: u64,
    /// Results that came back before their turn.
    waiting: BTreeMap<u64, Outcome<R>>,
    failure: Option<Failure>,
}

impl<S, R, W> Inner<'_, '_, S, R, W> {
    fn stopped(&self) -> bool {
        self.failure.is_some() || self.shared.first_failure.load(Ordering::Acquire) != u64::MAX
    }

    fn fail(&mut self, failure: Failure) {
        // Items not started yet are not worked on.
        self.shared.first_failure.store(0, Ordering::Release);
        self.failure.get_or_insert(failure);
    }

    /// Waits for one result, then hands to the consumer every result whose turn it is.
    fn receive_one(&mut self) {
        let Ok((seq, outcome)) = self.results.1.recv() else {
            self.fail(Failure::Error(anyhow::anyhow!(
                "the worker threads stopped"
            )));
            return;
        };
        self.waiting.insert(seq, outcome);
        while let Some(outcome) = self.waiting.remove(&self.delivered) {
            self.delivered += 1;
            let failure = match outcome {
                Outcome::Done(Ok(r)) => match (self.consume)(r) {
                    Ok(()) => continue,
                    Err(e) => Failure::Error(e),
                },
                Outcome::Done(Err(e)) => Failure::Error(e),
                Outcome::Panicked(payload) => Failure::Panic(payload),
                // An item is skipped only after an earlier one failed, and delivery stops
                // at that one.
                Outcome::Skipped => {
                    Failure::Error(anyhow::anyhow!("a worker thread skipped an item"))
                }
            };
            self.fail(failure);
            return;
        }
    }

    /// Waits until every submitted item is consumed, or the run failed.
    fn drain(&mut self) {
        while self.failure.is_none() && self.delivered < self.submitted {
            self.receive_one();
        }
    }
}

impl<'scope, S, T, R, W> Submit<T> for Inner<'_, 'scope, S, R, W>
where
    S: Send,
    T: Send + 'scope,
    R: Send + 'scope,
    W: Fn(&mut S, T) -> anyhow::Result<R> + Sync,
{
    fn submit(&mut self, item: T) -> Result<(), Stopped> {
        while !self.stopped() && self.submitted - self.delivered >= self.window {
            self.receive_one();
        }
        if self.stopped() {
            return Err(Stopped);
        }
        let seq = self.submitted;
        self.submitted += 1;
        let shared = self.shared;
        let results = self.results.0.clone();
        self.scope.spawn(move |_| {
            let outcome = work_on(shared, seq, item);
            // The caller stops listening only once it has failed.
            let _ = results.send((seq, outcome));
        });
        Ok(())
    }
}

/// Item `seq`'s work, on a pool thread.
fn work_on<S, T, R, W>(shared: Shared<'_, S, W>, seq: u64, item: T) -> Outcome<R>
where
    W: Fn(&mut S, T) -> anyhow::Result<R>,
{
    if seq > shared.first_failure.load(Ordering::Acquire) {
        return Outcome::Skipped;
    }
    let slot = rayon::current_thread_index().unwrap_or(0) % shared.states.len();
    let outcome = match shared.states.get(slot).map(Mutex::lock) {
        Some(Ok(mut state)) => {
            match std::panic::catch_unwind(AssertUnwindSafe(|| (shared.work)(&mut state, item))) {
                Ok(result) => Outcome::Done(result),
                Err(payload) => Outcome::Panicked(payload),
            }
        }
        _ => Outcome::Done(Err(anyhow::anyhow!(
            "a worker thread failed on an earlier item"
        ))),
    };
    if !matches!(outcome, Outcome::Done(Ok(_))) {
        shared.first_failure.fetch_min(seq, Ordering::AcqRel);
    }
    outcome
}

/// Runs `produce` on this thread with a [`Submitter`]; works on what it submits on
/// `states.len()` threads of a new rayon pool named `name-N`, thread N with its own
/// state; and hands each result to `consume` on this thread, in submission order. Waits
/// for every submitted item before it returns what `produce` returned.
///
/// `work` must not itself run tasks on the pool (through rayon's global functions).
///
/// # Errors
/// See [`RunError`]. A panic in `work` is resumed on this thread.
pub fn run<S, T, R, P, Q>(
    name: &str,
    states: &mut [S],
    work: impl Fn(&mut S, T) -> anyhow::Result<R> + Sync,
    mut consume: impl FnMut(R) -> anyhow::Result<()>,
    produce: impl FnOnce(Submitter<'_, T>) -> Result<P, Q>,
) -> Result<P, RunError<Q>>
where
    S: Send,
    T: Send,
    R: Send,
{
    if states.is_empty() {
        return Err(RunError::Work(anyhow::anyhow!("no worker thread")));
    }
    let name = name.to_owned();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(states.len())
        .thread_name(move |i| format!("{name}-{i}"))
        .build()
        .map_err(|e| RunError::Work(e.into()))?;
    let window =
        u64::try_from(states.len().saturating_mul(IN_FLIGHT_PER_THREAD)).unwrap_or(u64::MAX);
    let states: Vec<Mutex<&mut S>> = states.iter_mut().map(Mutex::new).collect();
    let first_failure = AtomicU64::new(u64::MAX);
    let shared = Shared {
        work: &work,
        states: &states,
        first_failure: &first_failure,
    };
    let (produced, failure) = pool.in_place_scope(|scope| {
        let mut inner = Inner {
            scope,
            shared,
            results: channel(),
            consume: &mut consume,
            window,
            submitted: 0,
            delivered: 0,
            waiting: BTreeMap::new(),
            failure: None,
        };
        let produced = produce(Submitter { inner: &mut inner });
        inner.drain();
        (produced, inner.failure)
    });
    match failure {
        Some(Failure::Panic(payload)) => std::panic::resume_unwind(payload),
        Some(Failure::Error(e)) => Err(RunError::Work(e)),
        None => produced.map_err(RunError::Produce),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Squares `0..n` on `threads` threads, each counting its items in its state.
    fn squares(threads: usize, n: u64) -> (Vec<u64>, u64) {
        let mut states = vec![0u64; threads];
        let mut out = Vec::new();
        let r = run(
            "test",
            &mut states,
            |count, k: u64| {
                *count += 1;
                Ok(k * k)
            },
            |r| {
                out.push(r);
                Ok(())
            },
            |mut s| (0..n).try_for_each(|k| s.submit(k)),
        );
        assert!(r.is_ok());
        (out, states.iter().sum())
    }

    /// Submits `0..n` until refused, counting the items taken in `submitted`.
    fn submit_counting(
        s: &mut Submitter<'_, u64>,
        n: u64,
        submitted: &mut u64,
    ) -> Result<(), Stopped> {
        for k in 0..n {
            s.submit(k)?;
            *submitted += 1;
        }
        Ok(())
    }

    #[test]
    fn results_come_in_submission_order_on_any_number_of_threads() {
        let want: Vec<u64> = (0..500).map(|k| k * k).collect();
        for threads in [1, 2, 5] {
            assert_eq!(squares(threads, 500), (want.clone(), 500), "{threads}");
        }
    }

    #[test]
    fn nothing_submitted_is_nothing_consumed() {
        assert_eq!(squares(3, 0), (vec![], 0));
    }

    #[test]
    fn the_first_failing_item_in_order_stops_the_run_after_the_ones_before_it() {
        for threads in [1, 4] {
            let mut states = vec![(); threads];
            let mut out = Vec::new();
            let mut submitted = 0u64;
            let r = run(
                "test",
                &mut states,
                |(), k: u64| {
                    anyhow::ensure!(k != 40 && k != 70, "item {k}");
                    Ok(k)
                },
                |r| {
                    out.push(r);
                    Ok(())
                },
                |mut s| submit_counting(&mut s, 10_000, &mut submitted),
            );
            let Err(RunError::Work(e)) = r else {
                panic!("no failure")
            };
            assert_eq!(e.to_string(), "item 40");
            assert_eq!(out, (0..40).collect::<Vec<_>>());
            // The producer was stopped within the window of the failure.
            let window = (threads * IN_FLIGHT_PER_THREAD) as u64;
            assert!(submitted <= 41 + window, "{submitted}");
        }
    }

    #[test]
    fn a_failing_consumer_stops_the_producer() {
        let mut states = vec![(); 3];
        let mut submitted = 0u64;
        let mut worked = std::sync::atomic::AtomicU64::new(0);
        let r = run(
            "test",
            &mut states,
            |(), k: u64| {
                worked.fetch_add(1, Ordering::Relaxed);
                Ok(k)
            },
            |r| {
                anyhow::ensure!(r < 5, "full at {r}");
                Ok(())
            },
            |mut s| submit_counting(&mut s, 10_000, &mut submitted),
        );
        let Err(RunError::Work(e)) = r else {
            panic!("no failure")
        };
        assert_eq!(e.to_string(), "full at 5");
        let window = (3 * IN_FLIGHT_PER_THREAD) as u64;
        assert!(submitted <= 6 + window, "{submitted}");
        assert!(*worked.get_mut() <= 6 + window);
    }

    #[test]
    fn a_failing_producer_gives_its_own_error_and_its_items_are_consumed() {
        let mut states = vec![(); 2];
        let mut out = Vec::new();
        let r = run(
            "test",
            &mut states,
            |(), k: u64| Ok(k),
            |r| {
                out.push(r);
                Ok(())
            },
            |mut s| {
                for k in 0..20 {
                    s.submit(k).map_err(|_| "stopped")?;
                }
                Err::<(), _>("no more input")
            },
        );
        assert!(matches!(r, Err(RunError::Produce("no more input"))));
        assert_eq!(out, (0..20).collect::<Vec<_>>());
    }

    #[test]
    fn no_state_is_an_error() {
        let r = run(
            "test",
            &mut Vec::<()>::new(),
            |(), k: u64| Ok(k),
            |_| Ok(()),
            |mut s| s.submit(0),
        );
        assert!(matches!(r, Err(RunError::Work(_))));
    }

    #[test]
    #[should_panic(expected = "boom")]
    fn a_panic_in_the_work_is_resumed_on_the_caller() {
        let mut states = vec![(); 2];
        let _ = run(
            "test",
            &mut states,
            |(), k: u64| {
                assert!(k != 3, "boom");
                Ok(k)
            },
            |_| Ok(()),
            |mut s| (0..10).try_for_each(|k| s.submit(k)),
        );
    }
}
