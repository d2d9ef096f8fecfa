//! How to read a stream: [`ReadOptions`] and [`ReadMode`].

use crate::fap::dialect::Dialect;
use crate::fap::limits::Limits;

/// What the reader does with an invalid frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ReadMode {
    /// Stop at the first error: the iterator yields it and then ends. Default.
    #[default]
    Strict,
    /// Record each error as a [`Diagnostic`](crate::fap::Diagnostic), skip the frame it is in, and go on; the
    /// iterator yields only I/O and limit errors, which end reading.
    Lenient,
}

/// How to read a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct ReadOptions {
    /// The dialect, or `None` to detect it from the content. Default: `None`.
    ///
    /// Detection: a header name with spaces means Greta; version `2.0` means VREng; a
    /// 69-entry mask means Greta; FAP 1/2 written as one number each means the older
    /// Xface/Crystal form; otherwise Xface 1.0.
    pub dialect: Option<Dialect>,
    /// Strict or lenient. Default: [`ReadMode::Strict`].
    pub mode: ReadMode,
    /// Input limits. Default: [`Limits::default`].
    pub limits: Limits,
}

impl ReadOptions {
    /// The defaults: detect the dialect, strict, default limits.
    pub fn new() -> ReadOptions {
        ReadOptions::default()
    }

    /// Sets the dialect (`None` detects it).
    pub fn dialect(mut self, dialect: Option<Dialect>) -> ReadOptions {
        self.dialect = dialect;
        self
    }

    /// Sets the mode.
    pub fn mode(mut self, mode: ReadMode) -> ReadOptions {
        self.mode = mode;
        self
    }

    /// Sets the limits.
    pub fn limits(mut self, limits: Limits) -> ReadOptions {
        self.limits = limits;
        self
    }
}
