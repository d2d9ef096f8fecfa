//! [`FrameRate`]: the one rule for the frame rates the programs take, make, play and encode.

use std::fmt;
use std::str::FromStr;

/// A frame rate, frames a second: a finite number from [`FrameRate::MIN`] to
/// [`FrameRate::MAX`]. Every program checks a rate it is given (`--fps`), infers (a live
/// stream's) or is about to play or encode (a stream's header) through this type, so that
/// all of them accept and refuse the same rates with the same message.
///
/// The bounds are those of the containers written: Y4M and APNG carry a rate in thousandths
/// (so 0.001 is the slowest), and 1000 frames a second is a frame a millisecond, finer than
/// any face moves. A `.fap` header may hold any positive rate (the reader takes it, and
/// `fap-convert --fps` brings it into range); the `.fba` bitstream's own fields hold rates
/// below 256, which the `.fba` encoder checks itself.
///
/// ```
/// use fap_format::FrameRate;
/// let fps: FrameRate = "29.97".parse()?;
/// assert_eq!(fps.get(), 29.97);
/// assert_eq!(fps.to_string(), "29.97");
/// assert!("1e-300".parse::<FrameRate>().is_err());
/// # Ok::<(), fap_format::FrameRateError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct FrameRate(f64);

impl FrameRate {
    /// The slowest rate, frames a second.
    pub const MIN: f64 = 0.001;

    /// The fastest rate, frames a second.
    pub const MAX: f64 = 1000.0;

    /// The rate `fps`.
    ///
    /// # Errors
    /// [`FrameRateError::OutOfRange`] when `fps` is not finite or not from [`FrameRate::MIN`]
    /// to [`FrameRate::MAX`].
    pub fn new(fps: f64) -> Result<FrameRate, FrameRateError> {
        if fps.is_finite() && (Self::MIN..=Self::MAX).contains(&fps) {
            Ok(FrameRate(fps))
        } else {
            Err(FrameRateError::OutOfRange(fps))
        }
    }

    /// The rate, frames a second.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl TryFrom<f64> for FrameRate {
    type Error = FrameRateError;

    fn try_from(fps: f64) -> Result<FrameRate, FrameRateError> {
        FrameRate::new(fps)
    }
}

impl From<FrameRate> for f64 {
    fn from(fps: FrameRate) -> f64 {
        fps.0
    }
}

impl FromStr for FrameRate {
    type Err = FrameRateError;

    /// A decimal number (`25`, `29.97`, `1e2`) in range.
    fn from_str(text: &str) -> Result<FrameRate, FrameRateError> {
        let fps: f64 = text
            .trim()
            .parse()
            .map_err(|_| FrameRateError::NotANumber(text.escape_debug().to_string()))?;
        FrameRate::new(fps)
    }
}

impl fmt::Display for FrameRate {
    /// The number as Rust prints an `f64` (`25`, `29.97`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// Why a number is not a [`FrameRate`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameRateError {
    /// The text is no number.
    #[error(
        "`{0}` is not a number (a frame rate is a number from {min} to {max} frames a second)",
        min = FrameRate::MIN,
        max = FrameRate::MAX
    )]
    NotANumber(String),
    /// The number is not finite or out of range.
    #[error(
        "the frame rate {shown} is not from {min} to {max} frames a second",
        shown = Shown(*.0),
        min = FrameRate::MIN,
        max = FrameRate::MAX
    )]
    OutOfRange(f64),
}

/// A number as Rust prints it, but with an exponent when it is very small or large (`1e-300`
/// rather than 300 zeros).
struct Shown(f64);

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a.is_finite() && a != 0.0 && !(1e-9..1e15).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bounds_are_in_and_the_rest_is_out() {
        for ok in [0.001, 1.0, 25.0, 29.97, 1000.0] {
            assert_eq!(FrameRate::new(ok).map(FrameRate::get), Ok(ok));
        }
        for bad in [
            0.0,
            -25.0,
            0.000_999,
            1000.001,
            1e-300,
            f64::NAN,
            f64::INFINITY,
        ] {
            assert!(
                matches!(FrameRate::new(bad), Err(FrameRateError::OutOfRange(_))),
                "{bad}"
            );
        }
    }

    #[test]
    fn text_is_parsed_and_printed_back() {
        for (text, fps) in [
            ("25", 25.0),
            ("29.97", 29.97),
            (" 50 ", 50.0),
            ("1e2", 100.0),
        ] {
            assert_eq!(text.parse::<FrameRate>().map(FrameRate::get), Ok(fps));
        }
        assert_eq!(
            FrameRate::new(29.97).map(|f| f.to_string()),
            Ok("29.97".into())
        );
        assert!(matches!(
            "fast".parse::<FrameRate>(),
            Err(FrameRateError::NotANumber(t)) if t == "fast"
        ));
        assert!(matches!(
            "1e-300".parse::<FrameRate>(),
            Err(FrameRateError::OutOfRange(_))
        ));
        let said = |t: &str| t.parse::<FrameRate>().map_err(|e| e.to_string());
        assert_eq!(
            said("0"),
            Err("the frame rate 0 is not from 0.001 to 1000 frames a second".into())
        );
        assert_eq!(
            said("1e-300"),
            Err("the frame rate 1e-300 is not from 0.001 to 1000 frames a second".into())
        );
        assert_eq!(
            said("0.000004"),
            Err("the frame rate 0.000004 is not from 0.001 to 1000 frames a second".into())
        );
    }
}
