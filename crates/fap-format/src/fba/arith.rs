//! The 16-bit adaptive arithmetic coder (integer, with pending bits; Witten, Neal and Cleary's
//! scheme, the one the public FBA codec uses): `top` 65535, quarter points 16384, 32768 and
//! 49152. Each parameter has its own adaptive frequency model: counts start at 1 for every
//! symbol of its range, a count grows by 1 each time its symbol is coded, and every count is
//! halved (rounding up) when the total reaches [`MAX_TOTAL`].
//!
//! A coded segment ends with a flush: the pending bits and two more. The decoder holds 16
//! bits of value and peeks further ahead, 32 bits at a time; at the end of a segment it
//! consumes exactly the encoder's bits (its renormalisation steps plus two), so the raw
//! fields after a flush are read from the right place.

use std::io::Read;

use super::bits::{BitReader, BitWriter};
use super::error::{DecodeError, Problem};

const TOP: u32 = 65_535;
const FIRST_QUARTER: u32 = 16_384;
const HALF: u32 = 32_768;
const THIRD_QUARTER: u32 = 49_152;

/// The total count at which a model's counts are halved.
pub const MAX_TOTAL: u32 = 16_383;

/// The most symbols a model may have (a total of 1 per symbol must stay under
/// [`MAX_TOTAL`]).
pub const MAX_SYMBOLS: usize = MAX_TOTAL as usize - 1;

/// `⌈2^46 / d⌉` for every total `d` a model can have (1 ≤ d < [`MAX_TOTAL`]; slot 0 unused):
/// see [`div_total`].
static RECIPROCALS: [u64; MAX_TOTAL as usize] = reciprocals();

const RECIPROCAL_SHIFT: u32 = 46;

const fn reciprocals() -> [u64; MAX_TOTAL as usize] {
    let mut table = [0u64; MAX_TOTAL as usize];
    let mut d = 1;
    while d < table.len() {
        table[d] = (1u64 << RECIPROCAL_SHIFT).div_ceil(d as u64);
        d += 1;
    }
    table
}

/// `x / total`, exactly, by a multiplication (the coder's two divisions a symbol by the
/// model's total). With `c = ⌈2^46 / total⌉`, `c · total = 2^46 + e` where `e < total`, so
/// `x · c / 2^46 = x / total + x · e / (total · 2^46)`, and for `x < 2^32`, `total < 2^14`
/// the extra term is below `1 / total`: it never reaches the next integer.
#[inline]
fn div_total(x: u32, total: u32) -> u32 {
    let c = RECIPROCALS[total as usize];
    ((u128::from(x) * u128::from(c)) >> RECIPROCAL_SHIFT) as u32
}

/// An adaptive frequency model over `0..n`, with a Fenwick tree for cumulative counts.
///
/// The tree spans a power of two of symbols (those past `n` count 0), so that a lookup
/// descends it in a fixed number of halvings, each landing inside it.
#[derive(Clone, Debug)]
pub struct Model {
    counts: Vec<u32>,
    /// Node `k` (1-based) sums the counts of symbols `k - lowbit(k) .. k`; `tree[0]` unused.
    tree: Vec<u32>,
    total: u32,
}

impl Model {
    /// A uniform model over `n` symbols (1 ≤ n ≤ [`MAX_SYMBOLS`]; clamped).
    pub fn new(n: usize) -> Model {
        let n = n.clamp(1, MAX_SYMBOLS);
        // With every count 1, each node holds how many real symbols its range covers.
        let span = n.next_power_of_two();
        let mut tree = vec![0u32; span + 1];
        for (k, node) in tree.iter_mut().enumerate().skip(1) {
            let low = k & k.wrapping_neg();
            *node = if k <= n {
                low
            } else {
                n.saturating_sub(k - low)
            } as u32;
        }
        Model {
            counts: vec![1; n],
            tree,
            total: n as u32,
        }
    }

