//! Tokens and numbers of the `.fap` text format, on bytes (no allocation on the hot path).

/// ASCII whitespace as C++ stream extraction sees it.
#[inline]
pub(crate) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c')
}

/// Splits a line into whitespace-separated tokens, each with its byte offset in the line.
pub(crate) struct Tokens<'a> {
    line: &'a [u8],
    at: usize,
}

impl<'a> Tokens<'a> {
    pub(crate) fn new(line: &'a [u8]) -> Self {
        Tokens { line, at: 0 }
    }
}

impl<'a> Iterator for Tokens<'a> {
    type Item = (usize, &'a [u8]);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let line = self.line;
        let mut i = self.at;
        while i < line.len() && is_space(line[i]) {
            i += 1;
        }
        if i >= line.len() {
            self.at = i;
            return None;
        }
        let start = i;
        while i < line.len() && !is_space(line[i]) {
            i += 1;
        }
        self.at = i;
        Some((start, &line[start..i]))
    }
}

/// Counts the tokens of a line.
pub(crate) fn count_tokens(line: &[u8]) -> usize {
    let mut n = 0;
    let mut in_token = false;
    for &b in line {
        let space = is_space(b);
        if !space && !in_token {
            n += 1;
        }
        in_token = !space;
    }
    n
}

/// The result of reading a token as an integer.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Int {
    /// A whole number.
    Value(i64),
    /// Digits, but too many for 64 bits.
    Overflow { negative: bool },
    /// Not an integer.
    NotAnInteger,
}

/// Reads `[+-]digits` as an integer.
#[inline]
pub(crate) fn parse_int(tok: &[u8]) -> Int {
    let (negative, digits) = match tok.first() {
        Some(b'-') => (true, &tok[1..]),
        Some(b'+') => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return Int::NotAnInteger;
    }
    let mut v: i64 = 0;
    for &b in digits {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return Int::NotAnInteger;
        }
        v = match v.checked_mul(10).and_then(|v| v.checked_add(i64::from(d))) {
            Some(v) => v,
            None => {
                if digits.iter().all(u8::is_ascii_digit) {
                    return Int::Overflow { negative };
                }
                return Int::NotAnInteger;
            }
        };
    }
    Int::Value(if negative { -v } else { v })
}

/// Why a token is not a FAP value.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum BadValue {
    /// Not a number at all.
    NotNumber,
    /// `inf`, `nan`, or a number beyond the f32 range.
    NonFinite,
}

/// Reads a FAP value: a decimal integer or float (`10`, `-154.8`, `1e3`), as f32.
#[inline]
pub(crate) fn parse_value(tok: &[u8]) -> Result<f32, BadValue> {
    // Fast path: short integers, the common case in real files.
    if tok.len() <= 8
        && let Int::Value(v) = parse_int(tok)
    {
        // |v| < 10^8 here, so i32 holds it and the conversion rounds like a decimal parse.
        return Ok(v as i32 as f32);
    }
    let numeric = tok
        .iter()
        .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'));
    let text = std::str::from_utf8(tok).map_err(|_| BadValue::NotNumber)?;
    if !numeric {
        let lower = text.trim_start_matches(['+', '-']).to_ascii_lowercase();
        return Err(if matches!(lower.as_str(), "inf" | "infinity" | "nan") {
            BadValue::NonFinite
        } else {
            BadValue::NotNumber
        });
    }
    let v: f32 = text.parse().map_err(|_| BadValue::NotNumber)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(BadValue::NonFinite)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_with_offsets() {
        let got: Vec<_> = Tokens::new(b" 0\t1  -2\r")
            .map(|(i, t)| (i, t.to_vec()))
            .collect();
        assert_eq!(
            got,
            vec![(1, b"0".to_vec()), (3, b"1".to_vec()), (6, b"-2".to_vec())]
        );
        assert_eq!(count_tokens(b" 0\t1  -2\r"), 3);
        assert_eq!(count_tokens(b""), 0);
    }

    #[test]
    fn integers() {
        assert_eq!(parse_int(b"0"), Int::Value(0));
        assert_eq!(parse_int(b"-17"), Int::Value(-17));
        assert_eq!(parse_int(b"+5"), Int::Value(5));
        assert_eq!(
            parse_int(b"99999999999999999999"),
            Int::Overflow { negative: false }
        );
        assert_eq!(
            parse_int(b"-99999999999999999999"),
            Int::Overflow { negative: true }
        );
        for bad in [&b""[..], b"-", b"1.0", b"abc", b"1e3", b"0x10"] {
            assert_eq!(parse_int(bad), Int::NotAnInteger, "{bad:?}");
        }
    }

    #[test]
    fn values() {
        assert_eq!(parse_value(b"10"), Ok(10.0));
        assert_eq!(parse_value(b"-154.8"), Ok(-154.8));
        assert_eq!(parse_value(b"1e3"), Ok(1000.0));
        assert_eq!(parse_value(b"123456789012"), Ok(123456789012.0));
        assert_eq!(parse_value(b"+.5"), Ok(0.5));
        assert_eq!(parse_value(b"nan"), Err(BadValue::NonFinite));
        assert_eq!(parse_value(b"-Infinity"), Err(BadValue::NonFinite));
        assert_eq!(parse_value(b"1e39"), Err(BadValue::NonFinite));
        assert_eq!(parse_value(b"1,5"), Err(BadValue::NotNumber));
        assert_eq!(parse_value(b"abc"), Err(BadValue::NotNumber));
        assert_eq!(parse_value(b"1.2.3"), Err(BadValue::NotNumber));
    }
}

