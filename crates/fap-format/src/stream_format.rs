//! Which form a FAP stream file is in, told from its name ([`StreamFormat::from_path`]) or
//! from its first bytes ([`StreamFormat::from_bytes`]), as `image::ImageFormat` and
//! Symphonia's `Probe` tell theirs.
//!
//! ```
//! use fap_format::StreamFormat;
//!
//! assert_eq!(StreamFormat::from_path("talk.FBA".as_ref()), Some(StreamFormat::Fba));
//! assert_eq!(StreamFormat::from_bytes(b"2.1 demo 25 1\n"), Some(StreamFormat::Fap));
//! assert_eq!(StreamFormat::from_bytes(b"  {\"header\": {}}"), Some(StreamFormat::Json));
//! assert_eq!(StreamFormat::from_bytes(b"<?xml version=\"1.0\"?>"), None); // an .fdp
//! assert_eq!(StreamFormat::Json.extension(), "json");
//! ```

use std::fmt;
use std::path::Path;

/// A FAP stream's form: every form this crate reads or writes.
///
/// The text `.fap` form is one variant whatever its dialect: the reader tells the dialect
/// from the content ([`crate::fap::ReadOptions::dialect`]), the writer takes it from
/// [`crate::fap::WriteOptions::dialect`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum StreamFormat {
    /// `.fap` text in any [`crate::fap::Dialect`].
    Fap,
    /// The lossless JSON export ([`crate::fap::json`]).
    Json,
    /// A live stream of JSON lines, one frame or event an object (`jsonl`,
    /// [`crate::fap::live`]).
    JsonLines,
    /// A live stream of Xface's headerless mask and value lines (`xface-frames`,
    /// [`crate::fap::live`]).
    XfaceFrames,
    /// The CSV export, one row per frame ([`crate::fap::csv`]); written, not read.
    Csv,
    /// The binary MPEG-4 FBA stream ([`crate::fba`]).
    Fba,
    /// Live Link Face's CSV: ARKit's 52 weights and the head and eye rotations
    /// ([`crate::rig::live_link`]).
    ArkitCsv,
    /// ARKit weights per frame as JSON, keyed by Apple's names (`arkit-json`).
    ArkitJson,
    /// TalkingHead's `speakAudio` lists: Oculus visemes and words with their times;
    /// written, not read.
    TalkingHeadJson,
    /// Rhubarb Lip Sync's mouth cues A-H and X; written, not read.
    RhubarbJson,
    /// VRM 1.0 expression weights per frame; written, not read.
    VrmJson,
}

impl StreamFormat {
    /// Every form, in the order above.
    pub const ALL: [StreamFormat; 11] = [
        StreamFormat::Fap,
        StreamFormat::Json,
        StreamFormat::JsonLines,
        StreamFormat::XfaceFrames,
        StreamFormat::Csv,
        StreamFormat::Fba,
        StreamFormat::ArkitCsv,
        StreamFormat::ArkitJson,
        StreamFormat::TalkingHeadJson,
        StreamFormat::RhubarbJson,
        StreamFormat::VrmJson,
    ];

    /// The form a file extension names (without the dot, in any case): `fap`, `json`,
    /// `jsonl`, `csv` and `fba`. The rig forms share `json` and `csv` with the export, so
    /// no extension names them; `None` for any other extension.
    pub fn from_extension(extension: &str) -> Option<StreamFormat> {
        let known = [
            ("fap", StreamFormat::Fap),
            ("json", StreamFormat::Json),
            ("jsonl", StreamFormat::JsonLines),
            ("csv", StreamFormat::Csv),
            ("fba", StreamFormat::Fba),
        ];
        known
            .iter()
            .find(|(e, _)| extension.eq_ignore_ascii_case(e))
            .map(|&(_, f)| f)
    }

    /// The form `path`'s extension names ([`StreamFormat::from_extension`]); `None` for a
    /// name without an extension, or one that is not UTF-8.
    pub fn from_path(path: &Path) -> Option<StreamFormat> {
        StreamFormat::from_extension(path.extension()?.to_str()?)
    }