    /// The number of symbols.
    #[allow(clippy::len_without_is_empty)]
    pub fn len(&self) -> usize {
        self.counts.len()
    }

    fn rebuild(&mut self) {
        self.tree.iter_mut().for_each(|t| *t = 0);
        for (i, &c) in self.counts.iter().enumerate() {
            let mut k = i + 1;
            while k < self.tree.len() {
                self.tree[k] += c;
                k += k & k.wrapping_neg();
            }
        }
        self.total = self.counts.iter().sum();
    }

    /// The sum of the counts of symbols below `s`.
    fn below(&self, s: usize) -> u32 {
        let mut k = s;
        let mut sum = 0;
        while k > 0 {
            sum += self.tree[k];
            k &= k - 1;
        }
        sum
    }

    /// The symbol whose cumulative interval holds `target` (< total), and the sum of the
    /// counts below it, in one descent of the tree.
    #[inline]
    fn find(&self, target: u32) -> (usize, u32) {
        let mut pos = 0;
        let mut rest = target;
        // The tree has a power of two plus one nodes: every `pos + step` is inside it.
        // The top node holds the total, above any target: start below it.
        let mut step = (self.tree.len() - 1) >> 1;
        while step > 0 {
            let t = self.tree[pos + step];
            // A branch: the models are peaked, so descents mostly take the same path, which
            // the processor predicts (a branch-free select measured 1.4 times slower).
            if t <= rest {
                pos += step;
                rest -= t;
            }
            step >>= 1;
        }
        (pos, target - rest)
    }

    #[inline]
    fn update(&mut self, s: usize) {
        self.counts[s] += 1;
        self.total += 1;
        let mut k = s + 1;
        while k < self.tree.len() {
            self.tree[k] += 1;
            k += k & k.wrapping_neg();
        }
        if self.total >= MAX_TOTAL {
            for c in &mut self.counts {
                *c = c.div_ceil(2);
            }
            self.rebuild();
        }
    }
}

/// Encodes symbols into a [`BitWriter`].
#[derive(Debug)]
pub struct Encoder {
    low: u32,
    high: u32,
    pending: u32,
}

impl Default for Encoder {
    fn default() -> Self {
        Encoder::new()
    }
}

impl Encoder {
    /// A coder at the start of a segment.
    pub fn new() -> Encoder {
        Encoder {
            low: 0,
            high: TOP,
            pending: 0,
        }
    }

    fn emit(&mut self, out: &mut BitWriter, bit: bool) {
        out.bit(bit);
        for _ in 0..self.pending {
            out.bit(!bit);
        }
        self.pending = 0;
    }

    /// Codes `symbol` (clamped into the model's range) and updates the model. The one
    /// symbol of a one-symbol model is certain: coding it would narrow nothing and write
    /// no bits, so it is skipped (and so is the model's update, which nothing reads).
    pub fn encode(&mut self, out: &mut BitWriter, model: &mut Model, symbol: usize) {
        if model.len() == 1 {
            return;
        }
        let s = symbol.min(model.len() - 1);
        let lo = model.below(s);
        let hi = lo + model.counts[s];
        self.narrow(out, lo, hi, model.total);
        model.update(s);
    }

    /// Codes `symbol` of a fresh uniform model over `n` symbols (what a new [`Model`] codes
    /// first), without building one.
    pub fn encode_uniform(&mut self, out: &mut BitWriter, symbol: usize, n: usize) {
        let n = n.clamp(1, MAX_SYMBOLS) as u32;
        if n == 1 {
            return;
        }
        let s = (symbol as u32).min(n - 1);
        self.narrow(out, s, s + 1, n);
    }

