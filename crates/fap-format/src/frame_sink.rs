//! Writing a stream in any [`StreamFormat`] a frame at a time, so that a stream never has
//! to be held whole in memory: [`FrameSink`], and its error, [`SinkError`].
//!
//! ```
//! use fap_format::fap::{Frame, Header, WriteOptions};
//! use fap_format::{FapId, FrameSink, StreamFormat};
//!
//! let header = Header::new("demo", 25.0, 1);
//! let mut sink = FrameSink::new(StreamFormat::Csv, Vec::new(), &header, WriteOptions::default())?;
//! let mut frame = Frame::new(0);
//! frame.set(FapId::OPEN_JAW, 120.0).expect("a low-level FAP");
//! sink.write_frame(&frame)?;
//! let csv = String::from_utf8(sink.finish(&[])?).expect("UTF-8");
//! assert!(csv.starts_with("frame,"));
//! # Ok::<(), fap_format::SinkError>(())
//! ```

use std::io::{self, Write};

use crate::fap::{self, FrameLines, Header, WriteOptions};
use crate::rig::RigWriter;
use crate::{FrameRate, FrameRateError, StreamFormat, fba};

/// A [`FrameSink`] could not start, take a frame or end.
///
/// The variants say which writer failed; each displays as that writer's own error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SinkError {
    /// The `.fap` writer failed (the frame does not fit the dialect, or writing failed).
    #[error(transparent)]
    Fap(#[from] fap::Error),
    /// The `.fba` encoder failed (the options or the rate cannot be coded, or writing
    /// failed).
    #[error(transparent)]
    Fba(#[from] fba::WriteError),
    /// Writing failed (the JSON, CSV and rig forms).
    #[error(transparent)]
    Io(#[from] io::Error),
    /// A rig form was asked for a stream whose rate is not a [`FrameRate`]: the rig forms
    /// time each frame by it.
    #[error("{0} (a rig form's times need one)")]
    RigRate(FrameRateError),
    /// The caller misused the sink: a live form asked for, or formatted `.fap` lines given to
    /// another form.
    #[error("{0}")]
    Usage(&'static str),
}

impl SinkError {
    /// The error of the output below, if writing it failed (not a stream the form cannot
    /// hold, nor a misuse).
    pub fn io_error(&self) -> Option<&io::Error> {
        match self {
            SinkError::Fap(fap::Error::Io(e)) | SinkError::Fba(fba::WriteError::Io(e)) => Some(e),
            SinkError::Io(e) => Some(e),
            SinkError::Fap(_) | SinkError::Fba(_) | SinkError::RigRate(_) | SinkError::Usage(_) => {
                None
            }
        }
    }

    /// True if the output could not be written ([`SinkError::io_error`]).
    pub fn is_io(&self) -> bool {
        self.io_error().is_some()
    }
}

/// Writes frames one at a time in any [`StreamFormat`]: start it with [`FrameSink::new`]
/// (or [`FrameSink::fba`] for `.fba` with its options), give it frames with
/// [`FrameSink::write_frame`], and end it with [`FrameSink::finish`], the only place where
/// the last errors are sure to surface.
pub enum FrameSink<W: Write> {
    /// `.fap` text; `bool`: write the trailing comments ([`WriteOptions::comments`]).
    Fap(fap::Writer<W>, bool),
    /// The JSON export.
    Json(fap::json::JsonWriter<W>),
    /// The CSV export.
    Csv(fap::csv::CsvWriter<W>),
    /// The binary `.fba` stream, a group of pictures held at a time.
    Fba(Box<fba::Encoder<W>>),
    /// A rig form.
    Rig(RigWriter<W>),
}

impl<W: Write> FrameSink<W> {
    /// Starts writing a stream with `header` in `format`. `opts` apply to `.fap` text (its
    /// dialect and layout). `.fba` is encoded with [`fba::EncodeOptions::default`] (use
    /// [`FrameSink::fba`] to choose). The rig forms read each frame's mouth as it is until
    /// [`RigWriter::set_expressions`] gives them an expression layer.
    ///
    /// # Errors
    /// The header cannot be written ([`SinkError::Fap`], [`SinkError::Io`],
    /// [`SinkError::Fba`]), a rig form is asked for a stream whose rate is not a
    /// [`FrameRate`] ([`SinkError::RigRate`]), or `format` is a live form, which has no
    /// header and is written by [`fap::live`]'s writers ([`SinkError::Usage`]).
    pub fn new(
        format: StreamFormat,
        out: W,
        header: &Header,
        opts: WriteOptions,
    ) -> Result<FrameSink<W>, SinkError> {
        Ok(match format {
            StreamFormat::Fap => {
                FrameSink::Fap(fap::Writer::new(out, header, opts)?, opts.comments)
            }
            StreamFormat::Json => FrameSink::Json(fap::json::JsonWriter::new(out, header)?),
            StreamFormat::Csv => FrameSink::Csv(fap::csv::CsvWriter::new(out, header.fps)?),
            StreamFormat::Fba => {
                return FrameSink::fba(out, header.fps, &fba::EncodeOptions::default());
            }
            StreamFormat::ArkitCsv
            | StreamFormat::ArkitJson
            | StreamFormat::TalkingHeadJson
            | StreamFormat::RhubarbJson
            | StreamFormat::VrmJson => {
                let fps = FrameRate::new(header.fps).map_err(SinkError::RigRate)?;
                let writer = RigWriter::new(format, out, fps)?;
                FrameSink::Rig(writer.ok_or(SinkError::Usage("not a rig form"))?)
            }
            StreamFormat::JsonLines | StreamFormat::XfaceFrames => {
                return Err(SinkError::Usage(
                    "a live form has no header: fap::live's writers write it",
                ));
            }
        })
    }

    /// Starts an `.fba` stream at `fps` with `opts`.
    ///
    /// # Errors
    /// The options or the rate cannot be coded, or writing fails ([`SinkError::Fba`]).
    pub fn fba(out: W, fps: f64, opts: &fba::EncodeOptions) -> Result<FrameSink<W>, SinkError> {
        let encoder = fba::Encoder::new(out, fps, opts)?;
        Ok(FrameSink::Fba(Box::new(encoder)))
    }

    /// Writes one frame.
    ///
    /// # Errors
    /// The frame cannot be written in this form (FAP 1/2 in a dialect without them, say),
    /// or writing fails.
    pub fn write_frame(&mut self, frame: &fap::Frame) -> Result<(), SinkError> {
        match self {
            FrameSink::Fap(w, _) => w.write_frame(frame)?,
            FrameSink::Json(w) => w.write_frame(frame)?,
            FrameSink::Csv(w) => w.write_frame(frame)?,
            FrameSink::Fba(e) => e.write_frame(frame)?,
            FrameSink::Rig(w) => w.write_frame(frame)?,
        }
        Ok(())
    }

    /// For `.fap` text, a formatter of the lines this sink writes for each frame, to run on
    /// another thread (see [`FrameSink::write_lines`]); `None` for the other forms.
    pub fn frame_lines(&self) -> Option<FrameLines> {
        match self {
            FrameSink::Fap(w, _) => Some(w.frame_lines()),
            FrameSink::Json(_) | FrameSink::Csv(_) | FrameSink::Fba(_) | FrameSink::Rig(_) => None,
        }
    }

    /// Writes `.fap` lines made by [`FrameSink::frame_lines`]'s formatter, holding `frames`
    /// frames.
    ///
    /// # Errors
    /// The sink is not `.fap` text ([`SinkError::Usage`]), or writing fails.
    pub fn write_lines(&mut self, lines: &[u8], frames: u64) -> Result<(), SinkError> {
        match self {
            FrameSink::Fap(w, _) => w.write_lines(lines, frames)?,
            FrameSink::Json(_) | FrameSink::Csv(_) | FrameSink::Fba(_) | FrameSink::Rig(_) => {
                return Err(SinkError::Usage("only a .fap stream takes formatted lines"));
            }
        }
        Ok(())
    }

    /// Ends the stream (with `trailing_comments` where the form keeps them: `.fap` text
    /// written with [`WriteOptions::comments`], and JSON) and gives the output back.
    ///
    /// # Errors
    /// The frame count does not match the header (`.fap` text), or writing fails.
    pub fn finish(self, trailing_comments: &[String]) -> Result<W, SinkError> {
        Ok(match self {
            FrameSink::Fap(mut w, comments) => {
                if comments {
                    for c in trailing_comments {
                        w.comment(c)?;
                    }
                }
                w.finish()?
            }
            FrameSink::Json(w) => w.finish(trailing_comments)?,
            FrameSink::Csv(w) => w.finish()?,
            FrameSink::Fba(e) => (*e).finish()?.0,
            FrameSink::Rig(w) => w.finish()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FapId;
    use crate::fap::Frame;

    fn frame(n: u32) -> Frame {
        let mut f = Frame::new(n);
        f.set(FapId::OPEN_JAW, if n == 0 { 100.0 } else { 200.0 })
            .expect("a low-level FAP");
        f
    }

    /// Every form a sink writes reads back, where this crate reads it, as the frames given.
    #[test]
    fn each_form_writes_what_its_own_writer_writes() {
        let header = Header::new("demo", 25.0, 2);
        let frames = [frame(0), frame(1)];
        for format in [StreamFormat::Fap, StreamFormat::Json, StreamFormat::Csv] {
            let mut sink =
                FrameSink::new(format, Vec::new(), &header, WriteOptions::default()).unwrap();
            for f in &frames {
                sink.write_frame(f).unwrap();
            }
            let out = sink.finish(&[]).unwrap();
            let expected = match format {
                StreamFormat::Fap => {
                    let stream = fap::Stream {
                        header: header.clone(),
                        frames: frames.to_vec(),
                        trailing_comments: Vec::new(),
                    };
                    let mut v = Vec::new();
                    fap::write(&mut v, &stream, &WriteOptions::default()).unwrap();
                    v
                }
                StreamFormat::Json => {
                    let mut w = fap::json::JsonWriter::new(Vec::new(), &header).unwrap();
                    frames.iter().for_each(|f| w.write_frame(f).unwrap());
                    w.finish(&[]).unwrap()
                }
                _ => {
                    let mut w = fap::csv::CsvWriter::new(Vec::new(), header.fps).unwrap();
                    frames.iter().for_each(|f| w.write_frame(f).unwrap());
                    w.finish().unwrap()
                }
            };
            assert_eq!(out, expected, "{format}");
        }
    }

    #[test]
    fn fba_reads_back_and_rig_forms_need_a_rate() {
        let header = Header::new("demo", 25.0, 2);
        let mut sink = FrameSink::new(
            StreamFormat::Fba,
            Vec::new(),
            &header,
            WriteOptions::default(),
        )
        .unwrap();
        sink.write_frame(&frame(0)).unwrap();
        sink.write_frame(&frame(1)).unwrap();
        let bytes = sink.finish(&[]).unwrap();
        assert_eq!(StreamFormat::from_bytes(&bytes), Some(StreamFormat::Fba));
        let back = fba::decode_all(&bytes[..], "fba", 10).unwrap();
        assert_eq!(back.frames.len(), 2);

        let slow = Header::new("demo", 0.0, 0);
        for format in StreamFormat::ALL.into_iter().filter(|f| f.is_rig()) {
            let e = FrameSink::new(format, Vec::new(), &slow, WriteOptions::default())
                .err()
                .expect("no rig stream at 0 fps");
            assert!(matches!(e, SinkError::RigRate(_)), "{format}: {e}");
            assert!(!e.is_io());
            assert!(
                FrameSink::new(format, Vec::new(), &header, WriteOptions::default()).is_ok(),
                "{format}"
            );
        }
    }

    #[test]
    fn lines_go_to_fap_text_only_and_write_failures_are_io() {
        let header = Header::new("demo", 25.0, 0);
        let mut csv = FrameSink::new(
            StreamFormat::Csv,
            Vec::new(),
            &header,
            WriteOptions::default(),
        )
        .unwrap();
        assert!(csv.frame_lines().is_none());
        let e = csv.write_lines(b"", 0).unwrap_err();
        assert!(matches!(e, SinkError::Usage(_)) && !e.is_io());

        /// A writer that always fails.
        struct Broken;
        impl Write for Broken {
            fn write(&mut self, _: &[u8]) -> io::Result<usize> {
                Err(io::Error::other("broken"))
            }
            fn flush(&mut self) -> io::Result<()> {
                Err(io::Error::other("broken"))
            }
        }
        for format in [
            StreamFormat::Fap,
            StreamFormat::Json,
            StreamFormat::ArkitCsv,
        ] {
            let started = FrameSink::new(format, Broken, &header, WriteOptions::default())
                .and_then(|s| s.finish(&[]));
            let e = started.err().expect("nothing can be written");
            assert!(e.is_io(), "{format}: {e:?}");
        }
    }
}
