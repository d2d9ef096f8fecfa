//! Opening a stream that may be live: a whole `.fap`/JSON/`.fba` stream, read at once, or a
//! live jsonl or xface-frames stream (`fap-gen --stream`), read frame by frame as it
//! arrives. The first line tells them apart.

use std::io::{self, BufRead, BufReader, Read};
use std::path::Path;

use fap_format::fap::live::{LiveFormat, LiveReader};

/// The longest first line looked at, bytes.
const MAX_FIRST_LINE: u64 = 1 << 20;

/// A readable stream that can go to another thread.
pub type SendRead = Box<dyn BufRead + Send>;

/// An opened stream.
pub enum Opened {
    /// A live stream, to read frame by frame.
    Live {
        /// The input's name (`<stdin>` for `-`).
        name: String,
        /// Its reader.
        reader: LiveReader<SendRead>,
    },
    /// A whole stream, read into memory.
    Whole {
        /// The input's name.
        name: String,
        /// Its bytes.
        bytes: Vec<u8>,
    },
}

/// The live form a stream's first line shows, if it is one: a whole JSON object with a
/// `frame` or `event` key (jsonl), or 68 tokens that are each 0 or 1 (xface-frames).
pub(crate) fn live_format_of(first_line: &[u8]) -> Option<LiveFormat> {
    LiveFormat::from_first_line(first_line)
}

/// Whether the file at `path` starts like a live stream (see [`live_format_of`]).
pub fn is_live_file(path: &Path) -> bool {
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let mut first = Vec::new();
    let read = BufReader::new(file)
        .take(MAX_FIRST_LINE)
        .read_until(b'\n', &mut first);
    read.is_ok() && live_format_of(&first).is_some()
}

/// Opens `path` (`-` for standard input) and decides from its first line whether it is
/// live; a whole stream is read up to `max` bytes.
///
/// # Errors
/// The input cannot be opened or read, or is larger than `max`; the message names it.
pub fn open(path: &Path, max: u64) -> anyhow::Result<Opened> {
    let (name, mut reader): (String, SendRead) = if path.as_os_str() == "-" {
        crate::input::stdin_is_open().map_err(|e| anyhow::anyhow!("<stdin>: cannot read: {e}"))?;
        (
            "<stdin>".to_owned(),
            Box::new(BufReader::with_capacity(64 * 1024, io::stdin())),
        )
    } else {
        let file = std::fs::File::open(path)
            .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
        if file.metadata().is_ok_and(|m| m.is_dir()) {
            anyhow::bail!("{}: cannot read: is a directory", path.display());
        }
        (
            path.display().to_string(),
            Box::new(BufReader::with_capacity(64 * 1024, file)),
        )
    };
    let cannot = |e: io::Error| anyhow::anyhow!("{name}: cannot read: {e}");
    let mut first = Vec::new();
    (&mut reader)
        .take(MAX_FIRST_LINE)
        .read_until(b'\n', &mut first)
        .map_err(cannot)?;
    let format = live_format_of(&first);
    let chained: SendRead = Box::new(BufReader::new(io::Cursor::new(first).chain(reader)));
    match format {
        Some(f) => Ok(Opened::Live {
            name,
            reader: LiveReader::with_format(chained, f),
        }),
        None => {
            let mut bytes = Vec::new();
            chained
                .take(max + 1)
                .read_to_end(&mut bytes)
                .map_err(cannot)?;
            if bytes.len() as u64 > max {
                anyhow::bail!(
                    "{name}: cannot read: larger than the {max}-byte limit for this input"
                );
            }
            Ok(Opened::Whole { name, bytes })
        }
    }
}

/// The frame numbers of a live stream as they arrive: where they jump (skip numbers) or run
/// backwards, which a live stream cannot undo, so that every live path (recording, the
/// window) says so in the same words.
#[derive(Clone, Debug, Default)]
pub struct Numbering {
    previous: Option<u32>,
    jumps: usize,
    first: Option<(u32, u32)>,
}

impl Numbering {
    /// Notes the next frame's number.
    pub fn see(&mut self, number: u32) {
        if let Some(p) = self.previous
            && number != p.wrapping_add(1)
        {
            self.jumps += 1;
            self.first.get_or_insert((p, number));
        }
        self.previous = Some(number);
    }

    /// How many times the numbers jumped or ran backwards.
    pub fn jumps(&self) -> usize {
        self.jumps
    }

    /// The warning for `name`, if the numbers ever jumped or ran backwards; `shown` says what
    /// was done with the frames (`recorded one after the other`).
    pub fn warning(&self, name: &str, shown: &str) -> Option<String> {
        self.first.map(|(a, b)| {
            format!(
                "{name}: warning: the frame numbers jump or run backwards {} time(s) (the first from {a} to {b}); the frames were {shown}",
                self.jumps
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn live_forms_are_told_from_whole_streams() {
        assert_eq!(
            live_format_of(b"{\"frame\":0,\"t\":0,\"faps\":{}}\n"),
            Some(LiveFormat::Jsonl)
        );
        assert_eq!(live_format_of(b"{ \"header\": {}}\n"), None);
        assert_eq!(live_format_of(b"{\n"), None);
        assert_eq!(
            live_format_of(b"{\"event\":\"rest\",\"from\":0,\"to\":1}\n"),
            Some(LiveFormat::Jsonl)
        );
        let mask = vec!["0"; 68].join(" ");
        assert_eq!(
            live_format_of(mask.as_bytes()),
            Some(LiveFormat::XfaceFrames)
        );
        assert_eq!(live_format_of(b"2.1 name 25 10\n"), None);
        assert_eq!(live_format_of(b"\xff\xfe"), None);
        assert_eq!(live_format_of(b""), None);
    }

    #[test]
    fn numbering_counts_jumps_and_steps_back() {
        let mut n = Numbering::default();
        for k in [0, 1, 2, 3] {
            n.see(k);
        }
        assert_eq!(n.jumps(), 0);
        assert_eq!(n.warning("s", "shown"), None);
        for k in [7, 8, 2, 3] {
            n.see(k);
        }
        assert_eq!(n.jumps(), 2);
        assert_eq!(
            n.warning("s", "shown").as_deref(),
            Some(
                "s: warning: the frame numbers jump or run backwards 2 time(s) (the first from 3 to 7); the frames were shown"
            )
        );
    }
}
