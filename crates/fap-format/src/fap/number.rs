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
    NotInt,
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
        return Int::NotInt;
    }
    let mut v: i64 = 0;
    for &b in digits {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return Int::NotInt;
        }
        v = match v.checked_mul(10).and_then(|v| v.checked_add(i64::from(d))) {
            Some(v) => v,
            None => {
                if digits.iter().all(u8::is_ascii_digit) {
                    return Int::Overflow { negative };
                }
                return Int::NotInt;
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
    let numeric = tok.iter().all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'));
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
    if v.is_finite() { Ok(v) } else { Err(BadValue::NonFinite) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_with_offsets() {
        let got: Vec<_> = Tokens::new(b" 0\t1  -2\r").map(|(i, t)| (i, t.to_vec())).collect();
        assert_eq!(got, vec![(1, b"0".to_vec()), (3, b"1".to_vec()), (6, b"-2".to_vec())]);
        assert_eq!(count_tokens(b" 0\t1  -2\r"), 3);
        assert_eq!(count_tokens(b""), 0);
    }

    #[test]
    fn integers() {
        assert_eq!(parse_int(b"0"), Int::Value(0));
        assert_eq!(parse_int(b"-17"), Int::Value(-17));
        assert_eq!(parse_int(b"+5"), Int::Value(5));
        assert_eq!(parse_int(b"99999999999999999999"), Int::Overflow { negative: false });
        assert_eq!(parse_int(b"-99999999999999999999"), Int::Overflow { negative: true });
        for bad in [&b""[..], b"-", b"1.0", b"abc", b"1e3", b"0x10"] {
            assert_eq!(parse_int(bad), Int::NotInt, "{bad:?}");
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
