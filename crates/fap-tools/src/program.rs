//! External programs (eSpeak NG, ffmpeg) on a leash: every wait has a time limit, their
//! standard error is read on a thread and kept only up to [`MAX_STDERR_BYTES`], and what is
//! quoted from it is escaped so that no terminal control sequence reaches the terminal.
//!
//! The limits are documented in `docs/reliability.md`; [`TIME_LIMIT_ENV`] sets one limit,
//! in seconds, for every program instead (for a slow machine, or a test).

use std::io::{Read, Write};
use std::process::{Child, ChildStderr, ChildStdin, ExitStatus};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender};
use std::time::{Duration, Instant};

/// The environment variable that overrides every program's time limit, in seconds.
pub(crate) const TIME_LIMIT_ENV: &str = "FAP_PROGRAM_TIMEOUT";

/// The most bytes of a program's standard error that are kept (the rest is read and
/// dropped, so the program never blocks on a full pipe).
pub(crate) const MAX_STDERR_BYTES: usize = 16 * 1024;

/// `default`, or the limit [`TIME_LIMIT_ENV`] gives (a positive number of seconds).
pub(crate) fn time_limit(default: Duration) -> Duration {
    std::env::var(TIME_LIMIT_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0 && *s < 1e9)
        .map_or(default, Duration::from_secs_f64)
}

/// Waits for `child` to end, at most `limit`; `None` when the limit passed, and then the
/// child has been killed (and reaped).
///
/// # Errors
/// The child's status cannot be read.
pub fn wait_for(child: &mut Child, limit: Duration) -> std::io::Result<Option<ExitStatus>> {
    let deadline = Instant::now() + limit;
    let mut pause = Duration::from_millis(1);
    loop {
        if let Some(status) = child.try_wait()? {
            return Ok(Some(status));
        }
        let now = Instant::now();
        if now >= deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Ok(None);
        }
        std::thread::sleep(pause.min(deadline - now));
        pause = (pause * 2).min(Duration::from_millis(50));
    }
}

/// A program's standard error, read on a thread as it comes: the first
/// [`MAX_STDERR_BYTES`] kept.
#[derive(Debug)]
pub(crate) struct Stderr {
    rx: Receiver<Vec<u8>>,
}

impl Stderr {
    /// Starts reading `pipe`.
    pub fn read(pipe: ChildStderr) -> Stderr {
        let (tx, rx) = mpsc::channel();
        // Without a thread nothing is read, and the receiver gives nothing.
        let _ = std::thread::Builder::new()
            .name("program-stderr".into())
            .spawn(move || {
                let mut kept = Vec::new();
                let mut pipe = pipe;
                let _ = (&mut pipe)
                    .take(MAX_STDERR_BYTES as u64)
                    .read_to_end(&mut kept);
                // Drain the rest without keeping it.
                let _ = std::io::copy(&mut pipe, &mut std::io::sink());
                let _ = tx.send(kept);
            });
        Stderr { rx }
    }

    /// What was read, once the pipe is closed or `grace` has passed (a child of the
    /// program may hold the pipe open long after it ended): then what is known is not
    /// waited for, and nothing is returned.
    pub fn take(self, grace: Duration) -> Vec<u8> {
        self.rx.recv_timeout(grace).unwrap_or_default()
    }
}

/// Why a [`Feeder`] could not hand its bytes on.
#[derive(Debug, thiserror::Error)]
pub enum FeedError {
    /// The program read nothing for the whole time limit.
    #[error("it read nothing for {0:.0?}")]
    TimedOut(Duration),
    /// Writing failed (the program closed its input, or ended).
    #[error("{0}")]
    Io(std::io::Error),
}

/// A program's standard input, written on a thread, so that a program that stops reading
/// is found out after a time limit instead of blocking the writer for ever. One write is
/// in flight while the caller makes the next.
#[derive(Debug)]
pub(crate) struct Feeder {
    tx: Option<SyncSender<Vec<u8>>>,
    acks: Receiver<std::io::Result<()>>,
    in_flight: bool,
}

impl Feeder {
    /// Starts a writer for `stdin`.
    ///
    /// # Errors
    /// The thread cannot be started.
    pub fn new(stdin: ChildStdin) -> std::io::Result<Feeder> {
        let (tx, rx) = mpsc::sync_channel::<Vec<u8>>(0);
        let (ack_tx, acks) = mpsc::channel();
        std::thread::Builder::new()
            .name("program-stdin".into())
            .spawn(move || {
                let mut stdin = stdin;
                for bytes in rx {
                    let done = stdin.write_all(&bytes);
                    let failed = done.is_err();
                    if ack_tx.send(done).is_err() || failed {
                        return;
                    }
                }
            })?;
        Ok(Feeder {
            tx: Some(tx),
            acks,
            in_flight: false,
        })
    }

