//! Reading rig recordings as FAP streams: Live Link Face CSV (an iPhone face capture) and
//! `arkit-json`, a frame at a time, through [`fap_format::rig::ArkitMap::to_fap`].

use std::io::BufRead;

use fap_format::fap::{self, Frame, Header};
use fap_format::rig::ArkitMap;
use fap_format::rig::json::read_arkit_json;
use fap_format::rig::live_link::{LiveLinkError, LiveLinkReader, TIMECODE_FPS};

/// The header name of a stream read from Live Link Face CSV.
pub const LIVE_LINK_NAME: &str = "live-link-face";

/// The header name of a stream read from `arkit-json`.
pub const ARKIT_JSON_NAME: &str = "arkit-json";

/// The longest step between two rows' timecodes that is held (the earlier row repeated on
/// every frame between), seconds; a longer jump is an error.
pub const MAX_TIMECODE_JUMP_S: f64 = 60.0;

/// What reading a recording found besides its frames.
#[derive(Clone, Debug)]
pub struct RigInput {
    /// The stream's header (its frame count is the frames given).
    pub header: Header,
    /// Notes for standard error: clamped values, missing columns, held gaps.
    pub notes: Vec<String>,
}

/// Reads Live Link Face CSV: frame n is at n / 60 s after the first row (the nearest
/// frame to each row's timecode); frames between two rows hold the earlier row; a row that
/// falls on the same frame as the one before is skipped. `each` gets every frame and
/// returns whether to go on.
///
/// # Errors
/// The CSV is malformed (`line:column: …`, see [`LiveLinkReader`]), the timecode jumps by
/// more than [`MAX_TIMECODE_JUMP_S`], reading fails ([`fap::Error::Io`]), or `each` failed.
pub fn read_live_link<R: BufRead>(
    input: R,
    each: &mut dyn FnMut(Frame) -> anyhow::Result<bool>,
) -> anyhow::Result<RigInput> {
    let io = |e: LiveLinkError| match e {
        LiveLinkError::Io(io) => anyhow::Error::new(fap::Error::Io(io)),
        other => anyhow::Error::new(other),
    };
    let mut reader = LiveLinkReader::new(input).map_err(io)?;
    let map = ArkitMap::standard();
    let mut next: u64 = 0;
    let mut held = 0u64;
    let mut skipped = 0u64;
    let mut last: Option<Frame> = None;
    'rows: while let Some(row) = reader.next_row().map_err(io)? {
        let number = (row.t * TIMECODE_FPS).round() as u64;
        if number < next {
            skipped += 1;
            continue;
        }
        if row.t - (next as f64 / TIMECODE_FPS) > MAX_TIMECODE_JUMP_S && last.is_some() {
            anyhow::bail!(
                "{}:1: the timecode jumps {:.1} s ahead; at most {MAX_TIMECODE_JUMP_S} s between two rows is held",
                row.line,
                row.t - next as f64 / TIMECODE_FPS
            );
        }
        let to_u32 = |n: u64| {
            u32::try_from(n)
                .map_err(|_| anyhow::anyhow!("{}:1: the recording is too long", row.line))
        };
        if let Some(prev) = &last {
            while next < number {
                let mut f = prev.clone();
                f.number = to_u32(next)?;
                held += 1;
                next += 1;
                if !each(f)? {
                    break 'rows;
                }
            }
        }
        let frame = map.to_fap(&row.frame, to_u32(number)?);
        next = number + 1;
        last = Some(frame.clone());
        if !each(frame)? {
            break;
        }
    }
    let mut notes = Vec::new();
    if !reader.missing().is_empty() {
        notes.push(format!(
            "the CSV has no column for {} (read as 0)",
            reader.missing().join(", ")
        ));
    }
    if reader.clamped() > 0 {
        notes.push(format!(
            "{} values outside [0, 1] (rotations [-1, 1]) were clamped",
            reader.clamped()
        ));
    }
    if held > 0 {
        notes.push(format!(
            "{held} frames between rows more than 1/60 s apart hold the row before"
        ));
    }
    if skipped > 0 {
        notes.push(format!(
            "{skipped} rows fell on the frame of the row before and were skipped"
        ));
    }
    Ok(RigInput {
        header: Header::new(LIVE_LINK_NAME, TIMECODE_FPS, next),
        notes,
    })
}

/// Reads `arkit-json` (see [`fap_format::rig::json`]), a frame at a time.
///
/// # Errors
/// The document is malformed (`line:column: …`), or `each` failed.
pub fn read_arkit<R: std::io::Read>(
    input: R,
    each: &mut dyn FnMut(Frame) -> anyhow::Result<bool>,
) -> anyhow::Result<RigInput> {
    let map = ArkitMap::standard();
    let mut failed: Option<anyhow::Error> = None;
    let mut count = 0u64;
    let fps = read_arkit_json(input, &mut |number, rig| {
        count += 1;
        match each(map.to_fap(&rig, number)) {
            Ok(go_on) => go_on,
            Err(e) => {
                failed = Some(e);
                false
            }
        }
    })?;
    if let Some(e) = failed {
        return Err(e);
    }
    Ok(RigInput {
        header: Header::new(ARKIT_JSON_NAME, fps.get(), count),
        notes: Vec::new(),
    })
}

/// Reads a whole recording into a stream (for inputs that are not read frame by frame).
///
/// # Errors
/// As [`read_live_link`] and [`read_arkit`].
pub fn read_stream(bytes: &[u8]) -> anyhow::Result<(fap::Stream, Vec<String>)> {
    let mut frames = Vec::new();
    let mut push = |f: Frame| {
        frames.push(f);
        Ok(true)
    };
    let input = if fap_format::StreamFormat::from_bytes(bytes)
        == Some(fap_format::StreamFormat::ArkitCsv)
    {
        read_live_link(bytes, &mut push)?
    } else {
        read_arkit(bytes, &mut push)?
    };
    let mut header = input.header;
    header.declared_frames = frames.len() as u64;
    Ok((
        fap::Stream {
            header,
            frames,
            trailing_comments: Vec::new(),
        },
        input.notes,
    ))
}
