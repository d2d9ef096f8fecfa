//! Live generation, `fap-gen --stream`: text from standard input as it arrives, frames to
//! standard output as soon as they are final (see `docs/streaming.md`).
//!
//! The input is cut into fragments by [`Splitter`]: every line is a fragment, except that
//! a line that ends inside a tag goes on to the next line, and a blank line ends such a
//! run. Elements may stay open from one fragment to the next
//! ([`fap_blend::ssml::FragmentReader`]), so `<expression type="joy">` can open a span
//! that several later lines speak in.

use std::io::{self, BufRead, Write};

use fap_blend::error::TextError;
use fap_blend::live::{self, Event, LiveOptions};
use fap_blend::model::Model;
use fap_blend::text_encoding::{self, TextEncoding};
use fap_format::Pos;
use fap_format::fap::live::{LiveFormat, LiveWriter};

use crate::exit::{self, Failure};

/// The longest line read, bytes (a longer one is reported and skipped).
pub(crate) const MAX_LINE_BYTES: usize = 1 << 20;

/// The most bytes of blank lines held for the next fragment: a longer run goes on as a
/// fragment of its own (nothing to say; its lines still count), so that a run of blank
/// lines of any length takes constant memory, and linear time.
const MAX_BLANK_BYTES: usize = 64 * 1024;

/// Cuts lines into fragments.
#[derive(Debug, Default)]
pub(crate) struct Splitter {
    pending: String,
    /// `pending` is white space only (so no line has to look at it again).
    blank: bool,
    /// The line the pending fragment starts on.
    start_line: u64,
}

impl Splitter {
    /// A splitter with nothing pending.
    pub fn new() -> Splitter {
        Splitter::default()
    }

    /// Takes line number `line` (with its line end, if any); returns a fragment when one
    /// is complete, with the line it starts on.
    pub(crate) fn push_line(&mut self, line: &str, number: u64) -> Option<(String, u64)> {
        if self.pending.is_empty() {
            self.start_line = number;
            self.blank = true;
        }
        if line.trim().is_empty() {
            // A blank line ends a run; alone it is nothing to say.
            self.pending.push_str(line);
            if self.blank && self.pending.len() >= MAX_BLANK_BYTES {
                self.blank = false;
                return Some((std::mem::take(&mut self.pending), self.start_line));
            }
            return self.take();
        }
        self.blank = false;
        self.pending.push_str(line);
        if ends_inside_tag(&self.pending) && self.pending.len() < MAX_LINE_BYTES {
            return None;
        }
        self.take()
    }

    /// The end of input: what is pending, if anything.
    pub fn finish(&mut self) -> Option<(String, u64)> {
        self.take()
    }

    fn take(&mut self) -> Option<(String, u64)> {
        if self.blank || self.pending.trim().is_empty() {
            self.blank = true;
            // Blank lines still count for positions: they go with the next fragment.
            return None;
        }
        Some((std::mem::take(&mut self.pending), self.start_line))
    }
}

/// True when `text` ends after a `<` that no `>` closes (a tag or comment that goes on).
fn ends_inside_tag(text: &str) -> bool {
    match (text.rfind('<'), text.rfind('>')) {
        (Some(open), Some(close)) => open > close,
        (Some(_), None) => true,
        _ => false,
    }
}

/// A `--stream-trace` line.
#[derive(serde::Serialize)]
#[serde(tag = "event", rename_all = "lowercase")]
enum TraceEvent<'a> {
    Viseme {
        syllable: &'a str,
        viseme: &'a str,
        t_on: f64,
        t_off: f64,
    },
    Rest {
        from: f64,
        to: f64,
    },
}

/// What `fap-gen --stream` was asked to do.
#[derive(Clone, Copy, Debug)]
pub struct LiveArgs {
    /// The live session.
    pub live: LiveOptions,
    /// The output form.
    pub format: LiveFormat,
    /// The input's encoding (UTF-8 or GB18030; `auto` is UTF-8).
    pub encoding: TextEncoding,
    /// No warnings on standard error.
    pub quiet: bool,
    /// Rig weights added to each jsonl frame.
    pub rig: crate::rig_out::RigChoice,
}

