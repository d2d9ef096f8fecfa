//! Decoding input bytes: UTF-8 (with or without BOM), UTF-16 LE/BE with BOM, and GB18030
//! (which covers GBK and GB2312), detected or named.

use encoding_rs::{Encoding, GB18030, UTF_8, UTF_16BE, UTF_16LE};

/// Text encodings the front end reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TextEncoding {
    /// A BOM decides; else UTF-8 if the bytes are valid UTF-8; else GB18030.
    #[default]
    Auto,
    /// UTF-8.
    Utf8,
    /// UTF-16, little-endian unless a BOM says otherwise.
    Utf16Le,
    /// UTF-16, big-endian unless a BOM says otherwise.
    Utf16Be,
    /// GB18030 (a superset of GBK and GB2312).
    Gb18030,
}

impl TextEncoding {
    /// Parses an encoding name: `auto`, `utf-8`, `utf-16le`, `utf-16be`, `utf-16` (LE),
    /// `gb18030`, `gbk`, `gb2312`. Case-insensitive.
    pub fn from_name(name: &str) -> Option<TextEncoding> {
        Some(match name.to_ascii_lowercase().replace('_', "-").as_str() {
            "auto" => TextEncoding::Auto,
            "utf-8" | "utf8" => TextEncoding::Utf8,
            "utf-16" | "utf-16le" | "utf16" | "utf16le" => TextEncoding::Utf16Le,
            "utf-16be" | "utf16be" => TextEncoding::Utf16Be,
            "gb18030" | "gbk" | "gb2312" | "cp936" => TextEncoding::Gb18030,
            _ => return None,
        })
    }
}

/// Bytes that are not text in the chosen encoding.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "{line}:{column}: the input is not valid {encoding} (first bad byte at offset {offset}); give --encoding"
)]
pub struct DecodeError {
    /// The encoding tried.
    pub encoding: &'static str,
    /// Byte offset of the first undecodable sequence (approximate for UTF-16).
    pub offset: usize,
    /// Its line, 1-based.
    pub line: u32,
    /// Its column in characters, 1-based.
    pub column: u32,
}

impl DecodeError {
    /// The error after the good text `prefix`.
    fn after(prefix: &str, encoding: &'static str, offset: usize) -> DecodeError {
        let line = prefix.matches('\n').count() + 1;
        let last = prefix.rfind('\n').map_or(prefix, |k| &prefix[k + 1..]);
        DecodeError {
            encoding,
            offset,
            line: u32::try_from(line).unwrap_or(u32::MAX),
            column: u32::try_from(last.chars().count() + 1).unwrap_or(u32::MAX),
        }
    }
}

fn strict(bytes: &[u8], enc: &'static Encoding) -> Result<String, DecodeError> {
    let (text, had_errors) = enc.decode_without_bom_handling(bytes);
    if had_errors {
        let bad = text.find('\u{FFFD}').unwrap_or(0);
        // Approximate: the decoded prefix length in the source encoding.
        let offset = enc.encode(&text[..bad]).0.len();
        return Err(DecodeError::after(&text[..bad], enc.name(), offset));
    }
    Ok(text.into_owned())
}

/// Decodes `bytes` (a BOM, when present, always wins and is removed).
///
/// # Errors
/// The bytes are not valid in the encoding (no replacement characters are invented).
pub fn decode(bytes: &[u8], encoding: TextEncoding) -> Result<String, DecodeError> {
    if let Some((enc, bom)) = Encoding::for_bom(bytes) {
        return strict(&bytes[bom..], enc);
    }
    match encoding {
        TextEncoding::Utf8 => strict(bytes, UTF_8),
        TextEncoding::Utf16Le => strict(bytes, UTF_16LE),
        TextEncoding::Utf16Be => strict(bytes, UTF_16BE),
        TextEncoding::Gb18030 => strict(bytes, GB18030),
        TextEncoding::Auto => match std::str::from_utf8(bytes) {
            Ok(s) => Ok(s.to_owned()),
            Err(e) => strict(bytes, GB18030).map_err(|_| {
                let good = &bytes[..e.valid_up_to()];
                DecodeError::after(
                    std::str::from_utf8(good).unwrap_or_default(),
                    "UTF-8 or GB18030",
                    e.valid_up_to(),
                )
            }),
        },
    }
}

