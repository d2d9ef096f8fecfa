//! Bits on `bitvec`, most significant bit first, with start-code emulation prevention.
//!
//! Every bit of a plane's payload passes through the stuffing rule: after 22 zero bits in a
//! row the writer inserts a 1, and the reader checks and removes it, so that no payload can
//! contain the 23 zeros that begin a start code (`0x000001`). Start codes and the zero bits
//! that align them to a byte are written and read outside that rule.
//!
//! The reader keeps a queue of payload ("logical") bits it has unstuffed ahead of the
//! current position: the arithmetic decoder looks ahead of what it finally consumes (its 16
//! bits of value and a window of up to 63 more). A broken stuffing rule or the end of the input found in that look-ahead is an
//! error only if those bits are consumed.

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
        while !self.bits.len().is_multiple_of(8) {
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

/// How many bytes are read from the input at a time.
const CHUNK: usize = 8 * 1024;

/// Logical bits kept behind the position before the buffer is compacted.
const KEEP_BITS: u64 = 4096;

/// How many zero bits the queue of logical bits grows by when it is full.
const GROW_BITS: usize = 4096;

/// Reads payload bits and start codes from any `Read`, holding a bounded window.
///
/// Payload bits are unstuffed a byte at a time where a byte cannot complete a run of 22
/// zeros (nearly always), and bit by bit around long runs, into a `BitVec`; where they came
/// from in the input is recovered from anchors (a logical bit and its physical offset) set
/// at each start code and each removed stuffing bit.
pub struct BitReader<R> {
    inner: R,
    /// Bytes `base .. base + buf.len()` of the input.
    buf: Vec<u8>,
    base: u64,
    at_end: bool,
    /// The next physical bit to unstuff, the run of zeros before it, and whether it must
    /// be a stuffing one.
    phys: u64,
    run: u32,
    stuff_next: bool,
    /// Logical bits `lstart .. lend`, from the head of the first word; the vector is
    /// grown ahead in steps of [`GROW_BITS`], and its bits past `lend` are zeros.
    logical: BitVec<u64, Msb0>,
    lstart: u64,
    lend: u64,
    /// The next logical bit to consume.
    cursor: u64,
    /// `(logical, physical)` pairs, in order: logical bit `l` at or after an anchor's is at
    /// `physical + (l - logical)`, up to the next anchor.
    anchors: Vec<(u64, u64)>,
    /// Logical bits that break the stuffing rule, in order.
    bad: Vec<u64>,
    /// The logical bit where the input ended (bits from here on are past the end).
    end: Option<u64>,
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
            stuff_next: false,
            logical: BitVec::with_capacity(4096),
            lstart: 0,
            lend: 0,
            cursor: 0,
            anchors: vec![(0, 0)],
            bad: Vec::new(),
            end: None,
        }
    }

    fn phys_of(&self, logical: u64) -> u64 {
        let k = self.anchors.partition_point(|a| a.0 <= logical);
        let (l, p) = self.anchors[k.saturating_sub(1)];
        p + logical.saturating_sub(l)
    }

    /// The physical bit offset of the next unconsumed bit.
    pub fn position(&self) -> u64 {
        self.phys_of(self.cursor)
    }

    /// Makes sure byte `byte` is in the window; false past the end of the input.
    fn have_byte(&mut self, byte: u64) -> Result<bool, DecodeError> {
        while byte >= self.base + self.buf.len() as u64 {
            if self.at_end {
                return Ok(false);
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
        Ok(byte >= self.base)
    }

    fn push_bits(&mut self, bits: u64, n: u32) {
        // `bits` holds `n` bits (1 ≤ n ≤ 64) right-aligned. They are written into the
        // words directly: the queue starts at the head of its first word.
        let len = (self.lend - self.lstart) as usize;
        if len + n as usize > self.logical.len() {
            self.logical.resize(len + n as usize + GROW_BITS, false);
        }
        let left = bits << (64 - n);
        let (w, off) = (len / 64, len % 64);
        let words = self.logical.as_raw_mut_slice();
        words[w] |= left >> off;
        if off > 0
            && let Some(next) = words.get_mut(w + 1)
        {
            *next |= left << (64 - off);
        }
        self.lend += u64::from(n);
    }

    fn compact(&mut self) {
        let behind = self.cursor - self.lstart;
        if behind > KEEP_BITS {
            // Whole words, so that what stays keeps its alignment.
            let drop = (behind / 64) as usize * 64;
            self.logical.drain(..drop);
            self.lstart += drop as u64;
            let keep = self.anchors.partition_point(|a| a.0 <= self.lstart);
            if keep > 1 {
                self.anchors.drain(..keep - 1);
            }
            let stale = self.bad.partition_point(|&b| b < self.lstart);
            self.bad.drain(..stale);
        }
    }

    /// Unstuffs at least one more logical bit.
    fn fill(&mut self) -> Result<(), DecodeError> {
        if self.end.is_some() {
            // Past the end: zeros, flagged by `end`.
            self.push_bits(0, 1);
            return Ok(());
        }
        let byte_index = self.phys / 8;
        if !self.have_byte(byte_index)? {
            self.end = Some(self.lend);
            self.push_bits(0, 1);
            return Ok(());
        }
        let at = (byte_index - self.base) as usize;
        let byte = self.buf[at];
        if self.phys.is_multiple_of(8) && !self.stuff_next {
            // Eight bytes at once, when none is zero: a run of zeros inside them is then at
            // most 7 + 7 bits long, and only the first byte's leading zeros join the run
            // carried in.
            if let Some(word) = self.buf.get(at..at + 8)
                && word.iter().all(|&b| b != 0)
                && self.run + byte.leading_zeros() < MAX_ZERO_RUN
            {
                let mut bytes = [0u8; 8];
                bytes.copy_from_slice(word);
                self.push_bits(u64::from_be_bytes(bytes), 64);
                self.run = bytes[7].trailing_zeros();
                self.phys += 64;
                return Ok(());
            }
            // A whole byte, when it cannot complete a run of 22 zeros.
            if byte == 0 && self.run + 8 < MAX_ZERO_RUN {
                self.push_bits(0, 8);
                self.run += 8;
                self.phys += 8;
                return Ok(());
            }
            if byte != 0 && self.run + byte.leading_zeros() < MAX_ZERO_RUN {
                self.push_bits(u64::from(byte), 8);
                self.run = byte.trailing_zeros();
                self.phys += 8;
                return Ok(());
            }
        }
        // One bit, under the stuffing rule.
        let bit = (byte >> (7 - self.phys % 8)) & 1 == 1;
        self.phys += 1;
        if self.stuff_next {
            self.stuff_next = false;
            if bit {
                // The stuffing one: removed.
                self.anchors.push((self.lend, self.phys));
                return Ok(());
            }
            // It should have been a one.
            self.bad.push(self.lend);
            self.push_bits(0, 1);
            self.run = 1;
            return Ok(());
        }
        self.push_bits(u64::from(bit), 1);
        if bit {
            self.run = 0;
        } else {
            self.run += 1;
            if self.run == MAX_ZERO_RUN {
                self.stuff_next = true;
                self.run = 0;
            }
        }
        Ok(())
    }

    fn ensure(&mut self, upto: u64) -> Result<(), DecodeError> {
        while self.lend < upto {
            self.fill()?;
        }
        Ok(())
    }

    /// The `n` payload bits (n ≤ 32) starting `ahead` bits after the position, most
    /// significant first, without consuming them. Past the end of the input they read 0.
    ///
    /// # Errors
    /// The input cannot be read.
    #[inline]
    pub fn peek_bits(&mut self, ahead: usize, n: u32) -> Result<u32, DecodeError> {
        if n == 0 {
            return Ok(0);
        }
        let at = self.cursor + ahead as u64;
        let end = at + u64::from(n);
        if end > self.lend {
            self.ensure(end)?;
        }
        // Straight from the words: the queue starts at the head of its first word (it is
        // only ever drained by whole words), most significant bit first.
        let from = (at - self.lstart) as usize;
        let words = self.logical.as_raw_slice();
        let (w, off) = (from / 64, from % 64);
        let mut next = words[w] << off;
        if off > 0 {
            next |= words.get(w + 1).map_or(0, |x| x >> (64 - off));
        }
        Ok((next >> (64 - n)) as u32)
    }

    /// Consumes `n` payload bits after checking them.
    fn consume(&mut self, n: u64) -> Result<(), DecodeError> {
        let upto = self.cursor + n;
        self.ensure(upto)?;
        if let Some(&b) = self.bad.iter().find(|&&b| b >= self.cursor && b < upto) {
            return Err(DecodeError::at(self.phys_of(b), Problem::Emulation));
        }
        if let Some(end) = self.end
            && upto > end
        {
            return Err(DecodeError::at(
                self.phys_of(end.max(self.cursor)),
                Problem::Truncated,
            ));
        }
        self.cursor = upto;
        self.compact();
        Ok(())
    }

    /// Consumes `n` payload bits (n ≤ 32) and returns them, most significant first.
    ///
    /// # Errors
    /// The input ends inside them, or one breaks the stuffing rule.
    pub fn read(&mut self, n: u32) -> Result<u32, DecodeError> {
        let v = self.peek_bits(0, n)?;
        self.consume(u64::from(n))?;
        Ok(v)
    }

    /// Consumes one payload bit.
    ///
    /// # Errors
    /// As [`BitReader::read`].
    #[inline]
    pub fn take_bit(&mut self) -> Result<bool, DecodeError> {
        Ok(self.read(1)? == 1)
    }

    /// Consumes `n` payload bits without looking at them (they were peeked).
    ///
    /// # Errors
    /// As [`BitReader::read`].
    pub fn skip(&mut self, n: usize) -> Result<(), DecodeError> {
        self.consume(n as u64)
    }

    /// At a plane boundary: if zero bits up to the next byte boundary and a start code
    /// follow, consumes them and returns the code's last byte. Otherwise consumes nothing.
    /// `Ok(None)` also when the input has ended (see [`BitReader::at_end_of_input`]).
    ///
    /// # Errors
    /// The input cannot be read.
    pub fn start_code(&mut self) -> Result<Option<u8>, DecodeError> {
        let Some(first) = self.zeros_to_byte()? else {
            return Ok(None);
        };
        let aligned = first * 8;
        if !self.have_byte(first + 3)? || first < self.base {
            return Ok(None);
        }
        let at = (first - self.base) as usize;
        let mut code = [0u8; 4];
        code.copy_from_slice(&self.buf[at..at + 4]);
        let word = u32::from_be_bytes(code);
        if word >> 8 != START_CODE_PREFIX {
            return Ok(None);
        }
        // The payload starts afresh after the code.
        self.phys = aligned + 32;
        self.run = 0;
        self.stuff_next = false;
        self.logical.clear();
        self.lstart = 0;
        self.lend = 0;
        self.cursor = 0;
        self.anchors.clear();
        self.anchors.push((0, self.phys));
        self.bad.clear();
        self.end = None;
        Ok(Some((word & 0xff) as u8))
    }

    /// True if nothing but zero padding to the byte boundary is left.
    ///
    /// # Errors
    /// The input cannot be read.
    pub fn at_end_of_input(&mut self) -> Result<bool, DecodeError> {
        match self.zeros_to_byte()? {
            Some(next) => Ok(!self.have_byte(next)?),
            None => Ok(false),
        }
    }

    /// If the bits from the position to the next byte boundary are zeros (or there are
    /// none), the index of the byte after them. `None` also when the input ends inside them.
    fn zeros_to_byte(&mut self) -> Result<Option<u64>, DecodeError> {
        let p = self.position();
        if p.is_multiple_of(8) {
            return Ok(Some(p / 8));
        }
        if !self.have_byte(p / 8)? {
            return Ok(None);
        }
        let byte = self.buf[(p / 8 - self.base) as usize];
        Ok((byte & (0xff >> (p % 8)) == 0).then_some(p / 8 + 1))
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
        assert_eq!(r.peek_bits(0, 30).expect("peek"), 0);
        assert_eq!(r.peek_bits(30, 10).expect("peek"), 0b11_1111_1111);
        for _ in 0..22 {
            assert!(!r.take_bit().expect("bit"));
        }
        let e = r.take_bit().expect_err("the 23rd zero");
        assert!(
            matches!(
                e,
                DecodeError::Invalid {
                    bit: 22,
                    problem: Problem::Emulation
                }
            ),
            "{e:?}"
        );
    }

    #[test]
    fn reading_past_the_end_is_truncation_with_the_offset() {
        let bytes = [0xffu8];
        let mut r = BitReader::new(&bytes[..]);
        assert_eq!(r.read(8).expect("8 bits"), 0xff);
        assert_eq!(r.peek_bits(3, 32).expect("peek past the end reads 0"), 0);
        let e = r.read(1).expect_err("past the end");
        assert!(
            matches!(
                e,
                DecodeError::Invalid {
                    bit: 8,
                    problem: Problem::Truncated
                }
            ),
            "{e:?}"
        );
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
        assert!(
            r.logical.len() < 4 * KEEP_BITS as usize + GROW_BITS,
            "{}",
            r.logical.len()
        );
    }
}
