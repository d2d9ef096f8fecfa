//! The streaming decoder: any `Read` in, one frame at a time out, in bounded memory.

use std::io::Read;

use super::arith::{Decoder as Ac, Model};
use super::bits::BitReader;
use super::error::{DecodeError, Problem};
use super::interpolate::{GroupSet, Interpolation};
use super::syntax::{
    self, BLEND_MAX, END, EXPRESSION_MAX, MAX_FRAME_NUMBER, OBJECT_START, PLANE_START, Ranges,
    VISEME_MAX,
};
use crate::FapId;
use crate::fap::{ExpressionFields, Fap1, Fap2, FapMask, Frame, VisemeFields};
use crate::tables::groups::FAP_GROUPS;

/// How one masked low-level FAP is coded in a group of pictures.
struct LowSlot {
    /// `FapId::index`.
    index: usize,
    /// Intra values run from `-i_min` over `i_symbols` symbols, predicted differences from
    /// `-p_min` over `p_symbols`.
    i_min: i64,
    i_symbols: usize,
    p_min: i64,
    p_symbols: usize,
    step: f64,
}

/// What the last intra plane set up.
struct Group {
    mask: FapMask,
    /// The masked low-level FAPs, in order, and their mask.
    low: Vec<LowSlot>,
    low_mask: FapMask,
    /// The FAPs the decoder fills in (groups with `fap_mask_type` 2).
    interpolation: Interpolation,
    quant: u32,
    /// One model for each masked low-level FAP, in FAP order, made when first used (an
    /// intra plane alone costs no models).
    p_low: Vec<Option<Model>>,
    /// The models of FAP 1's and FAP 2's predicted fields (by field), made when first used.
    p_vis: Vec<Model>,
    p_expr: Vec<Model>,
}

/// Decodes an `.fba` stream frame by frame.
pub struct Decoder<R> {
    src: BitReader<R>,
    fps: Option<f64>,
    group: Option<Group>,
    /// The previous frame's number (`None` before the first).
    number: Option<u64>,
    /// Reconstructed quantised values of the previous frame, by FAP slot.
    recon: [i64; FapId::COUNT],
    vis: [u32; 4],
    expr: [u32; 6],
    ended: bool,
}

impl<R: Read> Decoder<R> {
    /// Reads the stream's start code.
    ///
    /// # Errors
    /// [`Problem::NotFba`] if the input does not start with 0x000001BA; I/O errors.
    pub fn new(inner: R) -> Result<Decoder<R>, DecodeError> {
        let mut src = BitReader::new(inner);
        if src.start_code()? != Some(OBJECT_START) {
            return Err(DecodeError::at(0, Problem::NotFba));
        }
        Ok(Decoder {
            src,
            fps: None,
            group: None,
            number: None,
            recon: [0; FapId::COUNT],
            vis: [0; 4],
            expr: [0; 6],
            ended: false,
        })
    }

    /// The frame rate, known once the first intra plane is read.
    pub fn fps(&self) -> Option<f64> {
        self.fps
    }

    /// The bit offset the decoder has reached.
    pub fn position(&self) -> u64 {
        self.src.position()
    }

    fn bad<T>(&self, problem: Problem) -> Result<T, DecodeError> {
        Err(DecodeError::at(self.src.position(), problem))
    }

    fn marker(&mut self) -> Result<(), DecodeError> {
        let at = self.src.position();
        if self.src.take_bit()? {
            Ok(())
        } else {
            Err(DecodeError::at(at, Problem::Marker))
        }
    }

