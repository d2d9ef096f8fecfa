//! Chinese visual speech after Wu, Zhang, Cai and Meng, "Real-time Synthesis of Chinese
//! Visual Speech and Facial Expressions using MPEG-4 FAP Features in a Three-dimensional
//! Avatar" (Interspeech 2006).
//!
//! - [`viseme`]: the paper's 20 visemes (Table 1).
//! - [`pinyin`]: tone-numbered pinyin syllables, parsed into initial, final and tone, and
//!   decomposed into viseme segments.
//! - [`timing`]: syllable timing files (Crystal TTVS, TSV) and the viseme events they place.
//! - [`dominance`]: the dominance function of the paper's Eq. 2 with the magnitude and
//!   plateau extensions, and the blend of Eq. 3.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod dominance;
pub mod pinyin;
pub mod timing;
pub mod viseme;