/// Decodes a mask in the canonical layout (one `0`/`1` per entry, single spaces, optional
/// trailing white space). Returns the bits of the `n` entries, or `None` when the line has
/// any other layout (the general parser handles it).
///
/// Four entries are checked and gathered per 64-bit word: the entry bytes sit at even
/// offsets, and one multiply moves their low bits next to each other.
#[inline]
pub(crate) fn canonical_mask(line: &[u8], n: usize) -> Option<u128> {
    const CAP: usize = 144;
    let mut end = line.len();
    while end > 0 && is_space(line[end - 1]) {
        end -= 1;
    }
    if n == 0 || 2 * n > CAP || end != 2 * n - 1 {
        return None;
    }
    // The line, padded with "0 " pairs, so every word has the same shape.
    let mut buf = [0u8; CAP];
    for pair in buf.chunks_exact_mut(2) {
        pair.copy_from_slice(b"0 ");
    }
    buf[..end].copy_from_slice(&line[..end]);
    const ENTRY_LOW_BITS: u64 = 0x0001_0001_0001_0001;
    const ENTRY_BYTES: u64 = 0x00FF_00FF_00FF_00FF;
    const ZEROS: u64 = 0x0030_0030_0030_0030; // "0" in every entry byte
    const SPACES: u64 = 0x2000_2000_2000_2000; // " " in every separator byte
    const GATHER: u64 = 1 | (1 << 15) | (1 << 30) | (1 << 45);
    let mut bits = 0u128;
    let mut bad = 0u64;
    for (j, chunk) in buf[..2 * n].chunks(8).enumerate() {
        let mut word = [b' '; 8];
        word[..chunk.len()].copy_from_slice(chunk);
        if chunk.len() < 8 {
            // The last, partial word: pad its missing entries with "0".
            for k in (chunk.len()..8).step_by(2) {
                word[k] = b'0';
            }
        }
        let w = u64::from_le_bytes(word);
        let entries = w & ENTRY_BYTES;
        bad |= (entries ^ ZEROS) & !ENTRY_LOW_BITS;
        bad |= (w & !ENTRY_BYTES) ^ SPACES;
        let four = ((w & ENTRY_LOW_BITS).wrapping_mul(GATHER) >> 45) & 0xF;
        bits |= u128::from(four) << (4 * j);
    }
    (bad == 0).then_some(bits & ((1u128 << n) - 1))
}

