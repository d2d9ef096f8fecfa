//! Argument types shared by several programs.

use std::ops::RangeInclusive;

use clap::ValueEnum;
use fap_format::fap::Dialect;

/// The input dialect choice: detect it, or name one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DialectArg {
    /// Detect from the content.
    Auto,
    /// Xface 1.0: 68-entry masks, FAP 1/2 as 4 and 6 fields.
    Xface,
    /// Older Xface and Crystal TTVS: FAP 1/2 as one number each.
    XfaceOld,
    /// Greta: 69-entry masks, names with spaces, integers.
    Greta,
    /// VREng: versions 2.0/2.1, frames may be numbered from 1.
    Vreng,
}

impl DialectArg {
    /// The dialect, or `None` for auto-detection.
    pub fn dialect(self) -> Option<Dialect> {
        match self {
            DialectArg::Auto => None,
            DialectArg::Xface => Some(Dialect::Xface),
            DialectArg::XfaceOld => Some(Dialect::XfaceOld),
            DialectArg::Greta => Some(Dialect::Greta),
            DialectArg::Vreng => Some(Dialect::Vreng),
        }
    }
}

/// Parses a frame range `A..B` (both included), `A..`, `..B` or a single frame `N`.
///
/// # Errors
/// A message for clap when the text is not such a range.
pub fn parse_frame_range(text: &str) -> Result<RangeInclusive<u32>, String> {
    let number = |t: &str, what: &str| -> Result<u32, String> {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{t}` is not a frame number ({what} of the range)"))
    };
    let range = match text.split_once("..") {
        None => {
            let n = number(text, "the frame")?;
            n..=n
        }
        Some((a, b)) => {
            let start = if a.trim().is_empty() {
                0
            } else {
                number(a, "the start")?
            };
            let end = if b.trim().is_empty() {
                u32::MAX
            } else {
                number(b.trim_start_matches('='), "the end")?
            };
            start..=end
        }
    };
    if range.start() > range.end() {
        return Err(format!(
            "the range {text} is empty: its start is after its end"
        ));
    }
    Ok(range)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges() {
        assert_eq!(parse_frame_range("10..20"), Ok(10..=20));
        assert_eq!(parse_frame_range("10..=20"), Ok(10..=20));
        assert_eq!(parse_frame_range("5.."), Ok(5..=u32::MAX));
        assert_eq!(parse_frame_range("..7"), Ok(0..=7));
        assert_eq!(parse_frame_range("3"), Ok(3..=3));
        assert!(parse_frame_range("20..10").is_err());
        assert!(parse_frame_range("a..b").is_err());
        assert!(parse_frame_range("-1..4").is_err());
    }
}
