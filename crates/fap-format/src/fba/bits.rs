//! Bits on `bitvec`, most significant bit first, with start-code emulation prevention.
//!
//! Every bit of a plane's payload passes through the stuffing rule: after 22 zero bits in a
//! row the writer inserts a 1, and the reader checks and removes it, so that no payload can
//! contain the 23 zeros that begin a start code (`0x000001`). Start codes and the zero bits
//! that align them to a byte are written and read outside that rule.
//!
//! The reader keeps a queue of payload ("logical") bits it has unstuffed ahead of the
//! current position: the arithmetic decoder looks up to 16 bits ahead of what it finally
//! consumes. A broken stuffing rule or the end of the input found in that look-ahead is an
//! error only if those bits are consumed.

use std::collections::VecDeque;
use std::io::Read;

use bitvec::prelude::*;

use super::error::{DecodeError, Problem};

/// After this many zero bits a stuffing 1 follows.
pub const MAX_ZERO_RUN: u32 = 22;

/// The prefix of every start code: 23 zero bits and a one.
pub const START_CODE_PREFIX: u32 = 0x00_0001;

/// Writes bits into a growing `BitVec`.
#[derive(Debug, Default)]
pub struct BitWriter {
    bits: BitVec<u8, Msb0>,
    run: u32,
}

impl BitWriter {
    /// An empty writer.
    pub fn new() -> BitWriter {
        BitWriter::default()
    }

    /// Writes one payload bit (a stuffing 1 follows the 22nd zero in a row).
    pub fn bit(&mut self, bit: bool) {
        self.bits.push(bit);
        if bit {
            self.run = 0;
        } else {
            self.run += 1;
            if self.run == MAX_ZERO_RUN {
                self.bits.push(true);
                self.run = 0;
            }
        }
    }

    /// Writes the low `n` bits of `value` (n ≤ 32), most significant first.
    pub fn bits(&mut self, value: u32, n: u32) {
        for k in (0..n).rev() {
            self.bit((value >> k) & 1 == 1);
        }
    }

    /// Zero bits up to the next byte boundary, then the start code `0x000001xx`, outside the
    /// stuffing rule.
    pub fn start_code(&mut self, code: u8) {
        while self.bits.len() % 8 != 0 {
            self.bits.push(false);
        }
        let word = (START_CODE_PREFIX << 8) | u32::from(code);
        for k in (0..32).rev() {
            self.bits.push((word >> k) & 1 == 1);
        }
        self.run = 0;
    }

    /// The bytes (the last byte padded with zeros).
    pub fn into_bytes(self) -> Vec<u8> {
        self.bits.into_vec()
    }
}

/// One unstuffed payload bit and where it came from: `phys << 8 | run_before << 3 | flags`.
type Entry = u64;
const BIT: u64 = 1;
const BAD_STUFFING: u64 = 2;
const PAST_END: u64 = 4;

fn entry(phys: u64, run_before: u32, flags: u64) -> Entry {
    (phys << 8) | (u64::from(run_before) << 3) | flags
}

/// How many bytes are read from the input at a time.
const CHUNK: usize = 8 * 1024;

/// Reads payload bits and start codes from any `Read`, holding a bounded window.
pub struct BitReader<R> {
    inner: R,
    /// Bytes `base .. base + buf.len()` of the input.
    buf: Vec<u8>,
    base: u64,
    at_end: bool,
    /// The next physical bit to unstuff, and the run of zeros before it.
    phys: u64,
    run: u32,
    /// Payload bits unstuffed ahead of the position.
    queue: VecDeque<Entry>,
}

impl<R: Read> BitReader<R> {
    /// A reader at the start of `inner`.
    pub fn new(inner: R) -> BitReader<R> {
        BitReader {
            inner,
            buf: Vec::with_capacity(CHUNK),
            base: 0,
            at_end: false,
            phys: 0,
            run: 0,
            queue: VecDeque::with_capacity(64),
        }
    }

    /// The physical bit offset of the next unconsumed bit.
    pub fn position(&self) -> u64 {
        self.queue.front().map_or(self.phys, |e| e >> 8)
    }

