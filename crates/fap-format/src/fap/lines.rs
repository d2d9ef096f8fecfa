//! A bounded line source over any `BufRead`: no line is read past the limit, and each line
//! knows its number and byte offset.

use std::io::{self, BufRead};

/// What [`LineSource::next_line`] found.
pub(crate) enum Next {
    /// A line is in the buffer.
    Line,
    /// The input ended.
    Eof,
    /// The line is longer than the limit; the rest of it has been skipped.
    TooLong,
}

pub(crate) struct LineSource<R> {
    inner: R,
    buf: Vec<u8>,
    max_len: usize,
    /// 1-based number of the line in `buf`.
    line: u32,
    /// Byte offset of the line in `buf`.
    offset: u64,
    /// Byte offset of the next line.
    next_offset: u64,
}

impl<R: BufRead> LineSource<R> {
    pub(crate) fn new(inner: R, max_len: usize) -> Self {
        LineSource {
            inner,
            buf: Vec::with_capacity(256),
            max_len,
            line: 0,
            offset: 0,
            next_offset: 0,
        }
    }

    /// The current line without its line end (`\n` or `\r\n`).
    pub(crate) fn line(&self) -> &[u8] {
        &self.buf
    }

    /// Moves the current line out (the source keeps an empty buffer until restored).
    pub(crate) fn take_line(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.buf)
    }

    /// Puts a line taken with [`LineSource::take_line`] back, keeping its allocation.
    pub(crate) fn restore_line(&mut self, line: Vec<u8>) {
        self.buf = line;
    }

    pub(crate) fn line_number(&self) -> u32 {
        self.line
    }

    pub(crate) fn offset(&self) -> u64 {
        self.offset
    }

    pub(crate) fn into_inner(self) -> R {
        self.inner
    }

    /// Reads the next line into the buffer. Never holds more than `max_len` bytes of one
    /// line: a longer line is skipped to its end and reported as [`Next::TooLong`].
    pub(crate) fn next_line(&mut self) -> io::Result<Next> {
        self.buf.clear();
        self.line = self.line.saturating_add(1);
        self.offset = self.next_offset;
        let mut too_long = false;
        let mut saw_any = false;
        loop {
            let chunk = match self.inner.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if chunk.is_empty() {
                break;
            }
            saw_any = true;
            let (take, done) = match memchr::memchr(b'\n', chunk) {
                Some(i) => (i, true),
                None => (chunk.len(), false),
            };
            if !too_long {
                if self.buf.len() + take > self.max_len {
                    too_long = true;
                    self.buf.clear();
                } else {
                    self.buf.extend_from_slice(&chunk[..take]);
                }
            }
            let consumed = if done { take + 1 } else { take };
            self.inner.consume(consumed);
            self.next_offset += consumed as u64;
            if done {
                break;
            }
        }
        if too_long {
            return Ok(Next::TooLong);
        }
        if !saw_any {
            return Ok(Next::Eof);
        }
        if self.buf.last() == Some(&b'\r') {
            self.buf.pop();
        }
        Ok(Next::Line)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line read: its number, offset and bytes; `None` for a line over the limit.
    type Read = Option<(u32, u64, Vec<u8>)>;

    fn lines(input: &[u8], max: usize) -> Vec<Read> {
        let mut src = LineSource::new(io::BufReader::with_capacity(3, input), max);
        let mut out = Vec::new();
        loop {
            match src.next_line().expect("in-memory read") {
                Next::Eof => break,
                Next::TooLong => out.push(None),
                Next::Line => {
                    out.push(Some((src.line_number(), src.offset(), src.line().to_vec())))
                }
            }
        }
        out
    }

    #[test]
    fn splits_lf_crlf_and_a_last_line_without_newline() {
        let got = lines(b"ab\r\ncd\n\nlast", 10);
        assert_eq!(
            got,
            vec![
                Some((1, 0, b"ab".to_vec())),
                Some((2, 4, b"cd".to_vec())),
                Some((3, 7, b"".to_vec())),
                Some((4, 8, b"last".to_vec()))
            ]
        );
    }

    #[test]
    fn long_lines_are_skipped_not_buffered() {
        let got = lines(b"0123456789abc\nok\n", 5);
        assert_eq!(got, vec![None, Some((2, 14, b"ok".to_vec()))]);
    }
}
