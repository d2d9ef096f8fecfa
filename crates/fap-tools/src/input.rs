//! Opening inputs: a path, or `-` for standard input.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Read};
use std::path::Path;

/// An opened input and the name to show for it.
pub struct Input {
    /// `path` as given, or `<stdin>`.
    pub name: String,
    /// The buffered reader.
    pub reader: Box<dyn BufRead>,
}

/// Opens `path`, or standard input for `-`.
///
/// # Errors
/// The file cannot be opened.
pub fn open(path: &Path) -> io::Result<Input> {
    if path.as_os_str() == "-" {
        return Ok(Input {
            name: "<stdin>".to_owned(),
            reader: Box::new(BufReader::with_capacity(64 * 1024, io::stdin())),
        });
    }
    let file = File::open(path)?;
    crate::output::protect_input(path);
    if file.metadata()?.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "is a directory",
        ));
    }
    Ok(Input {
        name: path.display().to_string(),
        reader: Box::new(BufReader::with_capacity(64 * 1024, file)),
    })
}

/// Reads all of an input into memory, up to `max` bytes.
///
/// # Errors
/// Reading fails, or the input is larger than `max`.
pub fn read_limited(input: &mut Input, max: u64) -> io::Result<Vec<u8>> {
    let mut buf = Vec::new();
    (&mut input.reader).take(max + 1).read_to_end(&mut buf)?;
    if buf.len() as u64 > max {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("larger than the {max}-byte limit for this input"),
        ));
    }
    Ok(buf)
}

/// Opens `path` (or standard input for `-`) and reads it whole, up to `max` bytes: its
/// display name and bytes.
///
/// # Errors
/// Opening or reading fails, or the input is larger than `max`; the message names the input.
pub fn read_all(path: &Path, max: u64) -> anyhow::Result<(String, Vec<u8>)> {
    let mut input =
        open(path).map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    let bytes = read_limited(&mut input, max)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", input.name))?;
    Ok((input.name, bytes))
}

/// The line and column (1-based, in characters) of byte `offset` of `bytes`, where the bytes
/// before it are UTF-8 (`offset` as `Utf8Error::valid_up_to` gives it).
pub fn utf8_position(bytes: &[u8], offset: usize) -> (usize, usize) {
    let good = &bytes[..offset.min(bytes.len())];
    let text = String::from_utf8_lossy(good);
    let p = fap_format::pos::position_of(&text, text.len());
    (p.line as usize, p.column as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_of_bad_bytes() {
        let mut v = "ab\n你好".as_bytes().to_vec();
        v.push(0xff);
        let e = std::str::from_utf8(&v).expect_err("bad");
        assert_eq!(utf8_position(&v, e.valid_up_to()), (2, 3));
        assert_eq!(utf8_position(&[0xff], 0), (1, 1));
    }
}