    fn narrow(&mut self, out: &mut BitWriter, lo: u32, hi: u32, total: u32) {
        let range = self.high - self.low + 1;
        self.high = self.low + div_total(range * hi, total) - 1;
        self.low += div_total(range * lo, total);
        loop {
            if self.high < HALF {
                self.emit(out, false);
            } else if self.low >= HALF {
                self.emit(out, true);
                self.low -= HALF;
                self.high -= HALF;
            } else if self.low >= FIRST_QUARTER && self.high < THIRD_QUARTER {
                self.pending += 1;
                self.low -= FIRST_QUARTER;
                self.high -= FIRST_QUARTER;
            } else {
                break;
            }
            self.low <<= 1;
            self.high = (self.high << 1) | 1;
        }
    }

    /// Ends the segment: the pending bits and two more.
    pub fn flush(mut self, out: &mut BitWriter) {
        self.pending += 1;
        let bit = self.low >= FIRST_QUARTER;
        self.emit(out, bit);
    }
}

/// Renormalises `low ..= high` (16-bit, `low ≤ high`) all steps at once: how many steps,
/// whether the last were pending steps (then the top bit of every shifted value, `value`'s
/// too, is flipped), and the new bounds.
///
/// While the top bits of `low` and `high` agree, each step drops that bit (the encoder's 0
/// and 1 steps): `k` steps. Their top bits then differ, and while `low` reads 01… and
/// `high` 10…, each step drops the second bit and flips the first (the encoder's pending
/// steps): `m` steps, after which neither kind applies.
#[inline]
fn renormalise(low: u32, high: u32) -> (u32, bool, u32, u32) {
    let k = ((low ^ high) << 16).leading_zeros().min(16);
    let (low, high) = shifted(low, high, k);
    let m = ((low & !high & 0x7fff) << 17).leading_ones();
    let (mut low, mut high) = shifted(low, high, m);
    if m > 0 {
        low ^= HALF;
        high ^= HALF;
    }
    (k + m, m > 0, low, high)
}

/// `low` and `high` (16-bit) shifted left by `n` (≤ 16), `high` filled with ones.
#[inline]
fn shifted(low: u32, high: u32, n: u32) -> (u32, u32) {
    let ones = (1u32 << n) - 1;
    ((low << n) & TOP, ((high << n) | ones) & TOP)
}

/// Decodes symbols from a [`BitReader`].
#[derive(Debug)]
pub struct Decoder {
    low: u32,
    high: u32,
    value: u32,
    /// Renormalisation steps so far: the bits consumed before the 16 looked ahead.
    steps: usize,
    /// Bits read ahead of `value`: `fetched` bits past the first 16 have been peeked so
    /// far, and the low `fetched - steps` bits of `window` come next.
    window: u64,
    fetched: usize,
    start: u64,
}

impl Decoder {
    /// Starts a segment at the reader's position (looks 16 bits ahead, consumes nothing).
    ///
    /// # Errors
    /// The input cannot be read.
    pub fn new<R: Read>(src: &mut BitReader<R>) -> Result<Decoder, DecodeError> {
        let value = src.peek_bits(0, 16)?;
        Ok(Decoder {
            low: 0,
            high: TOP,
            value,
            steps: 0,
            window: 0,
            fetched: 0,
            start: src.position(),
        })
    }

    /// The next `n` (≤ 31) bits after `value`, peeked 32 at a time; the caller counts
    /// them into `steps`.
    #[inline(always)]
    fn next_bits<R: Read>(&mut self, src: &mut BitReader<R>, n: u32) -> Result<u32, DecodeError> {
        if n as usize > self.fetched - self.steps {
            self.refill(src)?;
        }
        let rest = self.fetched - self.steps - n as usize;
        let mask = (1u64 << n) - 1;
        Ok(((self.window >> rest) & mask) as u32)
    }

    /// Decodes one symbol of a fresh uniform model over `n` symbols.
    ///
    /// # Errors
    /// [`Problem::Corrupt`] when the bits are not a code of this model.
    pub fn decode_uniform<R: Read>(
        &mut self,
        src: &mut BitReader<R>,
        n: usize,
    ) -> Result<usize, DecodeError> {
        let n = n.clamp(1, MAX_SYMBOLS) as u32;
        if n == 1 {
            return Ok(0);
        }
        let target = self.target(n)?;
        self.narrow(src, target, target + 1, n)?;
        Ok(target as usize)
    }

