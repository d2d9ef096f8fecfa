//! The encoder: frames in, an `.fba` byte stream out.
//!
//! Frames are grouped: an intra plane, then predicted planes with the same mask. A new group
//! starts at the first frame, wherever the mask changes, every `intra_every` frames if asked,
//! and where a predicted difference would not fit the largest range a group can declare.
//! Predicted values are coded against the previous *reconstructed* value (closed loop), so the
//! error never grows past half a step. For each group the encoder writes the ranges two ways
//! (the defaults where they suffice, or tight ranges for every FAP) and keeps the shorter.
//!
//! A FAP whose reconstruction equals that of its left/right or inner/outer counterpart on
//! every frame of a group is left out of the group's mask, and its FAP group is given
//! `fap_mask_type` 2, so that the decoder copies it back (see [`super::interpolate`]): the
//! decoded stream is the same, with fewer values coded.

use super::arith::{Encoder as Ac, Model};
use super::bits::BitWriter;
use super::error::{EncodeError, WriteError};
use super::interpolate::{self, GroupSet, Interpolation};
use super::syntax::{self, BLEND_MAX, END, EXPRESSION_MAX, MAGIC, PLANE_START, Ranges, VISEME_MAX};
use crate::FapId;
use crate::fap::{Fap1, Fap2, FapMask, Frame};
use crate::tables::groups::{FAP_GROUPS, lip_counterpart, mirror};

/// How to encode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncodeOptions {
    /// `fap_quant`, 1 to 31: every FAP's step is its QP times this.
    pub fap_quant: u8,
    /// An intra plane at least every this many frames (0: only where needed).
    pub intra_every: u32,
    /// The FAPs to keep (others are left out of the stream).
    pub faps: FapMask,
    /// Leave out FAPs the decoder can copy from a counterpart (`fap_mask_type` 2).
    pub interpolate: bool,
}

impl Default for EncodeOptions {
    fn default() -> Self {
        EncodeOptions {
            fap_quant: 1,
            intra_every: 0,
            faps: FapMask::ALL,
            interpolate: true,
        }
    }
}

impl EncodeOptions {
    /// Sets [`EncodeOptions::fap_quant`].
    pub fn fap_quant(mut self, q: u8) -> Self {
        self.fap_quant = q;
        self
    }

    /// Sets [`EncodeOptions::intra_every`].
    pub fn intra_every(mut self, n: u32) -> Self {
        self.intra_every = n;
        self
    }

    /// Sets [`EncodeOptions::faps`].
    pub fn faps(mut self, faps: FapMask) -> Self {
        self.faps = faps;
        self
    }

    /// Sets [`EncodeOptions::interpolate`].
    pub fn interpolate(mut self, on: bool) -> Self {
        self.interpolate = on;
        self
    }
}

/// An encoded stream and what the encoder decided.
#[derive(Clone, Debug, PartialEq)]
pub struct Encoded {
    /// The `.fba` bytes.
    pub bytes: Vec<u8>,
    /// The frame rate the stream carries (the nearest the fields can say).
    pub fps: f64,
    /// Frames coded.
    pub frames: usize,
    /// Intra planes among them.
    pub intra_frames: usize,
}

/// FAP 1 quantised: select1, select2, blend (in steps of `fap_quant`), def.
type Vis = [u32; 4];
/// FAP 2 quantised: select1, intensity1, select2, intensity2 (steps), init_face, def.
type Expr = [u32; 6];

/// One frame as the encoder codes it.
#[derive(Clone, Debug)]
struct Coded {
    skip: u32,
    /// Intra: quantised values; predicted: quantised differences. By FAP slot.
    low: [i64; FapId::COUNT],
    vis: Option<Vis>,
    expr: Option<Expr>,
}

/// A group of pictures: an intra frame and the predicted frames after it.
#[derive(Clone, Debug)]
struct Group {
    /// The FAPs the frames hold.
    mask: FapMask,
    /// The FAPs coded, and the FAP groups whose left-out FAPs the decoder fills in.
    sent: FapMask,
    interpolated: GroupSet,
    /// Bit `k` set: the two FAPs of interpolation pair `k` have had the same reconstruction
    /// on every frame so far (where both are in the mask).
    same: u64,
    frames: Vec<Coded>,
    /// Needed `[max, min]` magnitudes of intra values and predicted differences.
    need_i: [[u32; 2]; FapId::COUNT],
    need_p: [[u32; 2]; FapId::COUNT],
}

