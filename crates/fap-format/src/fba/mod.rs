//! The binary MPEG-4 FBA stream for FAPs (ISO/IEC 14496-2's face and body animation object),
//! in its frame-based predictive mode with adaptive arithmetic coding: [`encode`] frames into
//! `.fba` bytes, and [`Decoder`] reads them back from any `Read`, one frame at a time.
//!
//! The syntax is reconstructed from the one public implementation of the mode (see
//! `../shared/docs/mpeg4-tables.md` §6); `docs/formats.md` lists every choice made where that
//! reconstruction is unsure. The DCT (segment) mode has no public description: the decoder
//! reports it as unsupported, as it does body animation parameters.
//!
//! Values are quantised with the step `QP · fap_quant` of each FAP; values on that grid come
//! back exactly, others within half a step.

mod arith;
mod bits;
mod decode;
mod encode;
mod error;
mod interpolate;
mod syntax;

pub use decode::Decoder;
pub use encode::{EncodeOptions, Encoded, Encoder, MAX_GROUP_FRAMES, Summary, encode};
pub use error::{DecodeError, EncodeError, Problem, WriteError};
pub use syntax::{MAGIC, step};

use crate::fap::{Header, Stream};

/// True if `bytes` start with the FBA object start code.
pub fn looks_like_fba(bytes: &[u8]) -> bool {
    bytes.starts_with(&MAGIC)
}

/// Decodes a whole stream into memory, naming it `name`. At most `max_frames` frames are
/// kept.
///
/// # Errors
/// As [`Decoder::next_frame`]; more than `max_frames` frames is [`Problem::TooManySkipped`].
pub fn decode_all(
    reader: impl std::io::Read,
    name: &str,
    max_frames: usize,
) -> Result<Stream, DecodeError> {
    let mut d = Decoder::new(reader)?;
    let mut frames = Vec::new();
    while let Some(f) = d.next_frame()? {
        if frames.len() >= max_frames {
            return Err(DecodeError::at(
                d.position(),
                Problem::TooManySkipped(frames.len() as u64),
            ));
        }
        frames.push(f);
    }
    let fps = d.fps().unwrap_or(25.0);
    Ok(Stream {
        header: Header::new(name, fps, frames.len() as u64),
        frames,
        trailing_comments: Vec::new(),
    })
}
