//! Exit codes, the same for every program.

use std::process::ExitCode;

/// Success (warnings allowed).
pub const OK: u8 = 0;
/// The input's content is invalid, or cannot be expressed in the requested output.
pub const INVALID: u8 = 1;
/// A usage error (bad flags) or an I/O error (a file that cannot be read or written).
pub const USAGE_OR_IO: u8 = 2;

/// The help text's paragraph about exit codes.
pub const HELP: &str =
    "Exit status: 0 success (warnings allowed), 1 invalid content, 2 usage or I/O error.";

/// Turns a code into an `ExitCode`.
pub fn code(c: u8) -> ExitCode {
    ExitCode::from(c)
}

/// True if `err` (or its cause) is a broken pipe: the reader of our output went away,
/// which is not a failure of ours (`fap-convert x.fap | head`).
pub(crate) fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            || cause
                .downcast_ref::<fap_format::fap::Error>()
                .is_some_and(|e| matches!(e, fap_format::fap::Error::Io(io) if io.kind() == std::io::ErrorKind::BrokenPipe))
            || cause
                .downcast_ref::<fap_format::SinkError>()
                .and_then(fap_format::SinkError::io_error)
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Why a program failed: the content (exit 1), the way it was called (exit 2), or a file
/// that could not be read or written (exit 2).
#[derive(Debug)]
pub enum Failure {
    /// Invalid content: exit 1.
    Invalid(anyhow::Error),
    /// A usage error (flags that do not go together, a missing argument, an output kind
    /// that cannot hold the result): exit 2.
    Usage(anyhow::Error),
    /// An I/O error (a file that cannot be read or written, a program that cannot be
    /// run): exit 2.
    Io(anyhow::Error),
}

impl Failure {
    /// A usage failure with `message`.
    pub fn usage(message: impl std::fmt::Display) -> Failure {
        Failure::Usage(anyhow::anyhow!("{message}"))
    }

    /// An I/O failure with `message`.
    pub fn io(message: impl std::fmt::Display) -> Failure {
        Failure::Io(anyhow::anyhow!("{message}"))
    }

    /// An invalid-content failure with `message`.
    pub fn invalid(message: impl std::fmt::Display) -> Failure {
        Failure::Invalid(anyhow::anyhow!("{message}"))
    }
}

/// The body of every program's `main`: installs the interrupt handler
/// ([`crate::signals::install`]), runs `run`, prints a failure as `program: message`, and
/// turns the outcome into the documented exit status (a closed output pipe is success).
pub fn run_main(program: &str, run: impl FnOnce() -> Result<u8, Failure>) -> ExitCode {
    crate::signals::install();
    match run() {
        Ok(c) => code(c),
        Err(Failure::Io(e) | Failure::Usage(e) | Failure::Invalid(e)) if is_broken_pipe(&e) => {
            code(OK)
        }
        Err(Failure::Invalid(e)) => {
            eprintln!("{program}: {e:#}");
            code(INVALID)
        }
        Err(Failure::Usage(e) | Failure::Io(e)) => {
            eprintln!("{program}: {e:#}");
            code(USAGE_OR_IO)
        }
    }
}
