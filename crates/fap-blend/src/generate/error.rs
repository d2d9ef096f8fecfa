//! What the generator refuses.

use super::MAX_DURATION_S;

/// Input the generator cannot take.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenError {
    /// The frame rate is not a [`fap_format::FrameRate`].
    #[error(transparent)]
    Fps(#[from] fap_format::FrameRateError),
    /// A timed syllable starts before the previous one ended, or ends before it starts.
    #[error(
        "the syllable `{syllable}` at {start_s} s to {end_s} s overlaps what came before (which ends at {cursor_s} s) or ends before it starts"
    )]
    Order {
        /// The syllable.
        syllable: String,
        /// Its start.
        start_s: f64,
        /// Its end.
        end_s: f64,
        /// Where the previous input ended.
        cursor_s: f64,
    },
    /// A mark's own time ([`Generator::push_mark`](super::Generator::push_mark)) is not a time
    /// in a stream: not finite, negative, or past [`MAX_DURATION_S`](super::MAX_DURATION_S).
    #[error("the mark `{name}` at {t_s} s is not a time from 0 to {MAX_DURATION_S} s")]
    MarkTime {
        /// The mark's name.
        name: String,
        /// Its time, seconds.
        t_s: f64,
    },
    /// The stream would be longer than [`MAX_DURATION_S`](super::MAX_DURATION_S).
    #[error("the stream would last more than {MAX_DURATION_S} s")]
    TooLong,
    /// Input arrived after [`Generator::end_input`](super::Generator::end_input).
    #[error("the input was already ended")]
    Ended,
}
