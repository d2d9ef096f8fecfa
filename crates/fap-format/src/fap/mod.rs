//! The `.fap` text format: model, dialects, streaming reader, writer, exports and the
//! explicit post-processing steps.
//!
//! See `docs/formats.md` for the dialects and how each old reader treats them.

mod dialect;
mod error;
mod frame;
mod frame_lines;
mod frame_set;
mod header;
mod limits;
mod lines;
mod number;
mod reader;
mod stream;
mod write_options;
mod writer;

pub mod csv;
pub mod edit;
pub mod fill;
#[cfg(feature = "serde")]
pub mod json;
#[cfg(feature = "serde")]
pub mod live;
pub mod resample;
pub mod scale;

pub use dialect::{Dialect, ParseDialectError};
pub use error::{
    Diagnostic, Error, FormatError, HighLevelField, LimitError, Severity, UsageError, Warning,
};
pub use frame::{ExpressionFields, Fap1, Fap2, FapMask, Frame, HighLevelFap, VisemeFields};
pub use frame_lines::FrameLines;
pub use header::Header;
pub use limits::Limits;
pub use number::round_half_away;
pub use reader::{Loaded, ReadMode, ReadOptions, Reader, read, read_with};
pub use stream::Stream;
pub use write_options::{LineEnding, ValueFormat, WriteOptions};
pub use writer::{Writer, write};
