//! Value lines: the values of the FAPs a mask sets (FAP 1 and 2 in their dialect's form),
//! and the checks on each value and frame number.

use std::io::BufRead;

use super::{HighLevelForm, Reader, lossy, nth_token_start};
use crate::fap::dialect::Dialect;
use crate::fap::error::{Error, FormatError, HighLevelField, LimitError, Warning};
use crate::fap::frame::{ExpressionFields, Fap1, Fap2, FapMask, Frame, VisemeFields};
use crate::fap::number::{self, BadValue, Int, Tokens};
use crate::tables::faps::FapId;

impl<R: BufRead> Reader<R> {
    /// Parses the current line as the value line for `mask`. `Ok(false)` when it is invalid
    /// (lenient mode).
    pub(super) fn parse_values(&mut self, frame: &mut Frame, mask: FapMask) -> Result<bool, Error> {
        let line = self.src.take_line();
        let result = self.parse_values_in(&line, frame, mask);
        self.src.restore_line(line);
        result
    }

    fn parse_values_in(
        &mut self,
        line: &[u8],
        frame: &mut Frame,
        mask: FapMask,
    ) -> Result<bool, Error> {
        let has_v = mask.contains(FapId::VISEME);
        let has_e = mask.contains(FapId::EXPRESSION);
        // Fast path: a line of plain integers for a mask without FAP 1/2, in range. Anything
        // else (including every error) goes through the general path below.
        if !(has_v || has_e) {
            let mut ints = [0i32; FapId::COUNT + 2];
            if let Some(count) = number::plain_integers(line, &mut ints)
                && count == mask.len() + 1
                && let Ok(number) = u32::try_from(ints[0])
            {
                let declared = self.header.declared_frames;
                let one_based_ok =
                    self.dialect.allows_one_based_frames() && u64::from(number) == declared;
                if u64::from(number) < declared || one_based_ok {
                    frame.set_all(mask, &ints[1..count]);
                    return self.accept_frame(line, frame, number, one_based_ok);
                }
            }
        }
        let found = number::count_tokens(line).saturating_sub(1);
        let low = mask.len() - usize::from(has_v) - usize::from(has_e);
        let compound = low + if has_v { 4 } else { 0 } + if has_e { 6 } else { 0 };
        let single = low + usize::from(has_v) + usize::from(has_e);
        let form = match self.high_level {
            _ if !(has_v || has_e) => HighLevelForm::Single,
            Some(form) if !self.detecting => form,
            _ => {
                // Decide from this line (auto-detection; single and compound differ here).
                if found == compound {
                    HighLevelForm::Compound
                } else if found == single {
                    HighLevelForm::Single
                } else {
                    self.high_level.unwrap_or(HighLevelForm::Compound)
                }
            }
        };
        let expected = if form == HighLevelForm::Compound {
            compound
        } else {
            single
        };
        if found != expected {
            let detail = if (has_v || has_e) && found == single && form == HighLevelForm::Compound {
                " (it fits FAP 1/2 written as one number each: try --dialect xface-old)".to_owned()
            } else if (has_v || has_e) && found == compound && form == HighLevelForm::Single {
                " (it fits FAP 1/2 written as 4 and 6 numbers: try --dialect xface)".to_owned()
            } else if found < expected {
                " (a short line: Xface would take the missing values from the next line)".to_owned()
            } else {
                " (a long line: Xface would read the extra values as the next mask)".to_owned()
            };
            let at = if found > expected {
                nth_token_start(line, expected + 1)
            } else {
                line.len()
            };
            self.fail_in(
                line,
                at,
                FormatError::ValueCount {
                    expected,
                    found,
                    detail,
                },
            )?;
            return Ok(false);
        }
        if (has_v || has_e) && self.detecting {
            // The first frame with FAP 1/2 settles the dialect.
            if form == HighLevelForm::Single && self.dialect == Dialect::Xface {
                self.dialect = Dialect::XfaceOld;
            }
            self.high_level = Some(form);
            self.detecting = false;
        }

        let line_len = line.len();
        let mut toks = Tokens::new(line);
        let (num_at, num_tok) = toks.next().unwrap_or((line_len, b""));
        let number = match number::parse_int(num_tok) {
            Int::Value(v) if v < 0 => {
                let kind = FormatError::NegativeFrameNumber(lossy(num_tok));
                self.fail_in(line, num_at, kind)?;
                return Ok(false);
            }
            Int::Value(v) => v.unsigned_abs(),
            Int::Overflow { negative: false } => u64::MAX,
            Int::Overflow { negative: true } => {
                let kind = FormatError::NegativeFrameNumber(lossy(num_tok));
                self.fail_in(line, num_at, kind)?;
                return Ok(false);
            }
            Int::NotAnInteger => {
                let kind = FormatError::FrameNumber(lossy(num_tok));
                self.fail_in(line, num_at, kind)?;
                return Ok(false);
            }
        };
        let declared = self.header.declared_frames;
        let one_based_ok = self.dialect.allows_one_based_frames() && number == declared;
        if number >= declared && !one_based_ok {
            let hint = if number == declared && number > 0 {
                "; VREng numbers frames from 1: try --dialect vreng"
            } else {
                ""
            };
            self.fail_in(
                line,
                num_at,
                FormatError::FrameOutOfRange {
                    number,
                    written: lossy(num_tok),
                    declared,
                    hint,
                },
            )?;
            return Ok(false);
        }
        // number <= declared <= max_frames; with limits above u32::MAX it may still not fit.
        let Ok(number) = u32::try_from(number) else {
            return Err(self.limit_in(
                line,
                num_at,
                LimitError::TooManyFrames {
                    what: "frame number",
                    value: lossy(num_tok),
                    max: u64::from(u32::MAX),
                },
            ));
        };

        let mut values_ok = true;
        for fap in mask.iter() {
            match fap.number() {
                1 => match form {
                    HighLevelForm::Compound => {
                        let s1 = self.field(line, &mut toks, HighLevelField::VisemeSelect1)?;
                        let s2 = self.field(line, &mut toks, HighLevelField::VisemeSelect2)?;
                        let blend = self.field(line, &mut toks, HighLevelField::VisemeBlend)?;
                        let def = self.field(line, &mut toks, HighLevelField::VisemeDef)?;
                        match (s1, s2, blend, def) {
                            (Some(select1), Some(select2), Some(blend), Some(def)) => {
                                frame.viseme = Some(Fap1::Viseme(VisemeFields::from_fields([
                                    select1, select2, blend, def,
                                ])));
                            }
                            _ => values_ok = false,
                        }
                    }
                    HighLevelForm::Single => match self.value(line, &mut toks, fap)? {
                        Some(v) => frame.viseme = Some(Fap1::Single(v)),
                        None => values_ok = false,
                    },
                },
                2 => match form {
                    HighLevelForm::Compound => {
                        let mut f = [0u8; 6];
                        let fields = [
                            HighLevelField::ExpressionSelect1,
                            HighLevelField::ExpressionIntensity1,
                            HighLevelField::ExpressionSelect2,
                            HighLevelField::ExpressionIntensity2,
                            HighLevelField::InitFace,
                            HighLevelField::ExpressionDef,
                        ];
                        let mut all = true;
                        for (slot, field) in f.iter_mut().zip(fields) {
                            match self.field(line, &mut toks, field)? {
                                Some(v) => *slot = v,
                                None => all = false,
                            }
                        }
                        if all {
                            frame.expression =
                                Some(Fap2::Expression(ExpressionFields::from_fields(f)));
                        } else {
                            values_ok = false;
                        }
                    }
                    HighLevelForm::Single => match self.value(line, &mut toks, fap)? {
                        Some(v) => frame.expression = Some(Fap2::Single(v)),
                        None => values_ok = false,
                    },
                },
                _ => match self.value(line, &mut toks, fap)? {
                    Some(v) => frame.put(fap, v),
                    None => values_ok = false,
                },
            }
        }
        if !values_ok {
            return Ok(false);
        }

        self.accept_frame(line, frame, number, one_based_ok)
    }

