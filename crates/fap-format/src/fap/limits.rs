//! Limits that bound what a reader accepts before it allocates anything.

/// Bounds on input, checked before allocation. Each has its own error
/// ([`super::LimitError`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct Limits {
    /// The longest line, in bytes, line end excluded. A 68-entry mask needs 136 bytes and a
    /// value line of 66 six-digit floats under 700. Default: 65,536.
    pub max_line_len: usize,
    /// The longest header name, in bytes. Xface reads the name into a 255-byte buffer, so
    /// 254 is the most it can hold. Default: 254.
    pub max_name_len: usize,
    /// The largest declared frame count and the largest frame number. Default: 10,000,000
    /// (over four days at 25 fps).
    pub max_frames: u64,
    /// The most `#` comment lines kept in one run (before a frame or the header).
    /// Default: 10,000.
    pub max_comments: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_line_len: 65_536,
            max_name_len: 254,
            max_frames: 10_000_000,
            max_comments: 10_000,
        }
    }
}

impl Limits {
    /// The defaults.
    pub fn new() -> Limits {
        Limits::default()
    }

    /// Sets [`Limits::max_line_len`].
    pub fn max_line_len(mut self, bytes: usize) -> Limits {
        self.max_line_len = bytes;
        self
    }

    /// Sets [`Limits::max_frames`].
    pub fn max_frames(mut self, frames: u64) -> Limits {
        self.max_frames = frames;
        self
    }

    /// Sets [`Limits::max_name_len`].
    pub fn max_name_len(mut self, bytes: usize) -> Limits {
        self.max_name_len = bytes;
        self
    }

    /// Sets [`Limits::max_comments`].
    pub fn max_comments(mut self, lines: usize) -> Limits {
        self.max_comments = lines;
        self
    }
}