/// Runs live generation from `input` to `output`; returns the exit status (1 when a fragment was
/// rejected, after the whole input).
///
/// # Errors
/// The output cannot be written (a closed pipe is reported as such, for exit 0), or
/// generation failed.
pub fn run(
    model: Model,
    args: LiveArgs,
    input: Box<dyn BufRead + Send>,
    output: &mut dyn Write,
) -> Result<u8, Failure> {
    if matches!(args.encoding, TextEncoding::Utf16Le | TextEncoding::Utf16Be) {
        return Err(Failure::io(
            "--stream reads UTF-8 or GB18030 lines; convert UTF-16 first (iconv -f UTF-16 -t UTF-8)",
        ));
    }
    let fps = args.live.generation.fps;
    let expression_reader = if args.rig.vrm || args.rig.oculus {
        Some(
            fap_blend::emotion::ExpressionReader::new(&model)
                .map_err(|e| Failure::invalid(format!("the model's expressions: {e}")))?,
        )
    } else {
        None
    };
    let (text, events) = live::spawn(model, args.live).map_err(Failure::io)?;
    let reader = std::thread::Builder::new()
        .name("fap-gen-stdin".into())
        .spawn(move || read_fragments(input, args.encoding, &text))
        .map_err(|e| Failure::io(format!("cannot start the input reader: {e}")))?;
    let mut writer = LiveWriter::new(output, args.format, fps);
    let mut rejected = 0usize;
    let write_error = |e: io::Error| {
        Failure::Io(anyhow::Error::from(e).context("cannot write to standard output"))
    };
    let mut events = events;
    while let Some(first) = events.next() {
        let mut event = Some(first);
        // Write what is there, then flush once.
        while let Some(e) = event {
            match e {
                Event::Frame(f) if !args.rig.is_empty() => {
                    let members = args.rig.members(&f, expression_reader.as_ref());
                    writer.write_frame_with(&f, &members).map_err(write_error)?;
                }
                Event::Frame(f) => writer.write_frame(&f).map_err(write_error)?,
                Event::Viseme {
                    syllable,
                    viseme,
                    t_on,
                    t_off,
                } => writer
                    .write_event(&TraceEvent::Viseme {
                        syllable: &syllable,
                        viseme: &viseme,
                        t_on,
                        t_off,
                    })
                    .map_err(write_error)?,
                Event::Rest { from_s, to_s } => writer
                    .write_event(&TraceEvent::Rest {
                        from: from_s,
                        to: to_s,
                    })
                    .map_err(write_error)?,
                Event::Warning(w) => {
                    eprintln!("fap-gen: <stdin>:{}: warning: {}", w.pos, w.message);
                }
                Event::Rejected(e) => {
                    rejected += 1;
                    eprintln!("fap-gen: <stdin>:{e} (this text was skipped)");
                }
                Event::Unclosed(e) => {
                    rejected += 1;
                    eprintln!(
                        "fap-gen: <stdin>:{e} (its text was said; the element ends with the input)"
                    );
                }
            }
            event = events.try_next();
        }
        writer.flush().map_err(write_error)?;
    }
    let input_result = reader
        .join()
        .map_err(|_| Failure::io("the input reader failed"))?;
    events
        .finish()
        .map_err(|e| Failure::invalid(format!("<stdin>: {e}")))?;
    let read_error = input_result;
    if let Some(e) = read_error {
        return Err(Failure::Io(
            anyhow::Error::from(e).context("cannot read standard input"),
        ));
    }
    Ok(if rejected > 0 {
        exit::INVALID
    } else {
        exit::OK
    })
}

