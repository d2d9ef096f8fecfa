//! The lines before the first frame: `#` comments and the header line
//! `VERSION NAME FPS NFRAMES`, and the dialect they show.

use std::io::BufRead;

use super::{HighLevelForm, LineKind, Reader};
use crate::fap::dialect::Dialect;
use crate::fap::error::{Error, FormatError, LimitError, Warning};
use crate::fap::number::{self, Int, Tokens};
use crate::pos::Pos;

impl<R: BufRead> Reader<R> {
    pub(super) fn comment_text(&mut self) -> Result<String, Error> {
        let line = self.src.line();
        let start = line.iter().position(|&b| b == b'#').map_or(0, |i| i + 1);
        if let Some(at) = line.iter().position(|&b| b == 0) {
            return Err(Error::Format {
                pos: self.pos_at(at),
                kind: FormatError::NotText("the input contains NUL bytes"),
            });
        }
        let text = match std::str::from_utf8(&line[start..]) {
            Ok(t) => t.to_owned(),
            Err(e) => {
                let at = start + e.valid_up_to();
                return Err(Error::Format {
                    pos: self.pos_at(at),
                    kind: FormatError::NotText("a comment is not valid UTF-8"),
                });
            }
        };
        Ok(text)
    }

    pub(super) fn push_comment(&mut self, into_trailing: bool) -> Result<(), Error> {
        let text = self.comment_text()?;
        let list = if into_trailing {
            &mut self.pending_comments
        } else {
            &mut self.header.comments
        };
        if list.len() >= self.opts.limits.max_comments {
            return Err(self.limit(
                0,
                LimitError::TooManyComments {
                    max: self.opts.limits.max_comments,
                },
            ));
        }
        list.push(text);
        Ok(())
    }

    pub(super) fn read_header(&mut self) -> Result<(), Error> {
        let mut seen_blank = false;
        loop {
            if self.next_line()?.is_none() {
                return Err(Error::Format {
                    pos: Pos::new(self.src.line_number().max(1), 1, self.src.offset()),
                    kind: FormatError::Empty,
                });
            }
            if self.src.line().contains(&0) {
                let at = self.src.line().iter().position(|&b| b == 0).unwrap_or(0);
                return Err(Error::Format {
                    pos: self.pos_at(at),
                    kind: FormatError::NotText("the input contains NUL bytes"),
                });
            }
            match self.classify() {
                LineKind::Blank => seen_blank = true,
                LineKind::Comment { indented } => {
                    if (indented || seen_blank) && self.xface_family() {
                        self.warn(0, Warning::CommentNotAtTop);
                    }
                    self.push_comment(false)?;
                }
                LineKind::Content => break,
            }
        }
        // A CR inside the line, not before its LF: the file's lines end with CR alone.
        let line = self.src.line();
        if let Some(at) = line
            .iter()
            .position(|&b| b == b'\r')
            .filter(|&at| line[at + 1..].iter().any(|&b| b != b'\r'))
        {
            return Err(Error::Format {
                pos: self.pos_at(at),
                kind: FormatError::CrLineEnds,
            });
        }
        self.parse_header_line()
    }

    pub(super) fn xface_family(&self) -> bool {
        matches!(self.dialect, Dialect::Xface | Dialect::XfaceOld)
    }

    fn parse_header_line(&mut self) -> Result<(), Error> {
        let line = self.src.line();
        let text = match std::str::from_utf8(line) {
            Ok(t) => t,
            Err(e) => {
                let at = e.valid_up_to();
                return Err(Error::Format {
                    pos: self.pos_at(at),
                    kind: FormatError::NotText("the header is not valid UTF-8"),
                });
            }
        };
        let fields: Vec<(usize, &str)> = Tokens::new(line)
            .map(|(i, t)| (i, std::str::from_utf8(t).unwrap_or("")))
            .collect();
        let header_err = |this: &Self, at: usize, kind| Error::Format {
            pos: this.pos_at(at),
            kind,
        };
        if fields.len() < 4 {
            return Err(header_err(
                self,
                0,
                FormatError::HeaderFields {
                    found: fields.len(),
                },
            ));
        }
        let (v_at, version) = fields[0];
        let (fps_at, fps_text) = fields[fields.len() - 2];
        let (n_at, count_text) = fields[fields.len() - 1];
        let name_start = fields[1].0;
        let (last_at, last_tok) = fields[fields.len() - 3];
        let name = text[name_start..last_at + last_tok.len()].to_owned();
        let fps_text = fps_text.to_owned();
        let count_text = count_text.to_owned();
        let version = version.to_owned();

        if !crate::fap::header::is_valid_version(&version) {
            return Err(header_err(self, v_at, FormatError::Version(version)));
        }
        if name.len() > self.opts.limits.max_name_len {
            return Err(self.limit(
                name_start,
                LimitError::NameTooLong {
                    len: name.len(),
                    max: self.opts.limits.max_name_len,
                },
            ));
        }
        if name.bytes().any(number::is_space) {
            if self.detecting {
                self.dialect = Dialect::Greta;
                self.high_level = Some(HighLevelForm::Single);
            } else if self.dialect != Dialect::Greta {
                return Err(header_err(
                    self,
                    name_start,
                    FormatError::NameHasSpaces(name),
                ));
            }
        }
        if self.detecting && version == "2.0" && self.dialect == Dialect::Xface {
            self.dialect = Dialect::Vreng;
            self.high_level = Some(HighLevelForm::Single);
        }
        let fps = match fps_text.parse::<f64>() {
            Ok(v)
                if fps_text.bytes().any(|b| b.is_ascii_digit())
                    && !fps_text
                        .bytes()
                        .any(|b| b.is_ascii_alphabetic() && b != b'e' && b != b'E') =>
            {
                v
            }
            _ => return Err(header_err(self, fps_at, FormatError::Fps(fps_text))),
        };
        if !(fps.is_finite() && fps > 0.0) {
            return Err(header_err(
                self,
                fps_at,
                FormatError::FpsNotPositive(fps_text),
            ));
        }
        let declared = match number::parse_int(count_text.as_bytes()) {
            Int::Value(v) if v < 0 => {
                return Err(header_err(
                    self,
                    n_at,
                    FormatError::NegativeFrameCount(count_text),
                ));
            }
            Int::Value(v) => v.unsigned_abs(),
            Int::Overflow { negative: true } => {
                return Err(header_err(
                    self,
                    n_at,
                    FormatError::NegativeFrameCount(count_text),
                ));
            }
            Int::Overflow { negative: false } => u64::MAX,
            Int::NotAnInteger => {
                return Err(header_err(self, n_at, FormatError::FrameCount(count_text)));
            }
        };
        if declared > self.opts.limits.max_frames {
            return Err(self.limit(
                n_at,
                LimitError::TooManyFrames {
                    what: "the declared frame count",
                    value: count_text,
                    max: self.opts.limits.max_frames,
                },
            ));
        }
        if fps.fract() != 0.0 && self.xface_family() {
            self.warn(fps_at, Warning::FractionalFps(fps, fps.trunc() as i64));
        }
        if version != "2.0" && version != "2.1" {
            self.warn(v_at, Warning::UnusualVersion(version.clone()));
        }
        self.header.version = version;
        self.header.name = name;
        self.header.fps = fps;
        self.header.declared_frames = declared;
        Ok(())
    }
}
