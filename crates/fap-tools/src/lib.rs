//! Shared glue of the fap command-line programs: exit codes, input and output handling,
//! and diagnostic printing. The domain logic lives in the libraries.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod align;
pub mod batch;
pub mod cli;
pub mod convert;
pub mod diag;
pub mod encode;
pub mod exit;
pub mod frame_pipeline;
pub mod frames;
pub mod input;
pub mod live_generation;
pub mod live_input;
pub mod manual;
pub mod ordered_parallel;
pub mod output;
pub mod plot;
pub mod plot_alignment;
pub mod program;
pub mod rig_in;
pub mod rig_out;
pub mod serve;
pub mod signals;
pub mod speech;
pub(crate) mod text;
pub mod validate;
pub mod view;
#[cfg(feature = "window")]
pub mod window;
