//! Interrupts: on SIGINT (Ctrl-C), SIGTERM or SIGHUP every program removes the temporary
//! files it was writing (registered by [`crate::output::OutputSink`]) and exits with status
//! 128 + the signal's number (130, 143, 129), so an interrupted run never leaves a partial
//! output behind. A closed standard output (EPIPE) is handled where output is written
//! (exit 0, see [`crate::exit::is_broken_pipe`]).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The signals that end a program cleanly.
#[cfg(unix)]
const SIGNALS: [i32; 3] = [
    signal_hook::consts::SIGINT,
    signal_hook::consts::SIGTERM,
    signal_hook::consts::SIGHUP,
];

/// Installs the handler: a thread that waits for the signals (once; later calls do
/// nothing).
pub fn install() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        #[cfg(unix)]
        if let Ok(mut signals) = signal_hook::iterator::Signals::new(SIGNALS) {
            std::thread::spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    let removed = clean_up();
                    if removed > 0 {
                        eprintln!("interrupted; the unfinished output was removed");
                    } else {
                        eprintln!("interrupted");
                    }
                    std::process::exit(128 + sig);
                }
            });
        }
    });
}

/// Removes every registered temporary file; returns how many there were.
pub(crate) fn clean_up() -> usize {
    let files = match PENDING.lock() {
        Ok(mut g) => std::mem::take(&mut *g),
        Err(p) => std::mem::take(&mut *p.into_inner()),
    };
    let n = files.len();
    for f in files {
        if f.is_dir() {
            let _ = std::fs::remove_dir_all(f);
        } else {
            let _ = std::fs::remove_file(f);
        }
    }
    n
}

/// Registers a temporary file (or folder) to remove on interrupt.
pub fn register(path: &Path) {
    if let Ok(mut g) = PENDING.lock() {
        g.push(path.to_path_buf());
    }
}

/// Forgets a temporary file (it was renamed into place or removed).
pub fn unregister(path: &Path) {
    if let Ok(mut g) = PENDING.lock() {
        g.retain(|p| p != path);
    }
}