    /// The next frame, or `None` after the end code.
    ///
    /// # Errors
    /// Invalid content (with its bit offset), or the input cannot be read.
    pub fn next_frame(&mut self) -> Result<Option<Frame>, DecodeError> {
        if self.ended {
            return Ok(None);
        }
        match self.src.start_code()? {
            Some(END) => {
                self.ended = true;
                return Ok(None);
            }
            Some(PLANE_START) => {}
            Some(other) => return self.bad(Problem::UnexpectedStartCode(other)),
            None => {
                if self.src.at_end_of_input()? {
                    return self.bad(Problem::NoEndCode);
                }
            }
        }
        let plane_at = self.src.position();
        let intra = self.src.take_bit()?;
        let mask = self.src.read(2)?;
        match mask {
            0 => return self.bad(Problem::EmptyPlane),
            1 => {}
            _ => return self.bad(Problem::Baps),
        }
        if intra {
            if self.src.take_bit()? {
                let frame_rate = self.src.read(8)?;
                let seconds = self.src.read(4)?;
                let offset = self.src.take_bit()?;
                if frame_rate == 0 && seconds == 0 {
                    return self.bad(Problem::ZeroFrameRate);
                }
                self.fps = Some(syntax::rate_of(frame_rate, seconds, offset));
            } else if self.fps.is_none() {
                return self.bad(Problem::NoFrameRate);
            }
            if self.src.take_bit()? {
                // time code: hours (5), minutes (6), marker, seconds (6)
                self.src.read(11)?;
                self.marker()?;
                self.src.read(6)?;
            }
        } else if self.group.is_none() {
            return Err(DecodeError::at(plane_at, Problem::PBeforeIntra));
        }
        let skip = self.read_skip()?;
        let number = match self.number {
            None => skip,
            Some(n) => n + 1 + skip,
        };
        if number > MAX_FRAME_NUMBER {
            return self.bad(Problem::TooManySkipped(number));
        }
        self.number = Some(number);
        if intra {
            self.read_intra_header()?;
        }
        let mut frame = Frame::new(number as u32);
        self.read_values(intra, &mut frame)?;
        Ok(Some(frame))
    }

    fn read_skip(&mut self) -> Result<u64, DecodeError> {
        if !self.src.take_bit()? {
            return Ok(0);
        }
        let mut total: u64 = 0;
        loop {
            let chunk = u64::from(self.src.read(4)?);
            total += chunk;
            if total > MAX_FRAME_NUMBER {
                return self.bad(Problem::TooManySkipped(total));
            }
            if chunk < 15 {
                return Ok(total);
            }
        }
    }

    fn read_intra_header(&mut self) -> Result<(), DecodeError> {
        let quant = self.src.read(5)?;
        if quant == 0 {
            return self.bad(Problem::QuantZero);
        }
        let mut mask = FapMask::EMPTY;
        let mut interpolated: GroupSet = 0;
        for group in &FAP_GROUPS {
            self.marker()?;
            match self.src.read(2)? {
                0 => {}
                3 => group.faps().for_each(|f| mask.insert(f)),
                mask_type => {
                    if mask_type == 2 {
                        interpolated |= 1 << (group.number - 1);
                    }
                    for f in group.faps() {
                        if self.src.take_bit()? {
                            mask.insert(f);
                        }
                    }
                }
            }
        }
        let _gender = self.src.take_bit()?;
        if self.src.take_bit()? {
            return self.bad(Problem::Dct);
        }
        let mut flags = [false; 4];
        for f in &mut flags {
            *f = self.src.take_bit()?;
        }
        let mut ranges = Ranges::defaults(quant);
        for (n, set) in flags.iter().enumerate() {
            if !set {
                continue;
            }
            for (f, marker) in syntax::range_walk() {
                if marker {
                    self.marker()?;
                }
                if mask.contains(f) {
                    let v = self.src.read(5)?;
                    let b = syntax::field_bound(v, quant);
                    let bounds = if n < 2 { &mut ranges.i } else { &mut ranges.p };
                    bounds[f.index()][n % 2] = b;
                }
            }
        }
        let mut low_mask = FapMask::EMPTY;
        let low: Vec<LowSlot> = mask
            .iter()
            .filter(|f| !f.is_high_level())
            .map(|f| {
                low_mask.insert(f);
                let k = f.index();
                let ([i_max, i_min], [p_max, p_min]) = (ranges.i[k], ranges.p[k]);
                LowSlot {
                    index: k,
                    i_min: i64::from(i_min),
                    i_symbols: (i_max + i_min + 1) as usize,
                    p_min: i64::from(p_min),
                    p_symbols: (p_max + p_min + 1) as usize,
                    step: syntax::step(f, quant),
                }
            })
            .collect();
        self.group = Some(Group {
            mask,
            p_low: vec![None; low.len()],
            low,
            low_mask,
            interpolation: Interpolation::plan(mask, interpolated),
            quant,
            p_vis: Vec::new(),
            p_expr: Vec::new(),
        });
        Ok(())
    }