    /// The physical bit at `phys`, or `None` past the end of the input.
    fn phys_bit(&mut self, phys: u64) -> Result<Option<bool>, DecodeError> {
        let byte = phys / 8;
        while byte >= self.base + self.buf.len() as u64 {
            if self.at_end {
                return Ok(None);
            }
            // Drop what lies well behind the position before reading more.
            let keep_from = (self.position() / 8).saturating_sub(16).max(self.base);
            let drop = (keep_from - self.base) as usize;
            if drop > CHUNK {
                self.buf.drain(..drop);
                self.base = keep_from;
            }
            let old = self.buf.len();
            self.buf.resize(old + CHUNK, 0);
            let n = loop {
                match self.inner.read(&mut self.buf[old..]) {
                    Ok(n) => break n,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => {
                        self.buf.truncate(old);
                        return Err(DecodeError::Io(e));
                    }
                }
            };
            self.buf.truncate(old + n);
            if n == 0 {
                self.at_end = true;
            }
        }
        let Some(index) = byte.checked_sub(self.base) else {
            return Ok(None);
        };
        let bits = self.buf.view_bits::<Msb0>();
        Ok(bits.get((index * 8 + phys % 8) as usize).map(|b| *b))
    }

    /// Unstuffs one more payload bit into the queue.
    fn unstuff_one(&mut self) -> Result<(), DecodeError> {
        let phys = self.phys;
        let run_before = self.run;
        let Some(bit) = self.phys_bit(phys)? else {
            self.queue.push_back(entry(phys, run_before, PAST_END));
            return Ok(());
        };
        self.phys += 1;
        if bit {
            self.run = 0;
            self.queue.push_back(entry(phys, run_before, BIT));
            return Ok(());
        }
        self.run += 1;
        let mut flags = 0;
        if self.run > MAX_ZERO_RUN {
            // This zero should have been a stuffing one.
            flags |= BAD_STUFFING;
            self.run = 0;
        }
        self.queue.push_back(entry(phys, run_before, flags));
        if self.run == MAX_ZERO_RUN {
            // The stuffing one, if it is there; if not, the next bit is marked.
            if self.phys_bit(self.phys)? == Some(true) {
                self.phys += 1;
                self.run = 0;
            }
        }
        Ok(())
    }

    /// The payload bit `ahead` bits after the position (0 = the next one), without
    /// consuming it. Past the end of the input it reads 0.
    pub fn peek(&mut self, ahead: usize) -> Result<bool, DecodeError> {
        while self.queue.len() <= ahead {
            self.unstuff_one()?;
        }
        Ok(self.queue[ahead] & BIT != 0)
    }

    /// Consumes `n` payload bits (n ≤ 32) and returns them, most significant first.
    ///
    /// # Errors
    /// The input ends inside them, or one breaks the stuffing rule.
    pub fn read(&mut self, n: u32) -> Result<u32, DecodeError> {
        let mut v = 0u32;
        for _ in 0..n {
            v = (v << 1) | u32::from(self.take_bit()?);
        }
        Ok(v)
    }

    /// Consumes one payload bit.
    ///
    /// # Errors
    /// As [`BitReader::read`].
    pub fn take_bit(&mut self) -> Result<bool, DecodeError> {
        if self.queue.is_empty() {
            self.unstuff_one()?;
        }
        let e = self.queue.pop_front().unwrap_or(PAST_END);
        let at = e >> 8;
        if e & PAST_END != 0 {
            return Err(DecodeError::at(at, Problem::Truncated));
        }
        if e & BAD_STUFFING != 0 {
            return Err(DecodeError::at(at, Problem::Emulation));
        }
        Ok(e & BIT != 0)
    }

    /// Consumes `n` payload bits without looking at them (they were peeked).
    ///
    /// # Errors
    /// As [`BitReader::read`].
    pub fn skip(&mut self, n: usize) -> Result<(), DecodeError> {
        for _ in 0..n {
            self.take_bit()?;
        }
        Ok(())
    }