    /// Waits, at most `limit`, for the write in flight to be done.
    fn settle(&mut self, limit: Duration) -> Result<(), FeedError> {
        if !std::mem::take(&mut self.in_flight) {
            return Ok(());
        }
        match self.acks.recv_timeout(limit) {
            Ok(done) => done.map_err(FeedError::Io),
            Err(RecvTimeoutError::Timeout) => Err(FeedError::TimedOut(limit)),
            Err(RecvTimeoutError::Disconnected) => Err(FeedError::Io(std::io::Error::new(
                std::io::ErrorKind::BrokenPipe,
                "the input writer stopped",
            ))),
        }
    }

    /// Hands `bytes` on, once the write before is done (waiting at most `limit` for it).
    ///
    /// # Errors
    /// The write before failed or did not end within `limit`.
    pub fn write(&mut self, bytes: Vec<u8>, limit: Duration) -> Result<(), FeedError> {
        self.settle(limit)?;
        let tx = self.tx.as_ref().ok_or_else(|| {
            FeedError::Io(std::io::Error::new(
                std::io::ErrorKind::BrokenPipe,
                "the input is closed",
            ))
        })?;
        tx.send(bytes).map_err(|_| {
            FeedError::Io(std::io::Error::new(
                std::io::ErrorKind::BrokenPipe,
                "the input writer stopped",
            ))
        })?;
        self.in_flight = true;
        Ok(())
    }

    /// Waits, at most `limit`, for the last write, then closes the program's input.
    ///
    /// # Errors
    /// As [`Feeder::write`].
    pub fn close(mut self, limit: Duration) -> Result<(), FeedError> {
        let done = self.settle(limit);
        drop(self.tx.take());
        done
    }
}

/// How long [`Stderr::take`] waits for the pipe to close after the program ended.
pub(crate) const STDERR_GRACE: Duration = Duration::from_secs(2);

/// `text` with every control character other than a line end or tab escaped (`\u{1b}`),
/// so that a program's message cannot move the cursor, change colours or retitle the
/// terminal when it is quoted.
pub(crate) fn escape_controls(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() && c != '\n' && c != '\t' {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// The first line of `stderr` that is not blank, escaped ([`escape_controls`]) and cut to
/// 300 characters: what a message quotes of a program.
pub(crate) fn first_line(stderr: &[u8]) -> String {
    let text = String::from_utf8_lossy(stderr);
    let line = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    let mut line = escape_controls(line.trim_end());
    if let Some((cut, _)) = line.char_indices().nth(300) {
        line.truncate(cut);
        line.push('…');
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::process::{Command, Stdio};

    #[test]
    fn control_sequences_are_escaped() {
        assert_eq!(
            escape_controls("a\u{1b}]0;title\u{7}b\r\n"),
            "a\\u{1b}]0;title\\u{7}b\\u{d}\n"
        );
        assert_eq!(first_line(b"\n\n  \x1b[31mred\n2"), "  \\u{1b}[31mred");
    }

    #[test]
    fn a_program_that_never_ends_is_stopped() {
        let mut child = Command::new("sleep")
            .arg("30")
            .stdout(Stdio::null())
            .spawn()
            .expect("sleep runs");
        let t = Instant::now();
        let status = wait_for(&mut child, Duration::from_millis(200)).expect("wait");
        assert!(status.is_none());
        assert!(t.elapsed() < Duration::from_secs(20));
    }

    #[test]
    fn a_program_that_stops_reading_is_found_out() {
        let mut child = Command::new("sleep")
            .arg("30")
            .stdin(Stdio::piped())
            .spawn()
            .expect("sleep runs");
        let mut feed = Feeder::new(child.stdin.take().expect("stdin")).expect("feeder");
        let limit = Duration::from_millis(300);
        let mut result = Ok(());
        // A pipe holds 64 KiB or so: a few megabytes cannot all go in.
        for _ in 0..64 {
            result = feed.write(vec![0u8; 1 << 20], limit);
            if result.is_err() {
                break;
            }
        }
        assert!(matches!(result, Err(FeedError::TimedOut(_))), "{result:?}");
        let _ = child.kill();
        let _ = child.wait();
    }

    #[test]
    fn stderr_is_kept_up_to_the_cap_and_drained() {
        let mut child = Command::new("sh")
            .args(["-c", "head -c 1000000 /dev/zero >&2; echo done"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("sh runs");
        let err = Stderr::read(child.stderr.take().expect("stderr"));
        let status = wait_for(&mut child, Duration::from_secs(60)).expect("wait");
        assert!(status.is_some_and(|s| s.success()));
        assert_eq!(err.take(Duration::from_secs(60)).len(), MAX_STDERR_BYTES);
    }
}