    fn read_values(&mut self, intra: bool, frame: &mut Frame) -> Result<(), DecodeError> {
        let Some(g) = self.group.as_mut() else {
            return Err(DecodeError::at(self.src.position(), Problem::PBeforeIntra));
        };
        let src = &mut self.src;
        let quant = g.quant;
        let bq = syntax::blend_max(quant);
        let range_error = |src: &BitReader<R>, fap: u8, value: i64, max: i64| {
            DecodeError::at(
                src.position(),
                Problem::Range {
                    fap,
                    value,
                    min: 0,
                    max,
                },
            )
        };
        if g.mask.contains(FapId::VISEME) {
            let mut ac = Ac::new(src)?;
            let limits = [VISEME_MAX, VISEME_MAX, bq];
            if !intra && g.p_vis.is_empty() {
                g.p_vis = limits.map(difference_model).into();
            }
            for (i, &limit) in limits.iter().enumerate() {
                let v = if intra {
                    ac.decode_uniform(src, limit as usize + 1)? as i64
                } else {
                    let d = ac.decode(src, &mut g.p_vis[i])? as i64 - i64::from(limit);
                    i64::from(self.vis[i]) + d
                };
                if !(0..=i64::from(limit)).contains(&v) {
                    return Err(range_error(src, 1, v, i64::from(limit)));
                }
                self.vis[i] = v as u32;
            }
            ac.finish(src)?;
            self.vis[3] = u32::from(src.take_bit()?);
            frame.viseme = Some(Fap1::Viseme(VisemeFields {
                select1: self.vis[0] as u8,
                select2: self.vis[1] as u8,
                blend: (self.vis[2] * quant).min(BLEND_MAX) as u8,
                def: self.vis[3] == 1,
            }));
        }
        if g.mask.contains(FapId::EXPRESSION) {
            let mut ac = Ac::new(src)?;
            let limits = [EXPRESSION_MAX, bq, EXPRESSION_MAX, bq];
            if !intra && g.p_expr.is_empty() {
                g.p_expr = limits.map(difference_model).into();
            }
            for (i, &limit) in limits.iter().enumerate() {
                let v = if intra {
                    ac.decode_uniform(src, limit as usize + 1)? as i64
                } else {
                    let d = ac.decode(src, &mut g.p_expr[i])? as i64 - i64::from(limit);
                    i64::from(self.expr[i]) + d
                };
                if !(0..=i64::from(limit)).contains(&v) {
                    return Err(range_error(src, 2, v, i64::from(limit)));
                }
                self.expr[i] = v as u32;
            }
            ac.finish(src)?;
            self.expr[4] = u32::from(src.take_bit()?);
            self.expr[5] = u32::from(src.take_bit()?);
            let intensity = |q: u32| (q * quant).min(BLEND_MAX) as u8;
            frame.expression = Some(Fap2::Expression(ExpressionFields {
                select1: self.expr[0] as u8,
                intensity1: intensity(self.expr[1]),
                select2: self.expr[2] as u8,
                intensity2: intensity(self.expr[3]),
                init_face: self.expr[4] == 1,
                def: self.expr[5] == 1,
            }));
        }
        if !g.low.is_empty() {
            let mut ac = Ac::new(src)?;
            for (slot, model) in g.low.iter().zip(&mut g.p_low) {
                let q = if intra {
                    ac.decode_uniform(src, slot.i_symbols)? as i64 - slot.i_min
                } else {
                    let model = model.get_or_insert_with(|| Model::new(slot.p_symbols));
                    self.recon[slot.index] + ac.decode(src, model)? as i64 - slot.p_min
                };
                self.recon[slot.index] = q;
            }
            ac.finish(src)?;
            let recon = &self.recon;
            frame.put_slots(
                g.low_mask,
                g.low
                    .iter()
                    .map(|s| (s.index, (recon[s.index] as f64 * s.step) as f32)),
            );
        }
        g.interpolation.apply(frame);
        Ok(())
    }
}

/// The model of a FAP 1/2 field's differences: `-limit ..= limit`.
fn difference_model(limit: u32) -> Model {
    Model::new(2 * limit as usize + 1)
}

impl<R: Read> Iterator for Decoder<R> {
    type Item = Result<Frame, DecodeError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self.next_frame() {
            Ok(Some(f)) => Some(Ok(f)),
            Ok(None) => None,
            Err(e) => {
                self.ended = true;
                Some(Err(e))
            }
        }
    }
}
