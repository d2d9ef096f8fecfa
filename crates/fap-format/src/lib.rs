//! MPEG-4 facial animation: the standard's tables, the Xface-compatible `.fap` text format,
//! and Xface's `.fdp` face-definition XML.
//!
//! - [`tables`]: the 68 FAPs ([`FapId`], [`tables::faps::FapInfo`]), the 84 feature points,
//!   FAPU ([`Fapu`]), the 14 visemes, the 6 expressions, groups and symmetric pairs.
//! - [`fap`]: the `.fap` stream model ([`fap::Header`], [`fap::Frame`], [`fap::Stream`]), a
//!   streaming [`fap::Reader`] for the Xface, old Xface/Crystal, Greta and VREng dialects, a
//!   [`fap::Writer`], JSON and CSV export, and the Xface post-processing steps as explicit
//!   functions ([`fap::scale`], [`fap::fill`], [`fap::resample`]).
//! - [`fdp`]: `.fdp` documents ([`fdp::Document`]): lossless reading and value editing,
//!   a canonical writer, and validation.
//! - [`StreamFormat`]: every stream form, told from a file's name or first bytes, and
//!   [`FrameSink`] (feature `serde`), which writes any of them a frame at a time.
//! - [`FrameRate`]: the frame rates the programs take, play and encode (0.001 to 1000 a
//!   second), one validated type.
//! - [`Diagnostic`]: findings with severity, position ([`Pos`]) and a stable code, shared by
//!   both formats.
//!
//! ```
//! use fap_format::fap;
//!
//! let text = "2.1 demo 25 1\n\
//!             0 0 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 \
//!             0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n\
//!             0 120\n";
//! let stream = fap::read(text.as_bytes())?;
//! let open_jaw = fap_format::FapId::from_name("open_jaw").expect("a standard name");
//! assert_eq!(stream.frames[0].get(open_jaw), Some(120.0));
//!
//! let mut out = Vec::new();
//! fap::write(&mut out, &stream, &fap::WriteOptions::default())?;
//! assert_eq!(fap::read(&out[..])?, stream);
//! # Ok::<(), fap::Error>(())
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

// How the writers print numbers as Xface's C++ writers do; public only for the tests that
// build expected documents with it.
#[doc(hidden)]
pub mod cfloat;
pub mod diagnostic;
pub mod fap;
pub mod fba;
pub mod fdp;
pub mod frame_rate;
#[cfg(feature = "serde")]
pub mod frame_sink;
pub mod pos;
pub mod rig;
pub mod stream_format;
pub mod tables;

pub use diagnostic::{Diagnostic, Severity};
pub use frame_rate::{FrameRate, FrameRateError};
#[cfg(feature = "serde")]
pub use frame_sink::{FrameSink, SinkError};
pub use pos::Pos;
pub use stream_format::StreamFormat;
pub use tables::faps::FapId;
pub use tables::fapu::{Fapu, FapuKind};
pub use tables::feature_points::FeaturePointId;
