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
        stdin_is_open()?;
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

/// Fails with EBADF when standard input was closed (`<&-`), which would otherwise read as
/// empty text (see [`closed_at_start`]).
///
/// # Errors
/// Standard input is not open.
pub fn stdin_is_open() -> io::Result<()> {
    if closed_at_start(0) {
        return Err(io::Error::from_raw_os_error(EBADF));
    }
    Ok(())
}

/// `EBADF`, "Bad file descriptor": what reading or writing a closed descriptor gives.
pub(crate) const EBADF: i32 = 9;

/// Whether standard descriptor `fd` (0, 1 or 2) was closed when the program started.
///
/// The Rust runtime opens `/dev/null` on a standard descriptor that is closed at start,
/// read-write; a shell's `</dev/null` or `>/dev/null` opens it read-only or write-only. So
/// `/dev/null` opened read-write there is a closed descriptor (Linux, through `/proc`;
/// elsewhere this says `false`).
pub(crate) fn closed_at_start(fd: u32) -> bool {
    if !cfg!(target_os = "linux") {
        return false;
    }
    let null = std::fs::read_link(format!("/proc/self/fd/{fd}"))
        .is_ok_and(|p| p == Path::new("/dev/null"));
    if !null {
        return false;
    }
    let Ok(info) = std::fs::read_to_string(format!("/proc/self/fdinfo/{fd}")) else {
        return false;
    };
    info.lines()
        .find_map(|l| l.strip_prefix("flags:"))
        .and_then(|f| u32::from_str_radix(f.trim(), 8).ok())
        // O_ACCMODE 3, O_RDWR 2.
        .is_some_and(|flags| flags & 3 == 2)
}

/// Reads all of an input into memory, up to `max` bytes.
///
/// # Errors
/// Reading fails, or the input is larger than `max`.
pub(crate) fn read_limited(input: &mut Input, max: u64) -> io::Result<Vec<u8>> {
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
