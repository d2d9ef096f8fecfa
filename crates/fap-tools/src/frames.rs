//! Reading a stream file a frame at a time, in constant memory, whatever its text form
//! (`.fap` in any dialect, the JSON export, or the binary `.fba`): what `fap-convert` and
//! `fap-view` use for files, so that a stream of any length converts, or shows one of its
//! frames, without being held whole. Standard input and `.fdp` inputs are read whole
//! instead.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use fap_format::StreamFormat;
use fap_format::fap::{self, Dialect, Frame, Header, ReadOptions};

use crate::convert::{FbaInputError, MAX_FBA_FRAMES};

/// How much of a file is looked at to tell its form.
const PEEK_BYTES: u64 = 64 * 1024;

/// The form of the file at `path` if it can be read frame by frame: a regular file of
/// `.fap` text, JSON, `.fba` or a rig recording ([`StreamFormat::ArkitCsv`],
/// [`StreamFormat::ArkitJson`]). `None` for `-`, a FIFO or device, a file that cannot be
/// opened (the whole-input path reports that), and `.fdp`. A name ending in `.fba` is
/// `.fba` whatever it holds; a live stream's lines are read as what they look like to the
/// whole-stream readers (JSON lines as JSON, `xface-frames` as `.fap` text).
pub fn frame_by_frame_form(path: &Path) -> Option<StreamFormat> {
    if path.as_os_str() == "-" {
        return None;
    }
    let file = File::open(path).ok()?;
    if !file.metadata().ok()?.is_file() {
        return None;
    }
    let mut head = Vec::new();
    file.take(PEEK_BYTES).read_to_end(&mut head).ok()?;
    Some(match crate::convert::input_format(path, &head)? {
        StreamFormat::JsonLines => StreamFormat::Json,
        f @ (StreamFormat::Fba
        | StreamFormat::ArkitCsv
        | StreamFormat::ArkitJson
        | StreamFormat::Json) => f,
        _ => StreamFormat::Fap,
    })
}

/// The header and trailing comments of a stream read frame by frame.
#[derive(Clone, Debug)]
pub struct Outline {
    /// The header.
    pub header: Header,
    /// The `#` lines after the last frame.
    pub trailing_comments: Vec<String>,
    /// Notes on how the input was read (rig recordings: clamped values, held gaps).
    pub notes: Vec<String>,
}

/// Reads `path` in `form` (one [`frame_by_frame_form`] gives; any other form is read as
/// `.fap` text), giving `each` every frame in order until it returns `Ok(false)` (stop) or
/// an error (returned).
///
/// # Errors
/// The file cannot be read or is not a valid stream (a [`fap::Error`],
/// [`fap::json::JsonError`] or [`FbaInputError`], as the whole-input reader gives them;
/// an `.fba` of more than [`MAX_FBA_FRAMES`] frames too), or `each` failed.
pub fn for_each_frame(
    path: &Path,
    form: StreamFormat,
    dialect: Option<Dialect>,
    each: &mut dyn FnMut(Frame) -> anyhow::Result<bool>,
) -> anyhow::Result<Outline> {
    let file = File::open(path).map_err(fap::Error::Io)?;
    crate::output::protect_input(path);
    let input = BufReader::with_capacity(256 * 1024, file);
    match form {
        StreamFormat::Fba => {
            let fba = |e| anyhow::Error::new(FbaInputError(e));
            let mut decoder = fap_format::fba::Decoder::new(input).map_err(fba)?;
            let mut count = 0usize;
            while let Some(f) = decoder.next_frame().map_err(fba)? {
                if count >= MAX_FBA_FRAMES {
                    return Err(fba(fap_format::fba::DecodeError::at(
                        decoder.position(),
                        fap_format::fba::Problem::TooManySkipped(count as u64),
                    )));
                }
                count += 1;
                if !each(f)? {
                    break;
                }
            }
            // As the whole-input reader names and times it.
            let fps = decoder.fps().unwrap_or(25.0);
            Ok(Outline {
                header: Header::new("fba", fps, count as u64),
                trailing_comments: Vec::new(),
                notes: Vec::new(),
            })
        }
        StreamFormat::Json => {
            let mut failed: Option<anyhow::Error> = None;
            let outline = fap::json::for_each_frame(input, &mut |f| match each(f) {
                Ok(go_on) => go_on,
                Err(e) => {
                    failed = Some(e);
                    false
                }
            })?;
            if let Some(e) = failed {
                return Err(e);
            }
            let header = outline.header.ok_or_else(|| {
                anyhow::anyhow!("1:1: the JSON stream has no header before its frames")
            })?;
            Ok(Outline {
                header,
                trailing_comments: outline.trailing_comments,
                notes: Vec::new(),
            })
        }
        StreamFormat::ArkitCsv | StreamFormat::ArkitJson => {
            let read = if form == StreamFormat::ArkitCsv {
                crate::rig_in::read_live_link(input, each)?
            } else {
                crate::rig_in::read_arkit(input, each)?
            };
            Ok(Outline {
                header: read.header,
                trailing_comments: Vec::new(),
                notes: read.notes,
            })
        }
        _ => {
            let mut reader =
                fap::Reader::with_options(input, ReadOptions::default().dialect(dialect))?;
            let mut frame = Frame::new(0);
            while reader.read_frame_into(&mut frame)? {
                if !each(std::mem::take(&mut frame))? {
                    break;
                }
            }
            Ok(Outline {
                header: reader.header().clone(),
                trailing_comments: reader.trailing_comments().to_vec(),
                notes: Vec::new(),
            })
        }
    }
}