/// Where automatic detection gave up on UTF-8 and read the bytes as GB18030 instead.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fallback {
    /// Byte offset of the first byte that is not UTF-8.
    pub offset: usize,
    /// Its line, 1-based.
    pub line: u32,
    /// Its column in characters, 1-based.
    pub column: u32,
}

/// [`decode`], also saying where [`TextEncoding::Auto`] fell back from UTF-8 to GB18030
/// (`None` when it did not), so that the caller can say so: text that is UTF-8 but for
/// one stray byte reads as something else entirely in GB18030.
///
/// # Errors
/// As [`decode`].
pub fn decode_noting(
    bytes: &[u8],
    encoding: TextEncoding,
) -> Result<(String, Option<Fallback>), DecodeError> {
    if encoding != TextEncoding::Auto || Encoding::for_bom(bytes).is_some() {
        return decode(bytes, encoding).map(|t| (t, None));
    }
    match std::str::from_utf8(bytes) {
        Ok(_) => decode(bytes, encoding).map(|t| (t, None)),
        Err(e) => {
            let text = decode(bytes, encoding)?;
            let good = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or_default();
            let at = DecodeError::after(good, "UTF-8", e.valid_up_to());
            Ok((
                text,
                Some(Fallback {
                    offset: at.offset,
                    line: at.line,
                    column: at.column,
                }),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fallback_to_gb18030_is_noted() {
        // UTF-8 `你好` and a line end, then one pair that is not UTF-8: all of it is valid
        // GB18030, and reads as something else.
        let mut bytes = "你好\n".as_bytes().to_vec();
        bytes.extend([0xB0, 0xA1]);
        let (text, note) = decode_noting(&bytes, TextEncoding::Auto).expect("GB18030 reads it");
        assert!(!text.starts_with("你好"), "{text}");
        let note = note.expect("noted");
        assert_eq!((note.line, note.column, note.offset), (2, 1, 7));
        let (_, none) = decode_noting("你好".as_bytes(), TextEncoding::Auto).expect("UTF-8");
        assert!(none.is_none());
        let (_, named) = decode_noting(&bytes, TextEncoding::Gb18030).expect("named");
        assert!(named.is_none(), "a named encoding is no fallback");
    }

    #[test]
    fn boms_utf8_and_gb18030() {
        let text = "你好，世界";
        assert_eq!(
            decode(text.as_bytes(), TextEncoding::Auto).as_deref(),
            Ok(text)
        );
        let mut bom8 = vec![0xEF, 0xBB, 0xBF];
        bom8.extend_from_slice(text.as_bytes());
        assert_eq!(decode(&bom8, TextEncoding::Auto).as_deref(), Ok(text));
        let mut le = vec![0xFF, 0xFE];
        le.extend(text.encode_utf16().flat_map(u16::to_le_bytes));
        assert_eq!(decode(&le, TextEncoding::Auto).as_deref(), Ok(text));
        let mut be = vec![0xFE, 0xFF];
        be.extend(text.encode_utf16().flat_map(u16::to_be_bytes));
        assert_eq!(decode(&be, TextEncoding::Auto).as_deref(), Ok(text));
        let (gb, _, _) = GB18030.encode(text);
        assert!(std::str::from_utf8(&gb).is_err());
        assert_eq!(decode(&gb, TextEncoding::Auto).as_deref(), Ok(text));
        assert_eq!(decode(&gb, TextEncoding::Gb18030).as_deref(), Ok(text));
        assert!(decode(&gb, TextEncoding::Utf8).is_err());
        assert!(decode(&[0xFF, 0xFF, 0xFF], TextEncoding::Auto).is_err());
        assert_eq!(TextEncoding::from_name("GBK"), Some(TextEncoding::Gb18030));
    }
}
