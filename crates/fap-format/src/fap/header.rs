//! The header line of a FAP stream.

/// The header `VERSION NAME FPS NFRAMES`, plus any `#` lines before it.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// The version as written (`2.1`; VREng also writes `2.0`). Always a decimal number.
    pub version: String,
    /// The stream name. Xface writes one token (often a Windows path); Greta's names may
    /// contain spaces. Never empty.
    pub name: String,
    /// Frames per second, finite and positive.
    pub fps: f64,
    /// The frame count the header declares. It is data, not a promise: readers never
    /// allocate from it.
    pub declared_frames: u64,
    /// `#` comment lines before the header, without the `#`.
    pub comments: Vec<String>,
}

impl Header {
    /// A header with version `2.1`, no comments.
    pub fn new(name: impl Into<String>, fps: f64, declared_frames: u64) -> Header {
        Header {
            version: "2.1".to_owned(),
            name: name.into(),
            fps,
            declared_frames,
            comments: Vec::new(),
        }
    }
}

impl Default for Header {
    fn default() -> Self {
        Header::new("stream", 25.0, 0)
    }
}

/// True if `version` is what the reader accepts as a version: a finite decimal number
/// without letters (so `2.1`, not `2.1e0`, `inf` or `v2`).
pub(crate) fn is_valid_version(version: &str) -> bool {
    !version
        .bytes()
        .any(|b| b.is_ascii_alphabetic() || super::number::is_space(b))
        && version.parse::<f64>().is_ok_and(f64::is_finite)
}

/// True if `c` is a control character the format cannot carry in a name or comment
/// (everything below U+0020 and DEL, except the tab).
pub(crate) fn is_forbidden_control(c: char) -> bool {
    (c.is_ascii_control() && c != '\t') || c == '\u{7f}'
}
