//! Errors of the binary FBA codec.

/// What is wrong at a bit offset of an `.fba` stream.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    /// The stream does not start with `fba_object_start_code` 0x000001BA.
    #[error("not an FBA stream: it does not start with the start code 0x000001BA")]
    NotFba,
    /// The input ends inside a field.
    #[error("the stream ends inside a field (truncated)")]
    Truncated,
    /// 23 zero bits in a row inside a plane: the stuffing bit is missing.
    #[error(
        "23 zero bits in a row inside a plane: a start-code emulation-prevention bit is missing"
    )]
    Emulation,
    /// A start code that has no place here.
    #[error("unexpected start code 0x000001{0:02X}")]
    UnexpectedStartCode(u8),
    /// The stream ends without `0x000001B1`.
    #[error("the stream ends without its end code 0x000001B1 (truncated?)")]
    NoEndCode,
    /// Body animation parameters, which this decoder does not read.
    #[error("the plane carries body animation parameters (BAPs), which are not supported")]
    Baps,
    /// A plane with neither FAPs nor BAPs.
    #[error("the plane's fba_object_mask is 0: it carries nothing")]
    EmptyPlane,
    /// The DCT (segment) coding mode, which has no public description.
    #[error(
        "the plane uses the DCT (segment) coding mode, which has no public description and is not supported"
    )]
    Dct,
    /// A predicted plane before any intra plane.
    #[error("a predicted (P) plane comes before any intra plane")]
    PBeforeIntra,
    /// `fap_quant` is 0 (unquantised coding is not defined by the syntax we have).
    #[error("fap_quant is 0; it must be 1 to 31")]
    QuantZero,
    /// A marker bit that is 0.
    #[error("a marker bit is 0 (it must be 1)")]
    Marker,
    /// The first intra plane gives no frame rate.
    #[error("the first intra plane gives no frame rate")]
    NoFrameRate,
    /// A frame rate of 0.
    #[error("the frame rate is 0")]
    ZeroFrameRate,
    /// More skipped frames than a stream may hold.
    #[error("skip_frames skips past frame {0}, more than a stream may hold")]
    TooManySkipped(u64),
    /// An arithmetic-coded value that does not decode (corrupt data).
    #[error("an arithmetic-coded value does not decode (corrupt data)")]
    Corrupt,
    /// A decoded value outside what its field holds.
    #[error("FAP {fap}: the decoded value {value} is outside {min}..={max}")]
    Range {
        /// The FAP.
        fap: u8,
        /// The value.
        value: i64,
        /// The smallest allowed.
        min: i64,
        /// The largest allowed.
        max: i64,
    },
    /// A range's minimum above its maximum.
    #[error("FAP {0}: the new range's minimum is above its maximum")]
    EmptyRange(u8),
}

impl Problem {
    /// A stable identifier, for scripts (as `fap-validate --format json` prints).
    pub fn code(&self) -> &'static str {
        match self {
            Problem::NotFba => "fba-not-fba",
            Problem::Truncated => "fba-truncated",
            Problem::Emulation => "fba-emulation",
            Problem::UnexpectedStartCode(_) => "fba-start-code",
            Problem::NoEndCode => "fba-no-end-code",
            Problem::Baps => "fba-baps",
            Problem::EmptyPlane => "fba-empty-plane",
            Problem::Dct => "fba-dct",
            Problem::PBeforeIntra => "fba-p-before-intra",
            Problem::QuantZero => "fba-quant-zero",
            Problem::Marker => "fba-marker",
            Problem::NoFrameRate => "fba-no-frame-rate",
            Problem::ZeroFrameRate => "fba-zero-frame-rate",
            Problem::TooManySkipped(_) => "fba-skip",
            Problem::Corrupt => "fba-corrupt",
            Problem::Range { .. } => "fba-range",
            Problem::EmptyRange(_) => "fba-empty-range",
        }
    }
}

/// Why an `.fba` stream could not be decoded.
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// The content is wrong at bit `bit` (from the start of the stream).
    #[error("bit {bit} (byte {}): {problem}", bit / 8)]
    Invalid {
        /// The bit offset.
        bit: u64,
        /// What is wrong.
        problem: Problem,
    },
    /// The input could not be read.
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
}

impl DecodeError {
    /// An invalid-content error at `bit`.
    pub fn at(bit: u64, problem: Problem) -> DecodeError {
        DecodeError::Invalid { bit, problem }
    }
}

/// Why frames could not be encoded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EncodeError {
    /// `fap_quant` outside 1..=31.
    #[error("fap_quant {0} is not 1 to 31")]
    Quant(u32),
    /// A frame rate the stream cannot carry.
    #[error("the frame rate {0} is not one an FBA stream can carry (above 0, below 256)")]
    FrameRate(f64),
    /// Frames must be numbered in increasing order.
    #[error(
        "frame {number} (the {index}th) is not after the frame before it; frames must be in increasing order"
    )]
    Order {
        /// The frame's position in the input.
        index: usize,
        /// Its number.
        number: u32,
    },
    /// FAP 1 or 2 as one number (the older dialects), which the binary stream has no field for.
    #[error(
        "frame {0}: FAP {1} is one number (an older dialect's form); the binary stream codes only Xface 1.0's compound fields (drop it with --drop-high-level)"
    )]
    SingleHighLevel(u32, u8),
    /// A compound FAP 1/2 field beyond its range.
    #[error("frame {frame}: FAP {fap} field {field} is {value}, beyond its maximum {max}")]
    HighLevelField {
        /// The frame number.
        frame: u32,
        /// 1 or 2.
        fap: u8,
        /// The field's name.
        field: &'static str,
        /// Its value.
        value: u8,
        /// Its maximum.
        max: u8,
    },
    /// A value that is not a finite number.
    #[error("frame {frame}: FAP {fap} is {value}, not a finite number")]
    NotFinite {
        /// The frame number.
        frame: u32,
        /// The FAP.
        fap: u8,
        /// The value.
        value: f32,
    },
    /// A value beyond the largest range the stream can declare.
    #[error(
        "frame {frame}: FAP {fap} is {value}, beyond ±{limit} (the largest range an FBA stream declares at this fap_quant)"
    )]
    OutOfRange {
        /// The frame number.
        frame: u32,
        /// The FAP.
        fap: u8,
        /// The value.
        value: f32,
        /// The largest magnitude that can be coded, in FAPU.
        limit: f64,
    },
}

/// Why [`super::Encoder`] could not write a frame: the frames (see [`EncodeError`]), or
/// the writer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// The frames cannot be encoded.
    #[error(transparent)]
    Encode(#[from] EncodeError),
    /// Writing failed.
    #[error("cannot write: {0}")]
    Io(#[from] std::io::Error),
}