fn need(bounds: &mut [u32; 2], v: i64) {
    let m = v.unsigned_abs().min(u64::from(u32::MAX)) as u32;
    if v > 0 {
        bounds[0] = bounds[0].max(m);
    } else {
        bounds[1] = bounds[1].max(m);
    }
}

fn high_level(
    frame: &Frame,
    mask: FapMask,
    quant: u32,
) -> Result<(Option<Vis>, Option<Expr>), EncodeError> {
    let check = |fap: u8, field: &'static str, value: u8, max: u32| {
        if u32::from(value) > max {
            Err(EncodeError::HighLevelField {
                frame: frame.number,
                fap,
                field,
                value,
                max: max as u8,
            })
        } else {
            Ok(u32::from(value))
        }
    };
    let q = |v: u32| syntax::quantize(f64::from(v), f64::from(quant)) as u32;
    let vis = match (mask.contains(FapId::VISEME), frame.viseme) {
        (false, _) | (true, None) => None,
        (true, Some(Fap1::Single(_))) => return Err(EncodeError::SingleHighLevel(frame.number, 1)),
        (true, Some(Fap1::Viseme(v))) => Some([
            check(1, "viseme_select1", v.select1, VISEME_MAX)?,
            check(1, "viseme_select2", v.select2, VISEME_MAX)?,
            q(check(1, "viseme_blend", v.blend, BLEND_MAX)?),
            u32::from(v.def),
        ]),
    };
    let expr = match (mask.contains(FapId::EXPRESSION), frame.expression) {
        (false, _) | (true, None) => None,
        (true, Some(Fap2::Single(_))) => return Err(EncodeError::SingleHighLevel(frame.number, 2)),
        (true, Some(Fap2::Expression(e))) => Some([
            check(2, "expression_select1", e.select1, EXPRESSION_MAX)?,
            q(check(2, "expression_intensity1", e.intensity1, BLEND_MAX)?),
            check(2, "expression_select2", e.select2, EXPRESSION_MAX)?,
            q(check(2, "expression_intensity2", e.intensity2, BLEND_MAX)?),
            u32::from(e.init_face),
            u32::from(e.def),
        ]),
    };
    Ok((vis, expr))
}

/// The most frames a group holds before a new one starts with an intra plane, so that the
/// encoder holds at most this many frames (about 600 bytes each) however long the stream:
/// a group's ranges are declared in its intra plane, so it is written only when it ends.
pub const MAX_GROUP_FRAMES: usize = 4096;

/// Splits frames into groups as they come, quantising in closed loop: each group is given
/// back when the frame after it starts a new one.
struct Planner {
    opts: EncodeOptions,
    quant: u32,
    widest: u32,
    /// The group being filled.
    group: Option<Group>,
    /// The reconstructed quantised values of the previous frame.
    recon: [i64; FapId::COUNT],
    prev_number: Option<u32>,
    /// Frames pushed.
    index: usize,
}

impl Planner {
    fn new(opts: &EncodeOptions) -> Planner {
        let quant = u32::from(opts.fap_quant);
        Planner {
            opts: *opts,
            quant,
            widest: syntax::field_bound(syntax::MAX_RANGE_FIELD, quant),
            group: None,
            recon: [0; FapId::COUNT],
            prev_number: None,
            index: 0,
        }
    }

    /// The group, finished (the FAPs it sends chosen).
    fn close(&self, mut g: Group) -> Group {
        if self.opts.interpolate {
            (g.sent, g.interpolated) = choose_sent(g.mask, g.same);
        }
        g
    }

