//! The dialects of the `.fap` text format.

use std::fmt;
use std::str::FromStr;

/// A `.fap` dialect: how masks and FAP 1/2 are written and what the frame numbers mean.
///
/// | dialect | mask tokens | FAP 1 / FAP 2 tokens | frame numbers | header name |
/// |---|---|---|---|---|
/// | `Xface` (1.0) | 68 | 4 / 6 | 0..N−1 | one token |
/// | `XfaceOld` (older Xface, Crystal TTVS) | 68 | 1 / 1 | 0..N−1 | one token |
/// | `Greta` | 69 (last always 0) | 1 / 1 | 0..N−1 | may contain spaces |
/// | `Vreng` (versions 2.0/2.1) | 68 | 1 / 1 | 0..N−1 or 1..N | one token |
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Dialect {
    /// Xface 1.0 (`FAPFile`): the default for writing.
    #[default]
    Xface,
    /// The older Xface reader used by Crystal TTVS: FAP 1 and 2 are one number each.
    XfaceOld,
    /// Greta: 69-entry masks, integer values, names with spaces.
    Greta,
    /// VREng: version 2.0 or 2.1, frames may be numbered from 1.
    Vreng,
}

impl Dialect {
    /// All dialects.
    pub const ALL: [Dialect; 4] = [
        Dialect::Xface,
        Dialect::XfaceOld,
        Dialect::Greta,
        Dialect::Vreng,
    ];

    /// The name used on command lines and in reports (`xface`, `xface-old`, `greta`, `vreng`).
    pub const fn name(self) -> &'static str {
        match self {
            Dialect::Xface => "xface",
            Dialect::XfaceOld => "xface-old",
            Dialect::Greta => "greta",
            Dialect::Vreng => "vreng",
        }
    }

    /// The number of mask tokens per frame.
    pub const fn mask_len(self) -> usize {
        match self {
            Dialect::Greta => 69,
            _ => 68,
        }
    }

    /// True if FAP 1 and 2 are written as their compound fields (4 and 6 tokens).
    pub const fn compound_high_level(self) -> bool {
        matches!(self, Dialect::Xface)
    }

    /// True if frame numbers may run 1..=N instead of 0..N.
    pub const fn allows_one_based_frames(self) -> bool {
        matches!(self, Dialect::Vreng)
    }
}

impl fmt::Display for Dialect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The text names no dialect.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown dialect `{0}` (expected xface, xface-old, greta or vreng)")]
pub struct ParseDialectError(pub String);

impl FromStr for Dialect {
    type Err = ParseDialectError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Dialect::ALL
            .into_iter()
            .find(|d| d.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| ParseDialectError(s.to_owned()))
    }
}