/// Reads a line made only of plain integers separated by spaces (optional `-`, then 1 to
/// 8 digits, 7 after a `-`) into `out` in one pass. Returns how many there are, or `None`
/// if any token is anything else, another separator (a tab) is used, or there are more than
/// `out` holds (the general parser handles those lines).
///
/// Each token costs one 8-byte load (SWAR). Its length comes from the position of the
/// next space in that word, so the next token's load depends only on that; the sign, the
/// digit check and the multiplies that combine the digits are off that path.
///
/// Not inlined: on its own the loop keeps its state in registers.
#[inline(never)]
pub(crate) fn plain_integers(line: &[u8], out: &mut [i32]) -> Option<usize> {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    let len = line.len();
    let mut i = 0;
    let mut n = 0;
    while i < len {
        let word = match line.get(i..i + 8) {
            Some(bytes) => {
                let mut w = [0u8; 8];
                w.copy_from_slice(bytes);
                u64::from_le_bytes(w)
            }
            None => {
                // The last few bytes of the line, padded with spaces.
                let mut w = [b' '; 8];
                for (slot, b) in w.iter_mut().zip(&line[i..]) {
                    *slot = *b;
                }
                u64::from_le_bytes(w)
            }
        };
        // The high bit of every space byte, exactly (no carries between bytes).
        let t = word ^ (ONES * u64::from(b' '));
        let spaces = !((t & !HIGH).wrapping_add(!HIGH) | t) & HIGH;
        let token_len = (spaces.trailing_zeros() / 8) as usize; // 8 when the word has no space
        if token_len == 0 {
            i += 1;
            continue;
        }
        if token_len == 8 && line.get(i + 8).is_some_and(|b| *b != b' ') {
            return None; // longer than a word
        }
        let neg = (word & 0xFF) as u8 == b'-';
        let sign_len = usize::from(neg);
        let digits = token_len - sign_len;
        // Without the sign; the byte shifted in at the top is 0, which is no digit.
        let x = (word >> (8 * sign_len)) ^ (ONES * u64::from(b'0'));
        // A byte is a digit iff it is 0..=9 now. Adding 0x76 sets the high bit of any byte
        // >= 10; bytes >= 0x80 already have it. Carries only start at a flagged byte, so the
        // bytes before the first flagged one are exact.
        let flags = (x | x.wrapping_add(ONES * 0x76)) & HIGH;
        let keep = if digits >= 8 {
            u64::MAX
        } else {
            (1u64 << (8 * digits)) - 1
        };
        if digits == 0 || flags & keep != 0 {
            return None;
        }
        // Move the digits to the top bytes (zeros in front are leading zeros), then combine
        // pairs and quads (and octets for more than four digits).
        let v = if digits <= 4 {
            let mut d = (x as u32) << (8 * (4 - digits));
            d = (d & 0x0F0F_0F0F).wrapping_mul(2561) >> 8;
            d = (d & 0x00FF_00FF).wrapping_mul(6_553_601) >> 16;
            d as i32
        } else {
            let mut d = x << (8 * (8 - digits));
            d = (d & 0x0F0F_0F0F_0F0F_0F0F).wrapping_mul(2561) >> 8;
            d = (d & 0x00FF_00FF_00FF_00FF).wrapping_mul(6_553_601) >> 16;
            d = (d & 0x0000_FFFF_0000_FFFF).wrapping_mul(42_949_672_960_001) >> 32;
            d as i32
        };
        *out.get_mut(n)? = if neg { -v } else { v };
        n += 1;
        i += token_len + 1;
    }
    Some(n)
}

/// The two-digit decimal forms of 0 to 99 (`00` to `99`), each as the little-endian `u16`
/// of its two ASCII bytes.
const DIGIT_PAIRS: [u16; 100] = {
    let mut pairs = [0u16; 100];
    let mut i = 0;
    while i < 100 {
        pairs[i] = (b'0' + (i / 10) as u8) as u16 | (((b'0' + (i % 10) as u8) as u16) << 8);
        i += 1;
    }
    pairs
};

/// The largest magnitude in [`VALUE_WORDS`].
const WORD_MAX: i32 = 999;