    /// Peeks 32 more bits into the window (out of line: once every few symbols).
    #[inline(never)]
    fn refill<R: Read>(&mut self, src: &mut BitReader<R>) -> Result<(), DecodeError> {
        let more = src.peek_bits(16 + self.fetched, 32)?;
        self.window = (self.window << 32) | u64::from(more);
        self.fetched += 32;
        Ok(())
    }

    #[inline(always)]
    fn target(&self, total: u32) -> Result<u32, DecodeError> {
        if self.value < self.low || self.value > self.high {
            return Err(DecodeError::at(self.start, Problem::Corrupt));
        }
        let range = self.high - self.low + 1;
        let target = ((self.value - self.low + 1) * total - 1) / range;
        if target >= total {
            return Err(DecodeError::at(self.start, Problem::Corrupt));
        }
        Ok(target)
    }

    #[inline(always)]
    fn narrow<R: Read>(
        &mut self,
        src: &mut BitReader<R>,
        lo: u32,
        hi: u32,
        total: u32,
    ) -> Result<(), DecodeError> {
        let range = self.high - self.low + 1;
        let high = self.low + div_total(range * hi, total) - 1;
        let low = self.low + div_total(range * lo, total);
        let (n, pending, low, high) = renormalise(low, high);
        let mut value = ((self.value << n) | self.next_bits(src, n)?) & TOP;
        if pending {
            value ^= HALF;
        }
        self.low = low;
        self.high = high;
        self.value = value;
        self.steps += n as usize;
        Ok(())
    }

    /// Decodes one symbol of `model` and updates the model.
    ///
    /// # Errors
    /// [`Problem::Corrupt`] when the bits are not a code of this model.
    #[inline(always)]
    pub fn decode<R: Read>(
        &mut self,
        src: &mut BitReader<R>,
        model: &mut Model,
    ) -> Result<usize, DecodeError> {
        if model.len() == 1 {
            // A certain symbol narrows nothing and costs no bits (see `Encoder::encode`).
            return Ok(0);
        }
        let target = self.target(model.total)?;
        let (s, lo) = model.find(target);
        let hi = lo + model.counts[s];
        self.narrow(src, lo, hi, model.total)?;
        model.update(s);
        Ok(s)
    }

