//! Chinese visual speech after Wu, Zhang, Cai and Meng, "Real-time Synthesis of Chinese
//! Visual Speech and Facial Expressions using MPEG-4 FAP Features in a Three-dimensional
//! Avatar" (Interspeech 2006): annotated text in, a FAP stream out.
//!
//! - [`ssml`]: plain text or SSML with the paper's `<expression>` extension, read into a
//!   [`ssml::Script`] of syllables and pauses ([`markup`] tokenizes, [`reading`] turns hanzi
//!   and numbers into pinyin, [`text_encoding`] decodes bytes).
//! - [`viseme`]: the paper's 20 visemes (Table 1).
//! - [`pinyin`]: tone-numbered pinyin syllables, parsed into initial, final and tone, and
//!   decomposed into viseme segments.
//! - [`timing`]: syllable timing files (Crystal TTVS, TSV) and the viseme events they place;
//!   [`tts_timing`]: the timings TTS services give (ElevenLabs, Azure, edge-tts, SRT, WebVTT);
//!   [`duration`]: the duration model when there is no timing.
//! - [`dominance`]: the dominance function of the paper's Eq. 2 with the magnitude and
//!   plateau extensions; [`blend`]: the blend of Eq. 3 and the rule that adds its layers.
//! - [`model`]: targets and rates of the 28 segment kinds (the default is embedded).
//! - [`mod@generate`]: the incremental generator, blinks, head motion, and the trace;
//!   [`batch`]: runs of its frames planned in order and computed apart, on any thread.
//! - [`feed`]: a generator fed a script, a timing file's syllables, or syllables where
//!   they sound in audio.
//! - [`live`]: text pushed as it arrives, frames out as they are final or in real time.
//! - [`pose`]: still poses (an expression held, a viseme at its peak, a blink), each the
//!   frame the generator would give, for checking a face at every combination.
//!
//! ```
//! use fap_blend::{generate, model::Model, ssml};
//! let script = ssml::parse("<expression type=\"joy\">你好</expression>", Default::default())?;
//! let out = generate::generate(&script, Model::builtin(), Default::default())?;
//! assert!(out.stream.frames.len() > 10);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod batch;
pub mod blend;
pub mod cues;
pub mod dominance;
pub mod duration;
pub mod emotion;
pub mod error;
pub mod feed;
pub mod generate;
pub mod live;
pub mod markup;
pub mod model;
pub mod pinyin;
pub mod pose;
pub mod reading;
pub mod ssml;
pub mod text_encoding;
pub mod timing;
pub mod tts_timing;
pub mod viseme;

pub use batch::FrameBatch;
pub use blend::BlendMode;
pub use error::{TextError, TextWarning};
pub use generate::{GenOptions, Generated, Generator, Trace, generate};