/// The decimal form and a space of every integer from −999 to 999 (at most 5 bytes, its
/// first character in the lowest byte), with its length in the top byte: entry `v + 999`.
const VALUE_WORDS: [u64; 2 * WORD_MAX as usize + 1] = {
    let mut words = [0u64; 2 * WORD_MAX as usize + 1];
    let mut k = 0;
    while k < words.len() {
        let v = k as i32 - WORD_MAX;
        let mut u = v.unsigned_abs();
        // Digits shifted in from the least significant, the sign below them, the space
        // above (as in `push_int_space`).
        let mut word = 0u64;
        let mut len = 0u32;
        loop {
            word = (word << 8) | (b'0' as u64 + (u % 10) as u64);
            len += 1;
            u /= 10;
            if u == 0 {
                break;
            }
        }
        if v < 0 {
            word = (word << 8) | b'-' as u64;
            len += 1;
        }
        word |= (b' ' as u64) << (8 * len);
        words[k] = word | (((len + 1) as u64) << 56);
        k += 1;
    }
    words
};

/// A whole `v` from −999 to 999 as its decimal form and a space, packed in the low bytes of
/// a word (first character lowest), and the form's length; `None` for any other value.
#[inline(always)]
pub(crate) fn small_value_word(v: f32) -> Option<(u64, usize)> {
    // A NaN is not equal to itself as an integer either.
    let i = v as i32;
    if v.abs() > WORD_MAX as f32 || i as f32 != v {
        return None;
    }
    let entry = VALUE_WORDS[(i + WORD_MAX) as usize];
    Some((entry & 0x00FF_FFFF_FFFF_FFFF, (entry >> 56) as usize))
}

/// Appends the decimal form of `v` and a space to `out`, as [`push_int`] then `b' '` do.
/// Numbers of up to 6 digits (the writers' hot path) are assembled in a register, their
/// first character in the lowest byte, and stored as one word.
#[inline(always)]
pub(crate) fn push_int_space(out: &mut Vec<u8>, v: i64) {
    let mut u = v.unsigned_abs();
    if u >= 1_000_000 {
        push_int(out, v);
        out.push(b' ');
        return;
    }
    // Digits are shifted in from the least significant, so the most significant lands in
    // the lowest byte; the sign, if any, goes in last, below them.
    let (mut word, mut len) = (0u64, 0u32);
    while u >= 100 {
        word = (word << 16) | u64::from(DIGIT_PAIRS[(u % 100) as usize]);
        u /= 100;
        len += 2;
    }
    if u >= 10 {
        word = (word << 16) | u64::from(DIGIT_PAIRS[u as usize]);
        len += 2;
    } else {
        word = (word << 8) | (u64::from(b'0') + u);
        len += 1;
    }
    if v < 0 {
        word = (word << 8) | u64::from(b'-');
        len += 1;
    }
    // At most 7 characters, then the space.
    word |= u64::from(b' ') << (8 * len);
    let at = out.len();
    out.extend_from_slice(&word.to_le_bytes());
    out.truncate(at + len as usize + 1);
}

/// Appends the decimal form of `v` to `out`, without going through `fmt`.
#[inline]
pub(crate) fn push_int(out: &mut Vec<u8>, v: i64) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    let mut u = v.unsigned_abs();
    loop {
        i -= 1;
        buf[i] = b'0' + (u % 10) as u8;
        u /= 10;
        if u == 0 {
            break;
        }
    }
    if v < 0 {
        out.push(b'-');
    }
    out.extend_from_slice(&buf[i..]);
}

/// `v.round()` (half away from zero, the sign of zero kept) without the library call that
/// `round` is on the x86-64 baseline, for the writers and the generator that round every
/// value they print: from 2^52 on every `f64` is whole.
#[inline]
pub fn round_half_away(v: f64) -> f64 {
    if v.is_nan() || v.abs() >= 4_503_599_627_370_496.0 {
        return v;
    }
    let t = v as i64;
    let frac = v - t as f64;
    let r = if frac >= 0.5 {
        t + 1
    } else if frac <= -0.5 {
        t - 1
    } else {
        t
    };
    // `as f64` of 0 is +0.0; `round` keeps the sign of a negative zero result.
    if r == 0 { 0.0f64.copysign(v) } else { r as f64 }
}