    /// Adds `frame`; gives back the group it ended, if it starts a new one.
    fn push(&mut self, frame: &Frame) -> Result<Option<Group>, EncodeError> {
        let (opts, quant, widest) = (self.opts, self.quant, self.widest);
        let index = self.index;
        let skip = match self.prev_number {
            None => frame.number,
            Some(p) if frame.number > p => frame.number - p - 1,
            Some(_) => {
                return Err(EncodeError::Order {
                    index,
                    number: frame.number,
                });
            }
        };
        let mask = frame.mask().intersection(opts.faps);
        let (vis, expr) = high_level(frame, mask, quant)?;
        let mut values = [0f64; FapId::COUNT];
        for f in mask.iter().filter(|f| !f.is_high_level()) {
            let v = frame.value_or_zero(f);
            if !v.is_finite() {
                return Err(EncodeError::NotFinite {
                    frame: frame.number,
                    fap: f.number(),
                    value: v,
                });
            }
            values[f.index()] = f64::from(v);
        }
        // Continue the group with a predicted frame, if it can be.
        let mut coded = Coded {
            skip,
            low: [0; FapId::COUNT],
            vis,
            expr,
        };
        let recon = &mut self.recon;
        let predicted = self.group.as_ref().is_some_and(|g| {
            g.mask == mask
                && g.frames.len() < MAX_GROUP_FRAMES
                && (opts.intra_every == 0 || (g.frames.len() as u32) < opts.intra_every)
                && mask.iter().filter(|f| !f.is_high_level()).all(|f| {
                    let s = syntax::step(f, quant);
                    let d = syntax::quantize(values[f.index()] - recon[f.index()] as f64 * s, s);
                    d.unsigned_abs() <= u64::from(widest)
                })
        });
        let mut ended = None;
        if let (true, Some(g)) = (predicted, self.group.as_mut()) {
            for f in mask.iter().filter(|f| !f.is_high_level()) {
                let s = syntax::step(f, quant);
                let d = syntax::quantize(values[f.index()] - recon[f.index()] as f64 * s, s);
                coded.low[f.index()] = d;
                recon[f.index()] += d;
                need(&mut g.need_p[f.index()], d);
            }
            if opts.interpolate {
                g.same &= same_pairs(mask, recon);
            }
            g.frames.push(coded);
        } else {
            let mut g = Group {
                mask,
                sent: mask,
                interpolated: 0,
                same: u64::MAX,
                frames: Vec::new(),
                need_i: [[0; 2]; FapId::COUNT],
                need_p: [[0; 2]; FapId::COUNT],
            };
            let mut next = *recon;
            for f in mask.iter().filter(|f| !f.is_high_level()) {
                let s = syntax::step(f, quant);
                let q = syntax::quantize(values[f.index()], s);
                if q.unsigned_abs() > u64::from(widest) {
                    return Err(EncodeError::OutOfRange {
                        frame: frame.number,
                        fap: f.number(),
                        value: values[f.index()] as f32,
                        limit: f64::from(widest) * s,
                    });
                }
                coded.low[f.index()] = q;
                next[f.index()] = q;
                need(&mut g.need_i[f.index()], q);
            }
            *recon = next;
            if opts.interpolate {
                g.same &= same_pairs(mask, recon);
            }
            g.frames.push(coded);
            ended = self.group.replace(g).map(|g| self.close(g));
        }
        self.prev_number = Some(frame.number);
        self.index += 1;
        Ok(ended)
    }

    /// The last group, finished.
    fn finish(&mut self) -> Option<Group> {
        self.group.take().map(|g| self.close(g))
    }
}

const _: () = assert!(interpolate::PAIRS <= 64, "a pair's bit fits a u64");

/// The interpolation pairs, as bits, whose two FAPs are both in `mask` with different
/// reconstructions (all other bits set). Pairs share their step, so equal quantised values
/// are equal values.
fn same_pairs(mask: FapMask, recon: &[i64; FapId::COUNT]) -> u64 {
    let mut bits = u64::MAX;
    for (k, a, b) in interpolate::pairs() {
        if mask.contains(a) && mask.contains(b) && recon[a.index()] != recon[b.index()] {
            bits &= !(1 << k);
        }
    }
    bits
}

/// The FAPs to code for a group whose frames hold `mask`, and the FAP groups to give
/// `fap_mask_type` 2: FAPs are left out, right sides and outer lips first, wherever the
/// decoder's copies then rebuild exactly `mask`, each copy from a FAP with the same
/// reconstruction on every frame (`same`, by pair).
fn choose_sent(mask: FapMask, same: u64) -> (FapMask, GroupSet) {
    let mut sent = mask;
    let mut groups: GroupSet = 0;
    let low: Vec<FapId> = mask.iter().filter(|f| !f.is_high_level()).collect();
    // Only a FAP whose pair partner has had the same reconstruction all along can be
    // copied from it (directly or through a filled partner): try those alone.
    let copyable = |f: FapId| {
        [mirror(f), lip_counterpart(f)]
            .into_iter()
            .flatten()
            .any(|p| {
                mask.contains(p)
                    && interpolate::pair_index(f, p).is_some_and(|k| same & (1 << k) != 0)
            })
    };
    for &f in low.iter().rev().filter(|f| copyable(**f)) {
        let mut trial = sent;
        trial.remove(f);
        let trial_groups = groups | interpolate::group_bit(f);
        let plan = Interpolation::plan(trial, trial_groups);
        let rebuilt = plan.filled().union(trial) == mask;
        let exact = plan
            .copies()
            .iter()
            .all(|&(t, s)| interpolate::pair_index(t, s).is_some_and(|k| same & (1 << k) != 0));
        if rebuilt && exact {
            sent = trial;
            groups = trial_groups;
        }
    }
    (sent, groups)
}

