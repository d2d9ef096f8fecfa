//! Interrupts: on SIGINT (Ctrl-C) or SIGTERM every program removes the temporary files it
//! was writing (registered by [`crate::output::Output`]) and exits with status 130, so an
//! interrupted run never leaves a partial output behind. A closed standard output (EPIPE)
//! is handled where output is written (exit 0, see [`crate::exit::is_broken_pipe`]).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Exit status after an interrupt (128 + SIGINT).
pub const INTERRUPTED: i32 = 130;

/// Installs the handler (once; later calls do nothing).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        clean_up();
        eprintln!("interrupted; no output was written");
        std::process::exit(INTERRUPTED);
    });
}

/// Removes every registered temporary file.
pub fn clean_up() {
    let files = match PENDING.lock() {
        Ok(mut g) => std::mem::take(&mut *g),
        Err(p) => std::mem::take(&mut *p.into_inner()),
    };
    for f in files {
        if f.is_dir() {
            let _ = std::fs::remove_dir_all(f);
        } else {
            let _ = std::fs::remove_file(f);
        }
    }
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