#[cfg(test)]
mod round_tests {
    use super::round_half_away;

    #[test]
    fn rounding_is_the_library_s() {
        let mut v = -3000.0f64;
        while v < 3000.0 {
            for x in [v, v + 0.5, v + 0.499_999_999_999_999_94, v + 0.3, -v - 0.5] {
                assert_eq!(round_half_away(x).to_bits(), x.round().to_bits(), "{x}");
            }
            v += 0.37;
        }
        for x in [
            0.0,
            -0.0,
            -0.4,
            0.5,
            -0.5,
            4.5e15,
            -4.5e15,
            1e300,
            f64::INFINITY,
        ] {
            assert_eq!(round_half_away(x).to_bits(), x.round().to_bits(), "{x}");
        }
        assert!(round_half_away(f64::NAN).is_nan());
    }

    /// The `.fap` line formatter rounds its `f32` values through this function.
    #[test]
    fn an_f32_rounded_through_it_is_the_f32_library_s() {
        let round = |x: f32| round_half_away(f64::from(x)) as f32;
        let mut v = -70_000.0f32;
        while v < 70_000.0 {
            for x in [v, v + 0.5, v + 0.499_999_97, v + 0.25, -v - 0.5] {
                assert_eq!(round(x).to_bits(), x.round().to_bits(), "{x}");
            }
            v += 0.75;
        }
        for x in [
            0.0,
            -0.0,
            -0.4,
            0.49999997,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            1e30,
            -1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ] {
            assert_eq!(round(x).to_bits(), x.round().to_bits(), "{x}");
        }
        assert!(round(f32::NAN).is_nan());
    }
}

#[cfg(test)]
mod fast_path_tests {
    use super::*;

    #[test]
    fn canonical_masks() {
        let line = "0 1 ".repeat(34);
        let bits = canonical_mask(line.as_bytes(), 68).expect("canonical");
        assert_eq!(bits.count_ones(), 34);
        assert_eq!(bits & 0b11, 0b10);
        assert_eq!(canonical_mask(line.trim_end().as_bytes(), 68), Some(bits));
        assert_eq!(canonical_mask(b"0  1", 2), None);
        assert_eq!(canonical_mask(b"0 2", 2), None);
        assert_eq!(canonical_mask(b"0\t1", 2), None);
        assert_eq!(canonical_mask(b"0 1 0", 2), None);
    }