    /// The form the first bytes of a file show (give at least its first line; 64 KiB is
    /// plenty). `None` if they are XML: a face definition ([`crate::fdp::looks_like_fdp`]),
    /// not a stream.
    ///
    /// In order: the FBA start code; XML; a `Timecode,` header (Live Link Face CSV, after an
    /// optional byte-order mark); an `arkit-json` `format` key in the first 256 bytes; a
    /// first line that is a live stream's ([`StreamFormat::from_first_line`]); a `{` as the
    /// first byte that is not white space (the JSON export); anything else is `.fap` text,
    /// which the reader then checks. The forms that are only written are never returned:
    /// they read as what they look like.
    pub fn from_bytes(bytes: &[u8]) -> Option<StreamFormat> {
        if crate::fba::looks_like_fba(bytes) {
            return Some(StreamFormat::Fba);
        }
        if crate::fdp::looks_like_fdp(bytes) {
            return None;
        }
        if crate::rig::live_link::looks_like_live_link(bytes) {
            return Some(StreamFormat::ArkitCsv);
        }
        if looks_like_arkit_json(bytes) {
            return Some(StreamFormat::ArkitJson);
        }
        let first_line = match memchr::memchr(b'\n', bytes) {
            Some(i) => &bytes[..=i],
            None => bytes,
        };
        if let Some(live) = StreamFormat::from_first_line(first_line) {
            return Some(live);
        }
        if bytes.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{') {
            return Some(StreamFormat::Json);
        }
        Some(StreamFormat::Fap)
    }

    /// The live form a stream's first line shows, if it is one: a whole JSON object with a
    /// `frame` or `event` key ([`StreamFormat::JsonLines`]; needs the `serde` feature), or
    /// 68 tokens that are each 0 or 1 ([`StreamFormat::XfaceFrames`]). A JSON export starts
    /// with its header, or with `{` alone when pretty-printed, so it is not live.
    pub fn from_first_line(first_line: &[u8]) -> Option<StreamFormat> {
        let text = std::str::from_utf8(first_line).ok()?.trim();
        if text.starts_with('{') {
            return is_jsonl_line(text).then_some(StreamFormat::JsonLines);
        }
        let mut tokens = 0usize;
        for t in text.split_whitespace() {
            if t != "0" && t != "1" {
                return None;
            }
            tokens += 1;
        }
        (tokens == crate::FapId::COUNT).then_some(StreamFormat::XfaceFrames)
    }

    /// The form's name on command lines (`fap`, `json`, `jsonl`, `xface-frames`, `csv`,
    /// `fba`, `arkit-csv`, `arkit-json`, `talkinghead-json`, `rhubarb-json`, `vrm-json`).
    pub const fn name(self) -> &'static str {
        match self {
            StreamFormat::Fap => "fap",
            StreamFormat::Json => "json",
            StreamFormat::JsonLines => "jsonl",
            StreamFormat::XfaceFrames => "xface-frames",
            StreamFormat::Csv => "csv",
            StreamFormat::Fba => "fba",
            StreamFormat::ArkitCsv => "arkit-csv",
            StreamFormat::ArkitJson => "arkit-json",
            StreamFormat::TalkingHeadJson => "talkinghead-json",
            StreamFormat::RhubarbJson => "rhubarb-json",
            StreamFormat::VrmJson => "vrm-json",
        }
    }

    /// The extension of a file in this form, without the dot: `fap` (also for
    /// `xface-frames`), `json`, `jsonl`, `csv` or `fba`.
    pub const fn extension(self) -> &'static str {
        match self {
            StreamFormat::Fap | StreamFormat::XfaceFrames => "fap",
            StreamFormat::Json
            | StreamFormat::ArkitJson
            | StreamFormat::TalkingHeadJson
            | StreamFormat::RhubarbJson
            | StreamFormat::VrmJson => "json",
            StreamFormat::JsonLines => "jsonl",
            StreamFormat::Csv | StreamFormat::ArkitCsv => "csv",
            StreamFormat::Fba => "fba",
        }
    }

    /// True for the avatar rig forms ([`crate::rig`]): `arkit-csv`, `arkit-json`,
    /// `talkinghead-json`, `rhubarb-json` and `vrm-json`.
    pub const fn is_rig(self) -> bool {
        matches!(
            self,
            StreamFormat::ArkitCsv
                | StreamFormat::ArkitJson
                | StreamFormat::TalkingHeadJson
                | StreamFormat::RhubarbJson
                | StreamFormat::VrmJson
        )
    }

    /// True for the live forms, which have no header and are read a line at a time:
    /// `jsonl` and `xface-frames`.
    pub const fn is_live(self) -> bool {
        matches!(self, StreamFormat::JsonLines | StreamFormat::XfaceFrames)
    }
}