/// The models of one group's predicted frames (none when it has only its intra frame).
struct Models {
    p_low: Vec<Model>,
    p_vis: Vec<Model>,
    p_expr: Vec<Model>,
}

/// Writes one group with `ranges` (and which of the four new-range flags are set).
fn write_group(
    g: &Group,
    quant: u32,
    rate: (u32, u32, bool),
    ranges: &Ranges,
    flags: [bool; 4],
    out: &mut BitWriter,
) {
    let bq = syntax::blend_max(quant);
    let low_faps: Vec<FapId> = g.sent.iter().filter(|f| !f.is_high_level()).collect();
    let predicted = g.frames.len() > 1;
    // Differences of a FAP 1/2 field run over -limit ..= limit.
    let fields = |fap: FapId, limits: &[u32]| -> Vec<Model> {
        if predicted && g.sent.contains(fap) {
            limits
                .iter()
                .map(|&l| Model::new(2 * l as usize + 1))
                .collect()
        } else {
            Vec::new()
        }
    };
    let mut models = Models {
        p_low: if predicted {
            low_faps
                .iter()
                .map(|f| {
                    let [max, min] = ranges.p[f.index()];
                    Model::new((max + min + 1) as usize)
                })
                .collect()
        } else {
            Vec::new()
        },
        p_vis: fields(FapId::VISEME, &[VISEME_MAX, VISEME_MAX, bq]),
        p_expr: fields(FapId::EXPRESSION, &[EXPRESSION_MAX, bq, EXPRESSION_MAX, bq]),
    };
    let mut prev_vis: Option<Vis> = None;
    let mut prev_expr: Option<Expr> = None;
    for (k, c) in g.frames.iter().enumerate() {
        let intra = k == 0;
        if intra {
            out.start_code(PLANE_START);
        }
        out.bit(intra);
        out.bits(1, 2); // fba_object_mask: FAPs
        if intra {
            out.bit(true); // is_frame_rate
            out.bits(rate.0, 8);
            out.bits(rate.1, 4);
            out.bit(rate.2);
            out.bit(false); // is_time_code
        }
        write_skip(out, c.skip);
        if intra {
            out.bits(quant, 5);
            for group in &FAP_GROUPS {
                out.bit(true); // marker
                let faps: Vec<FapId> = group.faps().collect();
                let present = faps.iter().filter(|f| g.sent.contains(**f)).count();
                let fills = g.interpolated & (1 << (group.number - 1)) != 0;
                if present == 0 && !fills {
                    out.bits(0, 2);
                } else if present == faps.len() {
                    out.bits(3, 2);
                } else {
                    out.bits(if fills { 2 } else { 1 }, 2);
                    for f in &faps {
                        out.bit(g.sent.contains(*f));
                    }
                }
            }
            out.bit(false); // gender
            out.bit(false); // coding_type: predictive
            for f in flags {
                out.bit(f);
            }
            for (n, set) in flags.iter().enumerate() {
                if !set {
                    continue;
                }
                let bounds = if n < 2 { &ranges.i } else { &ranges.p };
                for (f, marker) in syntax::range_walk() {
                    if marker {
                        out.bit(true);
                    }
                    if g.sent.contains(f) {
                        let b = bounds[f.index()][n % 2];
                        let v = syntax::field_for(b, quant).unwrap_or(syntax::MAX_RANGE_FIELD);
                        out.bits(v, 5);
                    }
                }
            }
        }
        if let Some(v) = c.vis {
            let mut e = Ac::new();
            if intra {
                e.encode_uniform(out, v[0] as usize, VISEME_MAX as usize + 1);
                e.encode_uniform(out, v[1] as usize, VISEME_MAX as usize + 1);
                e.encode_uniform(out, v[2] as usize, bq as usize + 1);
            } else {
                let p = prev_vis.unwrap_or(v);
                let offsets = [VISEME_MAX, VISEME_MAX, bq];
                for i in 0..3 {
                    let d = i64::from(v[i]) - i64::from(p[i]) + i64::from(offsets[i]);
                    e.encode(out, &mut models.p_vis[i], d as usize);
                }
            }
            e.flush(out);
            out.bit(v[3] == 1);
            prev_vis = Some(v);
        }
        if let Some(x) = c.expr {
            let mut e = Ac::new();
            let limits = [EXPRESSION_MAX, bq, EXPRESSION_MAX, bq];
            if intra {
                for i in 0..4 {
                    e.encode_uniform(out, x[i] as usize, limits[i] as usize + 1);
                }
            } else {
                let p = prev_expr.unwrap_or(x);
                for i in 0..4 {
                    let d = i64::from(x[i]) - i64::from(p[i]) + i64::from(limits[i]);
                    e.encode(out, &mut models.p_expr[i], d as usize);
                }
            }
            e.flush(out);
            out.bit(x[4] == 1);
            out.bit(x[5] == 1);
            prev_expr = Some(x);
        }
        if !low_faps.is_empty() {
            let mut e = Ac::new();
            for (j, f) in low_faps.iter().enumerate() {
                let v = c.low[f.index()];
                if intra {
                    let [max, min] = ranges.i[f.index()];
                    e.encode_uniform(out, (v + i64::from(min)) as usize, (max + min + 1) as usize);
                } else {
                    let min = ranges.p[f.index()][1];
                    e.encode(out, &mut models.p_low[j], (v + i64::from(min)) as usize);
                }
            }
            e.flush(out);
        }
    }
}

