//! The GLB container (glTF 2.0 §4.4): a 12-byte header, a JSON chunk and an optional BIN
//! chunk, every length checked against the bytes really there. Also the `data:` URIs of a
//! `.gltf` file's buffers and images.

use super::error::{GlbError, Kind};

/// `glTF` read as a little-endian u32.
const MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The chunks of a GLB file, borrowed from its bytes.
#[derive(Debug)]
pub(crate) struct Chunks<'a> {
    /// The JSON chunk.
    pub json: &'a [u8],
    /// The BIN chunk, when there is one.
    pub bin: Option<&'a [u8]>,
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// True if `bytes` start like a GLB file (and not like glTF JSON).
pub(crate) fn is_glb(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC)
}

/// Splits a GLB file into its chunks.
///
/// # Errors
/// The magic is not `glTF`, the version is not 2, the header's length disagrees with the
/// file's, or a chunk runs past the end ([`Kind::Truncated`]).
pub(crate) fn split(bytes: &[u8]) -> Result<Chunks<'_>, GlbError> {
    if bytes.len() < 12 {
        return Err(GlbError::new(
            Kind::Truncated,
            format!(
                "the file has {} bytes: a GLB file starts with a 12-byte header",
                bytes.len()
            ),
        ));
    }
    if !is_glb(bytes) {
        return Err(GlbError::new(
            Kind::Magic,
            format!(
                "the file starts with {:?}, not the GLB magic \"glTF\"",
                String::from_utf8_lossy(&bytes[..4])
            ),
        ));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(GlbError::new(
            Kind::Unsupported,
            format!("GLB version {version}: only glTF 2.0 (version 2) is read"),
        ));
    }
    let declared = u32_at(bytes, 8).unwrap_or(0) as usize;
    if declared > bytes.len() {
        return Err(GlbError::new(
            Kind::Truncated,
            format!(
                "the header says the file has {declared} bytes, but it has {}: it was cut short",
                bytes.len()
            ),
        ));
    }
    if declared < 20 {
        return Err(GlbError::new(
            Kind::Truncated,
            format!("the header gives a length of {declared} bytes: too short for a JSON chunk"),
        ));
    }
    let body = &bytes[..declared];
    let mut at = 12usize;
    let mut json: Option<&[u8]> = None;
    let mut bin = None;
    while at < body.len() {
        let (Some(len), Some(ty)) = (u32_at(body, at), u32_at(body, at + 4)) else {
            return Err(GlbError::new(
                Kind::Truncated,
                format!("a chunk header at byte {at} runs past the end of the file"),
            ));
        };
        let start = at + 8;
        // `len` is at most 4 GiB and `start` at most the file's length: no overflow on
        // 64-bit targets, and checked on others.
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= body.len())
            .ok_or_else(|| {
                GlbError::new(
                    Kind::Truncated,
                    format!(
                        "the chunk at byte {at} declares {len} bytes, but only {} follow: the file was cut short",
                        body.len().saturating_sub(start)
                    ),
                )
            })?;
        let data = &body[start..end];
        if at == 12 {
            if ty != CHUNK_JSON {
                return Err(GlbError::new(
                    Kind::Invalid,
                    "the first chunk is not the JSON chunk".to_owned(),
                ));
            }
            json = Some(data);
        } else if ty == CHUNK_BIN && bin.is_none() {
            bin = Some(data);
        }
        // Other chunks are skipped, as the specification asks.
        // Chunks are 4-byte aligned; a last chunk without padding still ends the file.
        at = end.div_ceil(4) * 4;
    }
    let json = json.ok_or_else(|| GlbError::new(Kind::Truncated, "no JSON chunk".to_owned()))?;
    Ok(Chunks { json, bin })
}

/// The bytes of a `data:` URI (`data:[<type>][;base64],<data>`), or `None` when `uri` is
/// not a `data:` URI.
///
/// # Errors
/// The URI is not base64, or its base64 is malformed.
pub(crate) fn data_uri(uri: &str) -> Option<Result<Vec<u8>, GlbError>> {
    let rest = uri.strip_prefix("data:")?;
    let Some((head, data)) = rest.split_once(',') else {
        return Some(Err(GlbError::new(
            Kind::Invalid,
            "a data: URI without a comma before its data".to_owned(),
        )));
    };
    if !head.ends_with(";base64") {
        return Some(Err(GlbError::new(
            Kind::Unsupported,
            "a data: URI that is not base64".to_owned(),
        )));
    }
    Some(base64(data.as_bytes()).ok_or_else(|| {
        GlbError::new(
            Kind::Invalid,
            "a data: URI whose base64 is malformed".to_owned(),
        )
    }))
}

/// Decodes standard base64 (RFC 4648 §4), padding optional; `None` on any other byte.
fn base64(text: &[u8]) -> Option<Vec<u8>> {
    fn value(c: u8) -> Option<u32> {
        Some(u32::from(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        }))
    }
    let text = text
        .strip_suffix(b"==")
        .or_else(|| text.strip_suffix(b"="))
        .unwrap_or(text);
    if text.len() % 4 == 1 {
        return None;
    }
    // The output is 3/4 of the text, which is already in memory.
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 2);
    for group in text.chunks(4) {
        let mut acc = 0u32;
        for &c in group {
            acc = (acc << 6) | value(c)?;
        }
        let bytes = (group.len() * 6) / 8;
        acc <<= 6 * (4 - group.len() as u32);
        out.extend_from_slice(&acc.to_be_bytes()[1..=bytes]);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_with_and_without_padding() {
        assert_eq!(base64(b"aGVsbG8=").as_deref(), Some(&b"hello"[..]));
        assert_eq!(base64(b"aGVsbG8").as_deref(), Some(&b"hello"[..]));
        assert_eq!(base64(b"aGk=").as_deref(), Some(&b"hi"[..]));
        assert_eq!(base64(b"AAEC").as_deref(), Some(&[0u8, 1, 2][..]));
        assert_eq!(base64(b"").as_deref(), Some(&[][..]));
        assert!(base64(b"a").is_none());
        assert!(base64(b"aG!k").is_none());
    }

    #[test]
    fn chunks_are_checked_against_the_file() {
        let mut glb = b"glTF".to_vec();
        glb.extend_from_slice(&2u32.to_le_bytes());
        glb.extend_from_slice(&24u32.to_le_bytes());
        glb.extend_from_slice(&4u32.to_le_bytes());
        glb.extend_from_slice(&CHUNK_JSON.to_le_bytes());
        glb.extend_from_slice(b"{}  ");
        let c = split(&glb).expect("a GLB");
        assert_eq!(c.json, b"{}  ");
        assert!(c.bin.is_none());
        assert_eq!(split(&glb[..20]).expect_err("cut").kind(), Kind::Truncated);
        let mut long = glb.clone();
        long[12..16].copy_from_slice(&4000u32.to_le_bytes());
        assert_eq!(split(&long).expect_err("chunk").kind(), Kind::Truncated);
        let mut magic = glb.clone();
        magic[0] = b'x';
        assert_eq!(split(&magic).expect_err("magic").kind(), Kind::Magic);
    }
}