impl fmt::Display for StreamFormat {
    /// The form's [`StreamFormat::name`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// True if `bytes` look like `arkit-json` (its `format` key in the first 256 bytes).
pub(crate) fn looks_like_arkit_json(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(256)];
    memchr::memmem::find(head, b"\"format\":\"arkit-json\"").is_some()
        || memchr::memmem::find(head, b"\"format\": \"arkit-json\"").is_some()
}

/// True if `text` (a trimmed line starting with `{`) is a whole JSON object with a `frame`
/// or `event` key.
#[cfg(feature = "serde")]
fn is_jsonl_line(text: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()
        .and_then(|v| {
            v.as_object()
                .map(|o| o.contains_key("frame") || o.contains_key("event"))
        })
        .unwrap_or(false)
}

/// Without the `serde` feature a JSON line cannot be parsed, so none is taken as live.
#[cfg(not(feature = "serde"))]
fn is_jsonl_line(_text: &str) -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_name_the_forms_in_any_case() {
        assert_eq!(
            StreamFormat::from_path("a.JSON".as_ref()),
            Some(StreamFormat::Json)
        );
        assert_eq!(
            StreamFormat::from_path("a.csv".as_ref()),
            Some(StreamFormat::Csv)
        );
        assert_eq!(
            StreamFormat::from_path("a.fap".as_ref()),
            Some(StreamFormat::Fap)
        );
        assert_eq!(
            StreamFormat::from_path("d/a.Fba".as_ref()),
            Some(StreamFormat::Fba)
        );
        assert_eq!(
            StreamFormat::from_path("a.jsonl".as_ref()),
            Some(StreamFormat::JsonLines)
        );
        assert_eq!(StreamFormat::from_path("a".as_ref()), None);
        assert_eq!(StreamFormat::from_path("a.fdp".as_ref()), None);
        // Every extension a form gives names a form with that extension.
        for f in StreamFormat::ALL {
            let named = StreamFormat::from_extension(f.extension()).expect("a known extension");
            assert_eq!(named.extension(), f.extension());
        }
    }

    #[test]
    fn content_tells_the_read_forms_apart() {
        let mut fba = crate::fba::MAGIC.to_vec();
        fba.push(0);
        assert_eq!(StreamFormat::from_bytes(&fba), Some(StreamFormat::Fba));
        assert_eq!(StreamFormat::from_bytes(b"\n <fdp>"), None);
        assert_eq!(StreamFormat::from_bytes(b"\xff\xfe<\0"), None);
        assert_eq!(
            StreamFormat::from_bytes(b"\xef\xbb\xbfTimecode,BlendShapeCount\n"),
            Some(StreamFormat::ArkitCsv)
        );
        assert_eq!(
            StreamFormat::from_bytes(b"{\"format\": \"arkit-json\", \"fps\": 60}"),
            Some(StreamFormat::ArkitJson)
        );
        assert_eq!(
            StreamFormat::from_bytes(b"{\n  \"header\": {}\n}\n"),
            Some(StreamFormat::Json)
        );
        assert_eq!(
            StreamFormat::from_bytes(b"2.1 demo 25 1\n"),
            Some(StreamFormat::Fap)
        );
        assert_eq!(StreamFormat::from_bytes(b""), Some(StreamFormat::Fap));
        let mask = vec!["0"; 68].join(" ") + "\n0\n";
        assert_eq!(
            StreamFormat::from_bytes(mask.as_bytes()),
            Some(StreamFormat::XfaceFrames)
        );
    }

    #[cfg(feature = "serde")]
    #[test]
    fn a_first_line_of_one_object_with_a_frame_or_event_is_jsonl() {
        assert_eq!(
            StreamFormat::from_first_line(b"{\"frame\":0,\"t\":0,\"faps\":{}}\n"),
            Some(StreamFormat::JsonLines)
        );
        assert_eq!(
            StreamFormat::from_first_line(b"{\"event\":\"rest\",\"from\":0,\"to\":1}\n"),
            Some(StreamFormat::JsonLines)
        );
        assert_eq!(StreamFormat::from_first_line(b"{ \"header\": {}}\n"), None);
        assert_eq!(StreamFormat::from_first_line(b"{\n"), None);
        assert_eq!(StreamFormat::from_first_line(b"2.1 name 25 10\n"), None);
        assert_eq!(StreamFormat::from_first_line(b"\xff\xfe"), None);
        assert_eq!(StreamFormat::from_first_line(b""), None);
        assert_eq!(
            StreamFormat::from_bytes(b"{\"frame\":0,\"t\":0,\"faps\":{}}\n{\"frame\":1"),
            Some(StreamFormat::JsonLines)
        );
    }
}