fn write_skip(out: &mut BitWriter, skip: u32) {
    if skip == 0 {
        out.bit(false);
        return;
    }
    out.bit(true);
    let mut rest = skip;
    loop {
        let chunk = rest.min(15);
        out.bits(chunk, 4);
        rest -= chunk;
        if chunk < 15 {
            break;
        }
    }
}

/// The ranges and flags for a group: `tight` gives every masked FAP the smallest range its
/// values need; otherwise the defaults stay where they are wide enough.
fn ranges_for(g: &Group, quant: u32, tight: bool) -> (Ranges, [bool; 4]) {
    let defaults = Ranges::defaults(quant);
    let mut r = defaults;
    let mut flags = [tight; 4];
    let low: Vec<FapId> = g.sent.iter().filter(|f| !f.is_high_level()).collect();
    if !tight {
        for f in &low {
            let k = f.index();
            for side in 0..2 {
                flags[side] |= g.need_i[k][side] > defaults.i[k][side];
                flags[2 + side] |= g.need_p[k][side] > defaults.p[k][side];
            }
        }
    }
    for f in &low {
        let k = f.index();
        for side in 0..2 {
            if flags[side] {
                let v =
                    syntax::field_for(g.need_i[k][side], quant).unwrap_or(syntax::MAX_RANGE_FIELD);
                r.i[k][side] = syntax::field_bound(v, quant);
            }
            if flags[2 + side] {
                let v =
                    syntax::field_for(g.need_p[k][side], quant).unwrap_or(syntax::MAX_RANGE_FIELD);
                r.p[k][side] = syntax::field_bound(v, quant);
            }
        }
    }
    (r, flags)
}

/// One group's bytes: the shorter of its two codings (default or tight ranges).
fn best_coding(g: &Group, quant: u32, rate: (u32, u32, bool)) -> Vec<u8> {
    let mut best: Option<Vec<u8>> = None;
    for tight in [false, true] {
        let (ranges, flags) = ranges_for(g, quant, tight);
        let mut w = BitWriter::new();
        write_group(g, quant, rate, &ranges, flags, &mut w);
        let b = w.into_bytes();
        if best.as_ref().is_none_or(|x| b.len() < x.len()) {
            best = Some(b);
        }
    }
    best.unwrap_or_default()
}