    /// The checks that involve earlier frames, then the frame is read.
    fn accept_frame(
        &mut self,
        line: &[u8],
        frame: &mut Frame,
        number: u32,
        one_based_ok: bool,
    ) -> Result<bool, Error> {
        let num_at = || nth_token_start(line, 0);
        if !self.seen.insert(number) {
            self.fail_in(line, num_at(), FormatError::RepeatedFrame { number })?;
            return Ok(false);
        }
        if let Some(prev) = self.last_number
            && number < prev
        {
            self.warn_in(
                line,
                num_at(),
                Warning::OutOfOrder {
                    number,
                    previous: prev,
                },
            );
        }
        if one_based_ok && self.dialect != Dialect::Vreng {
            self.warn_in(line, num_at(), Warning::OneBasedFrames(u64::from(number)));
        }
        self.last_number = Some(number);
        frame.number = number;
        Ok(true)
    }

    /// Reads one low-level (or single-token FAP 1/2) value. `Ok(None)` if invalid (lenient).
    fn value<'a>(
        &mut self,
        line: &[u8],
        toks: &mut impl Iterator<Item = (usize, &'a [u8])>,
        fap: FapId,
    ) -> Result<Option<f32>, Error> {
        let Some((at, tok)) = toks.next() else {
            return Ok(None);
        };
        match number::parse_value(tok) {
            Ok(v) => {
                if self.dialect == Dialect::Greta && v.fract() != 0.0 {
                    self.warn_in(line, at, Warning::FractionInGreta { fap, value: v });
                }
                Ok(Some(v))
            }
            Err(BadValue::NotNumber) => {
                self.fail_in(
                    line,
                    at,
                    FormatError::Value {
                        fap,
                        token: lossy(tok),
                    },
                )?;
                Ok(None)
            }
            Err(BadValue::NonFinite) => {
                self.fail_in(
                    line,
                    at,
                    FormatError::NonFinite {
                        fap,
                        token: lossy(tok),
                    },
                )?;
                Ok(None)
            }
        }
    }

    /// Reads one FAP 1/2 field. `Ok(None)` if invalid (lenient).
    fn field<'a>(
        &mut self,
        line: &[u8],
        toks: &mut impl Iterator<Item = (usize, &'a [u8])>,
        field: HighLevelField,
    ) -> Result<Option<u8>, Error> {
        let Some((at, tok)) = toks.next() else {
            return Ok(None);
        };
        match number::parse_int(tok) {
            Int::Value(v) if (0..=i64::from(field.max())).contains(&v) => Ok(u8::try_from(v).ok()),
            _ => {
                self.fail_in(
                    line,
                    at,
                    FormatError::HighLevel {
                        field,
                        token: lossy(tok),
                    },
                )?;
                Ok(None)
            }
        }
    }
}