    /// At a plane boundary: if zero bits up to the next byte boundary and a start code
    /// follow, consumes them and returns the code's last byte. Otherwise consumes nothing.
    /// `Ok(None)` also when the input has ended (see [`BitReader::at_end_of_input`]).
    ///
    /// # Errors
    /// The input cannot be read.
    pub fn start_code(&mut self) -> Result<Option<u8>, DecodeError> {
        let p = self.position();
        let aligned = p.div_ceil(8) * 8;
        for q in p..aligned {
            if self.phys_bit(q)? != Some(false) {
                return Ok(None);
            }
        }
        let mut word = 0u32;
        for q in aligned..aligned + 32 {
            match self.phys_bit(q)? {
                Some(b) => word = (word << 1) | u32::from(b),
                None => return Ok(None),
            }
        }
        if word >> 8 != START_CODE_PREFIX {
            return Ok(None);
        }
        self.queue.clear();
        self.phys = aligned + 32;
        self.run = 0;
        Ok(Some((word & 0xff) as u8))
    }

    /// True if nothing but zero padding to the byte boundary is left.
    ///
    /// # Errors
    /// The input cannot be read.
    pub fn at_end_of_input(&mut self) -> Result<bool, DecodeError> {
        let p = self.position();
        let aligned = p.div_ceil(8) * 8;
        for q in p..aligned {
            if self.phys_bit(q)? != Some(false) {
                return Ok(false);
            }
        }
        Ok(self.phys_bit(aligned)?.is_none())
    }

    /// Restores the stuffing state after the queue: used when the payload continues at a
    /// plane boundary without a start code (nothing to do: the queue carries it).
    #[cfg(test)]
    fn run_before_front(&self) -> u32 {
        self.queue.front().map_or(self.run, |e| ((e >> 3) & 0x1f) as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stuffing_round_trips_and_prevents_start_codes() {
        let mut w = BitWriter::new();
        w.start_code(0xBA);
        for _ in 0..100 {
            w.bit(false);
        }
        w.bits(0b101, 3);
        w.start_code(0xB1);
        let bytes = w.into_bytes();
        // No 0x000001 inside the payload: exactly two start codes.
        let codes = bytes.windows(3).filter(|w| *w == [0, 0, 1]).count();
        assert_eq!(codes, 2, "{bytes:02x?}");
        let mut r = BitReader::new(&bytes[..]);
        assert_eq!(r.start_code().expect("io"), Some(0xBA));
        for k in 0..100 {
            assert!(!r.take_bit().expect("bit"), "bit {k}");
        }
        assert_eq!(r.read(3).expect("bits"), 0b101);
        assert_eq!(r.start_code().expect("io"), Some(0xB1));
        assert!(r.at_end_of_input().expect("io"));
    }

    #[test]
    fn a_missing_stuffing_bit_is_an_error_only_when_consumed() {
        // 30 zeros with no stuffing one, then ones.
        let bytes = [0u8, 0, 0, 0b0000_0011, 0xff];
        let mut r = BitReader::new(&bytes[..]);
        // Looking ahead is fine.
        assert!(!r.peek(25).expect("peek"));
        for _ in 0..22 {
            assert!(!r.take_bit().expect("bit"));
        }
        let e = r.take_bit().expect_err("the 23rd zero");
        assert!(matches!(e, DecodeError::Invalid { bit: 22, problem: Problem::Emulation }), "{e:?}");
        assert_eq!(r.run_before_front(), 0);
    }

    #[test]
    fn reading_past_the_end_is_truncation_with_the_offset() {
        let bytes = [0xffu8];
        let mut r = BitReader::new(&bytes[..]);
        assert_eq!(r.read(8).expect("8 bits"), 0xff);
        assert!(!r.peek(3).expect("peek past the end reads 0"));
        let e = r.read(1).expect_err("past the end");
        assert!(matches!(e, DecodeError::Invalid { bit: 8, problem: Problem::Truncated }), "{e:?}");
    }

    #[test]
    fn long_inputs_are_read_through_a_bounded_window() {
        let mut w = BitWriter::new();
        for k in 0..200_000u32 {
            w.bits(k & 0xff, 8);
        }
        let bytes = w.into_bytes();
        let mut r = BitReader::new(&bytes[..]);
        for k in 0..200_000u32 {
            assert_eq!(r.read(8).expect("byte"), k & 0xff);
        }
        assert!(r.buf.len() < 4 * CHUNK, "{}", r.buf.len());
    }
}
