//! A whole stream in memory: [`Stream`].

use super::frame::Frame;
use super::header::Header;

/// A whole stream, read into memory.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Stream {
    /// The header.
    pub header: Header,
    /// The frames in file order.
    pub frames: Vec<Frame>,
    /// `#` lines after the last frame, without the `#`.
    pub trailing_comments: Vec<String>,
}

impl Stream {
    /// The duration in seconds: frame count / fps.
    pub fn duration_s(&self) -> f64 {
        self.frames.len() as f64 / self.header.fps
    }

    /// True when every low-level value is a whole number.
    pub fn is_integral(&self) -> bool {
        self.frames.iter().all(Frame::is_integral)
    }
}