    #[test]
    fn plain_integer_lines() {
        let mut out = [0i32; 4];
        assert_eq!(plain_integers(b"0 10 -7 3 ", &mut out), Some(4));
        assert_eq!(out, [0, 10, -7, 3]);
        assert_eq!(plain_integers(b"0 1 2 3 4", &mut out), None, "too many");
        assert_eq!(plain_integers(b"0 1.5", &mut out), None);
        assert_eq!(plain_integers(b"0 -", &mut out), None);
        assert_eq!(plain_integers(b"0 1234567890", &mut out), None);
        assert_eq!(
            plain_integers(b"0 123456789", &mut out),
            None,
            "nine digits go the general way"
        );
        assert_eq!(plain_integers(b"12345678 -8765432 7", &mut out), Some(3));
        assert_eq!(out[..3], [12345678, -8765432, 7]);
        assert_eq!(
            plain_integers(b"1 -87654321", &mut out),
            None,
            "eight digits after a sign go the general way"
        );
        assert_eq!(
            plain_integers(b"12345678", &mut out),
            Some(1),
            "eight digits filling the word at the end"
        );
        assert_eq!(plain_integers(b"12345678 1", &mut out), Some(2));
        assert_eq!(out[..2], [12345678, 1]);
        assert_eq!(plain_integers(b"-5 10000000 0 99 ", &mut out), Some(4));
        assert_eq!(out, [-5, 10000000, 0, 99]);
        assert_eq!(plain_integers(b"1 2 3e5 4", &mut out), None);
        assert_eq!(plain_integers(b"1 2 3\xff4 4", &mut out), None);
        assert_eq!(plain_integers(b"1 --2", &mut out), None);
        assert_eq!(plain_integers(b"1 +2", &mut out), None);
        assert_eq!(plain_integers(b"", &mut out), Some(0));
        assert_eq!(plain_integers(b"   ", &mut out), Some(0));
        assert_eq!(plain_integers(b"  5   -6 ", &mut out), Some(2));
        assert_eq!(out[..2], [5, -6]);
        assert_eq!(
            plain_integers(b"\t5\t-6", &mut out),
            None,
            "tabs go the general way"
        );
        assert_eq!(
            plain_integers(b"1\x0b2", &mut out),
            None,
            "other white space goes the general way"
        );
        // Long runs of spaces, and tokens that fill a whole word.
        let long: String = (0..4).map(|k| format!("{}{k}", " ".repeat(60))).collect();
        assert_eq!(plain_integers(long.as_bytes(), &mut out), Some(4));
        assert_eq!(out, [0, 1, 2, 3]);
        let straddle = format!("{}12345678 7", " ".repeat(60));
        assert_eq!(plain_integers(straddle.as_bytes(), &mut out), Some(2));
        assert_eq!(out[..2], [12345678, 7]);
        assert_eq!(
            plain_integers(" 1".repeat(300).as_bytes(), &mut out),
            None,
            "more tokens than `out` holds"
        );
    }

    /// The SWAR path agrees with the plain parser on every token shape it accepts.
    #[test]
    fn swar_matches_scalar_parsing() {
        let mut seed = 7u64;
        for _ in 0..20_000 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let negative = seed & 1 == 1;
            let digits = 1 + (seed >> 60) as u32 % if negative { 7 } else { 8 };
            let v = ((seed >> 8) % 10u64.pow(digits)) as i64 * if negative { -1 } else { 1 };
            let line = format!("{v} {v}      ");
            let mut out = [0i32; 2];
            assert_eq!(plain_integers(line.as_bytes(), &mut out), Some(2), "{line}");
            assert_eq!(out, [v as i32, v as i32], "{line}");
        }
    }

    #[test]
    fn integers_print_like_display() {
        for v in [0i64, 7, -7, 10, 1234567, -9_000_000_000, i64::MIN, i64::MAX] {
            let mut out = Vec::new();
            push_int(&mut out, v);
            assert_eq!(String::from_utf8(out).expect("ascii"), v.to_string());
        }
    }

    #[test]
    fn small_values_print_like_display() {
        for v in -1200..=1200 {
            for x in [v as f32, v as f32 + 0.5, -0.0] {
                let want = (x.fract() == 0.0 && x.abs() <= 999.0).then(|| format!("{} ", x as i32));
                let got = small_value_word(x).map(|(word, len)| {
                    String::from_utf8(word.to_le_bytes()[..len].to_vec()).expect("ascii")
                });
                assert_eq!(got, want, "{x}");
                if let Some((word, len)) = small_value_word(x) {
                    assert_eq!(word >> (8 * len), 0, "{x}: nothing past the form");
                }
            }
        }
        assert_eq!(small_value_word(f32::NAN), None);
        assert_eq!(small_value_word(f32::INFINITY), None);
    }

    #[test]
    fn integers_with_a_space_print_like_display() {
        let mut cases = vec![i64::MIN, i64::MAX, i64::MIN + 1, -1, 0, 1];
        let mut p = 1i64;
        for _ in 0..18 {
            cases.extend([p - 1, p, p + 1, -p + 1, -p, -p - 1]);
            p *= 10;
        }
        cases.extend((-12_345..12_345).step_by(7));
        let mut out = b"x".to_vec();
        let mut want = String::from("x");
        for v in cases {
            push_int_space(&mut out, v);
            want.push_str(&format!("{v} "));
            assert_eq!(std::str::from_utf8(&out).expect("ascii"), want, "{v}");
        }
    }
}