    /// Ends the segment: consumes exactly the bits the encoder wrote for it.
    ///
    /// # Errors
    /// Those bits run past the end of the input or break the stuffing rule.
    pub fn finish<R: Read>(self, src: &mut BitReader<R>) -> Result<(), DecodeError> {
        src.skip(self.steps + 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fenwick_lookups_match_a_scan() {
        let mut m = Model::new(37);
        for s in [3usize, 3, 3, 10, 36, 0, 0, 20] {
            m.update(s);
        }
        let mut cum = 0;
        for s in 0..m.len() {
            assert_eq!(m.below(s), cum);
            for t in cum..cum + m.counts[s] {
                assert_eq!(m.find(t), (s, cum), "target {t}");
            }
            cum += m.counts[s];
        }
        assert_eq!(cum, m.total);
    }

    #[test]
    fn a_new_model_is_a_uniform_tree() {
        for n in [1usize, 2, 7, 64, 1081] {
            let fresh = Model::new(n);
            let mut rebuilt = fresh.clone();
            rebuilt.rebuild();
            assert_eq!(fresh.tree, rebuilt.tree, "{n}");
            assert_eq!(fresh.total, rebuilt.total);
        }
    }

    #[test]
    fn halving_keeps_every_symbol_codable() {
        let mut m = Model::new(5);
        for _ in 0..40_000 {
            m.update(2);
        }
        assert!(m.total < MAX_TOTAL);
        assert!(m.counts.iter().all(|&c| c >= 1));
    }

    #[test]
    fn dividing_by_a_total_through_its_reciprocal_is_exact() {
        for d in 1..MAX_TOTAL {
            let top = u32::MAX - u32::MAX % d;
            for x in [
                0,
                1,
                d - 1,
                d,
                d + 1,
                65_536 * d - 1,
                65_536 * d,
                top - 1,
                top,
                u32::MAX,
            ] {
                assert_eq!(div_total(x, d), x / d, "{x} / {d}");
            }
            for k in 0..40u32 {
                let x = k.wrapping_mul(2_654_435_761) ^ d;
                assert_eq!(div_total(x, d), x / d, "{x} / {d}");
            }
        }
    }

    #[test]
    fn a_one_symbol_model_costs_no_bits() {
        // What the coder skips, coded for real: a certain symbol, with its model's total
        // at 1 and grown, narrows nothing and writes nothing.
        let code = |with_certain: bool| {
            let mut w = BitWriter::new();
            let mut enc = Encoder::new();
            let mut m = Model::new(9);
            for k in 0..300usize {
                enc.encode(&mut w, &mut m, k * 7 % 9);
                if with_certain {
                    enc.narrow(&mut w, 0, 1, 1);
                    enc.narrow(&mut w, 0, k as u32 + 2, k as u32 + 2);
                }
            }
            enc.flush(&mut w);
            w.into_bytes()
        };
        assert_eq!(code(true), code(false));
    }

    #[test]
    fn renormalising_at_once_matches_the_rule_step_by_step() {
        let by_steps = |mut low: u32, mut high: u32| {
            let (mut n, mut pending) = (0, false);
            loop {
                if high < HALF {
                    pending = false;
                } else if low >= HALF {
                    low -= HALF;
                    high -= HALF;
                    pending = false;
                } else if low >= FIRST_QUARTER && high < THIRD_QUARTER {
                    low -= FIRST_QUARTER;
                    high -= FIRST_QUARTER;
                    pending = true;
                } else {
                    break;
                }
                low <<= 1;
                high = (high << 1) | 1;
                n += 1;
            }
            (n, pending, low, high)
        };
        for low in (0..=TOP).step_by(37) {
            for high in (low..=TOP).step_by(41) {
                assert_eq!(
                    renormalise(low, high),
                    by_steps(low, high),
                    "{low:#x}..{high:#x}"
                );
            }
        }
        assert_eq!(renormalise(0x1234, 0x1234), by_steps(0x1234, 0x1234));
    }

    #[test]
    fn segments_round_trip_and_consume_exactly_their_bits() {
        let symbols: Vec<usize> = (0..500).map(|k| (k * 7919 % 13) % 9).collect();
        let mut w = BitWriter::new();
        let mut enc = Encoder::new();
        let mut m = Model::new(9);
        for &s in &symbols {
            enc.encode(&mut w, &mut m, s);
        }
        enc.flush(&mut w);
        // A raw field right after the flush, then a second segment of one-symbol models.
        w.bits(0b1011, 4);
        let mut enc = Encoder::new();
        let mut single = Model::new(1);
        enc.encode(&mut w, &mut single, 0);
        enc.flush(&mut w);
        w.bits(0b01, 2);
        let bytes = w.into_bytes();

        let mut r = BitReader::new(&bytes[..]);
        let mut dec = Decoder::new(&mut r).expect("start");
        let mut m = Model::new(9);
        for &s in &symbols {
            assert_eq!(dec.decode(&mut r, &mut m).expect("decodes"), s);
        }
        dec.finish(&mut r).expect("finish");
        assert_eq!(r.read(4).expect("raw"), 0b1011);
        let mut dec = Decoder::new(&mut r).expect("start");
        let mut single = Model::new(1);
        assert_eq!(dec.decode(&mut r, &mut single).expect("decodes"), 0);
        dec.finish(&mut r).expect("finish");
        assert_eq!(r.read(2).expect("raw"), 0b01);
    }
}