/// Encodes frames one at a time into a writer, holding at most one group of pictures
/// ([`MAX_GROUP_FRAMES`] frames), so that a stream of any length is encoded in bounded
/// memory; [`encode`] is this into a `Vec`.
///
/// ```
/// use fap_format::fap::Frame;
/// use fap_format::{FapId, fba};
/// let mut e = fba::Encoder::new(Vec::new(), 25.0, &fba::EncodeOptions::default())?;
/// let mut f = Frame::new(0);
/// f.set(FapId::OPEN_JAW, 100.0).expect("a low-level FAP");
/// e.write_frame(&f)?;
/// let (bytes, summary) = e.finish()?;
/// assert!(bytes.starts_with(&fba::MAGIC));
/// assert_eq!(summary.frames, 1);
/// # Ok::<(), fba::WriteError>(())
/// ```
pub struct Encoder<W: std::io::Write> {
    out: W,
    planner: Planner,
    quant: u32,
    rate: (u32, u32, bool),
    frames: usize,
    intra_frames: usize,
}

/// What [`Encoder::finish`] wrote.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// The frame rate the stream carries (the nearest the fields can say).
    pub fps: f64,
    /// Frames coded.
    pub frames: usize,
    /// Intra planes among them.
    pub intra_frames: usize,
}

impl<W: std::io::Write> Encoder<W> {
    /// Starts a stream at `fps` into `out` (its start code is written).
    ///
    /// # Errors
    /// Bad options ([`EncodeError::Quant`], [`EncodeError::FrameRate`]), or writing fails.
    pub fn new(mut out: W, fps: f64, opts: &EncodeOptions) -> Result<Encoder<W>, WriteError> {
        if !(1..=31).contains(&opts.fap_quant) {
            return Err(EncodeError::Quant(u32::from(opts.fap_quant)).into());
        }
        let rate = syntax::rate_fields(fps).ok_or(EncodeError::FrameRate(fps))?;
        out.write_all(&MAGIC)?;
        Ok(Encoder {
            out,
            planner: Planner::new(opts),
            quant: u32::from(opts.fap_quant),
            rate,
            frames: 0,
            intra_frames: 0,
        })
    }

    /// The frame rate the stream carries (the nearest the fields can say).
    pub fn fps(&self) -> f64 {
        syntax::rate_of(self.rate.0, self.rate.1, self.rate.2)
    }

    fn write(&mut self, g: &Group) -> Result<(), WriteError> {
        self.out.write_all(&best_coding(g, self.quant, self.rate))?;
        self.intra_frames += 1;
        Ok(())
    }

    /// Adds a frame (frames must come in increasing order of number).
    ///
    /// # Errors
    /// See [`EncodeError`]; writing fails.
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), WriteError> {
        if let Some(g) = self.planner.push(frame)? {
            self.write(&g)?;
        }
        self.frames += 1;
        Ok(())
    }

    /// Writes the last group and the end code, and gives back the writer.
    ///
    /// # Errors
    /// Writing fails.
    pub fn finish(mut self) -> Result<(W, Summary), WriteError> {
        if let Some(g) = self.planner.finish() {
            self.write(&g)?;
        }
        self.out.write_all(&[0, 0, 1, END])?;
        self.out.flush()?;
        let summary = Summary {
            fps: self.fps(),
            frames: self.frames,
            intra_frames: self.intra_frames,
        };
        Ok((self.out, summary))
    }
}

/// Encodes `frames` at `fps`.
///
/// # Errors
/// See [`EncodeError`]: bad options, frames out of order, FAP 1/2 in a one-number form, or a
/// value beyond the widest range a stream can declare.
pub fn encode(frames: &[Frame], fps: f64, opts: &EncodeOptions) -> Result<Encoded, EncodeError> {
    if !(1..=31).contains(&opts.fap_quant) {
        return Err(EncodeError::Quant(u32::from(opts.fap_quant)));
    }
    let quant = u32::from(opts.fap_quant);
    let rate = syntax::rate_fields(fps).ok_or(EncodeError::FrameRate(fps))?;
    let mut planner = Planner::new(opts);
    let mut bytes = MAGIC.to_vec();
    let mut intra_frames = 0;
    for f in frames {
        if let Some(g) = planner.push(f)? {
            bytes.extend(best_coding(&g, quant, rate));
            intra_frames += 1;
        }
    }
    if let Some(g) = planner.finish() {
        bytes.extend(best_coding(&g, quant, rate));
        intra_frames += 1;
    }
    bytes.extend([0, 0, 1, END]);
    Ok(Encoded {
        bytes,
        fps: syntax::rate_of(rate.0, rate.1, rate.2),
        frames: frames.len(),
        intra_frames,
    })
}
