//! Mask lines: which FAPs a frame sets (68 or 69 entries, by dialect).

use std::io::BufRead;

use super::{HighLevelForm, Reader, lossy};
use crate::fap::dialect::Dialect;
use crate::fap::error::{Error, FormatError, Warning};
use crate::fap::frame::{FapMask, Frame};
use crate::fap::number::{self, Int, Tokens};
use crate::tables::faps::FapId;

impl<R: BufRead> Reader<R> {
    /// Parses the current line as a mask. `Ok(None)` when it is invalid (lenient mode).
    pub(super) fn parse_mask(&mut self, frame: &mut Frame) -> Result<Option<FapMask>, Error> {
        frame.viseme = None;
        frame.expression = None;
        // Fast paths: the same line as the last canonical mask, or the canonical layout
        // every known writer produces.
        let line = self.src.line();
        if !self.last_mask_line.is_empty() && line == &self.last_mask_line[..] {
            return Ok(Some(self.last_mask));
        }
        let n = self.dialect.mask_len();
        if let Some(bits) = number::canonical_mask(line, n)
            && bits >> FapId::COUNT == 0
        {
            let mask = FapMask::from_bits(bits);
            self.last_mask_line.clear();
            self.last_mask_line.extend_from_slice(line);
            self.last_mask = mask;
            return Ok(Some(mask));
        }
        let line = self.src.line();
        let mut mask = FapMask::EMPTY;
        let mut count = 0usize;
        let mut bad: Option<(usize, FormatError)> = None;
        let mut not_binary: Option<(usize, FapId, i64)> = None;
        let mut spare: Option<(usize, String)> = None;
        for (at, tok) in Tokens::new(line) {
            count += 1;
            // Fast path: "0" and "1".
            let value = match tok {
                b"0" => 0,
                b"1" => 1,
                _ => match number::parse_int(tok) {
                    Int::Value(v) => v,
                    _ => {
                        if bad.is_none() {
                            let fap = FapId::new(u8::try_from(count).unwrap_or(u8::MAX))
                                .unwrap_or(FapId::from_index(FapId::COUNT - 1));
                            bad = Some((
                                at,
                                FormatError::MaskToken {
                                    slot: count,
                                    fap,
                                    token: lossy(tok),
                                },
                            ));
                        }
                        continue;
                    }
                },
            };
            if count > FapId::COUNT {
                if count == 69 && value != 0 {
                    spare = Some((at, lossy(tok)));
                }
                continue;
            }
            if value != 0 {
                let fap = FapId::from_index(count - 1);
                mask.insert(fap);
                if value != 1 && not_binary.is_none() {
                    not_binary = Some((at, fap, value));
                }
            }
        }
        if let Some((at, kind)) = bad {
            self.fail(at, kind)?;
            return Ok(None);
        }
        let expected = self.dialect.mask_len();
        if count != expected {
            if self.detecting && count == 69 && self.seen.len() == 0 {
                self.last_mask_line.clear();
                self.dialect = Dialect::Greta;
                self.high_level = Some(HighLevelForm::Single);
            } else {
                let expected = if self.detecting && self.seen.len() == 0 {
                    "68 (69 in Greta files)".to_owned()
                } else {
                    format!("{expected} ({} dialect)", self.dialect)
                };
                self.fail(
                    0,
                    FormatError::MaskLength {
                        found: count,
                        expected,
                    },
                )?;
                return Ok(None);
            }
        }
        if let Some((at, token)) = spare {
            self.fail(at, FormatError::SpareMaskSlot(token))?;
            return Ok(None);
        }
        if let Some((at, fap, value)) = not_binary
            && !self.warned_not_binary
        {
            self.warned_not_binary = true;
            self.warn(at, Warning::MaskNotBinary { fap, value });
        }
        Ok(Some(mask))
    }
}
