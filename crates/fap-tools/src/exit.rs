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
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            || cause
                .downcast_ref::<fap_format::fap::Error>()
                .is_some_and(|e| matches!(e, fap_format::fap::Error::Io(io) if io.kind() == std::io::ErrorKind::BrokenPipe))
    })
}