/// Reads lines, cuts them into fragments and sends them (a line that cannot be decoded is
/// sent as rejected, so that its message comes out in input order); returns a read error,
/// if reading failed.
fn read_fragments(
    mut input: Box<dyn BufRead + Send>,
    encoding: TextEncoding,
    text: &live::TextSender,
) -> Option<io::Error> {
    let mut splitter = Splitter::new();
    let mut buf = Vec::new();
    let mut number = 0u64;
    loop {
        buf.clear();
        let n = match io::Read::take(&mut input, MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut buf)
        {
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Some(e),
        };
        if n == 0 {
            break;
        }
        number += 1;
        if buf.len() - usize::from(buf.ends_with(b"\n")) > MAX_LINE_BYTES {
            // Through the session, so that it comes out in input order.
            let e = TextError::new(
                Pos::new(number_u32(number), 1, 0),
                format!("a line longer than {MAX_LINE_BYTES} bytes"),
            );
            if text.reject(e).is_err() {
                return None;
            }
            if !buf.ends_with(b"\n")
                && let Err(e) = skip_line(&mut input)
            {
                return Some(e);
            }
            // A line end stands for it, so that the positions after it stay right.
            buf.clear();
            buf.push(b'\n');
        }
        let line = match decode_line(&buf, encoding) {
            Ok(l) => l,
            Err(column) => {
                let e = TextError::new(
                    Pos::new(
                        number_u32(number),
                        u32::try_from(column).unwrap_or(u32::MAX),
                        0,
                    ),
                    format!(
                        "the line is not {}",
                        if encoding == TextEncoding::Gb18030 {
                            "GB18030"
                        } else {
                            "UTF-8"
                        }
                    ),
                );
                if text.reject(e).is_err() {
                    return None;
                }
                // Keep positions right for the lines after it.
                "\n".to_owned()
            }
        };
        if let Some((fragment, _)) = splitter.push_line(&line, number)
            && text.send(fragment).is_err()
        {
            return None;
        }
    }
    if let Some((fragment, _)) = splitter.finish() {
        let _ = text.send(fragment);
    }
    None
}

/// A line number as positions hold it.
fn number_u32(n: u64) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Decodes one line; on failure, the 1-based column where it stops being valid.
fn decode_line(bytes: &[u8], encoding: TextEncoding) -> Result<String, u64> {
    match encoding {
        TextEncoding::Gb18030 => {
            text_encoding::decode(bytes, TextEncoding::Gb18030).map_err(|e| u64::from(e.column))
        }
        _ => String::from_utf8(bytes.to_vec()).map_err(|e| {
            let (_, column) = crate::input::utf8_position(bytes, e.utf8_error().valid_up_to());
            column as u64
        }),
    }
}

/// Reads and drops the rest of the current line, a buffer at a time (never holding it).
pub(crate) fn skip_line(input: &mut dyn BufRead) -> io::Result<()> {
    loop {
        let buf = match input.fill_buf() {
            Ok(b) => b,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if buf.is_empty() {
            return Ok(());
        }
        match buf.iter().position(|&b| b == b'\n') {
            Some(i) => {
                input.consume(i + 1);
                return Ok(());
            }
            None => {
                let n = buf.len();
                input.consume(n);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(text: &str) -> Vec<(String, u64)> {
        let mut s = Splitter::new();
        let mut out: Vec<(String, u64)> = text
            .split_inclusive('\n')
            .zip(1..)
            .filter_map(|(l, n)| s.push_line(l, n))
            .collect();
        out.extend(s.finish());
        out
    }

    #[test]
    fn every_line_is_a_fragment_unless_a_tag_goes_on() {
        let got =
            split("你好。\n<expression type=\"joy\">\n再见\n<expression\n type=\"sad\">难过\n\n好");
        let texts: Vec<&str> = got.iter().map(|(t, _)| t.as_str()).collect();
        assert_eq!(
            texts,
            [
                "你好。\n",
                "<expression type=\"joy\">\n",
                "再见\n",
                "<expression\n type=\"sad\">难过\n",
                // A blank line goes with the next fragment, so that its lines still count.
                "\n好"
            ]
        );
        assert_eq!(got[3].1, 4);
        assert_eq!(got[4].1, 6);
    }

    #[test]
    fn a_long_run_of_blank_lines_is_held_in_bounded_pieces() {
        let text = format!("{}你好\n", "\n".repeat(200_000));
        let got = split(&text);
        assert!(got.len() > 1, "the run went on in pieces");
        assert!(got.iter().all(|(t, _)| t.len() <= MAX_BLANK_BYTES + 1));
        let joined: String = got.iter().map(|(t, _)| t.as_str()).collect();
        assert_eq!(joined, text, "every line still counts");
        // Each piece starts on the line after the one before.
        let mut line = 1;
        for (t, start) in &got {
            assert_eq!(*start, line);
            line += t.matches('\n').count() as u64;
        }
    }

    #[test]
    fn a_blank_line_ends_an_unfinished_tag() {
        let got = split("<expression\n\n你好\n");
        assert_eq!(got[0].0, "<expression\n\n");
        assert_eq!(got[1].0, "你好\n");
    }
}
