//! Writing outputs, all or nothing: to standard output (held in memory and written when
//! complete), or to a file (a temporary file in the same folder, renamed over the target
//! only when everything was written), so that an error never leaves partial output behind
//! or clobbers an existing file.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;

/// Where output goes.
pub enum Output {
    /// Standard output, written on [`Output::commit`].
    Stdout(Vec<u8>),
    /// A temporary file that becomes `target` on [`Output::commit`].
    File {
        /// The temporary file.
        temp: BufWriter<tempfile::NamedTempFile>,
        /// The final path.
        target: PathBuf,
    },
}

impl Output {
    /// Standard output for `None` or `-`, otherwise a temporary file beside `path`.
    ///
    /// # Errors
    /// The temporary file cannot be created (e.g. the folder does not exist).
    pub fn create(path: Option<&Path>) -> anyhow::Result<Output> {
        match path {
            None => Ok(Output::Stdout(Vec::new())),
            Some(p) if p.as_os_str() == "-" => Ok(Output::Stdout(Vec::new())),
            Some(p) => {
                let dir = match p.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                let temp = tempfile::Builder::new()
                    .prefix(".fap-partial-")
                    .tempfile_in(&dir)
                    .with_context(|| format!("cannot create a file in {}", dir.display()))?;
                crate::signals::register(temp.path());
                Ok(Output::File {
                    temp: BufWriter::with_capacity(64 * 1024, temp),
                    target: p.to_path_buf(),
                })
            }
        }
    }

    /// Flushes, and for a file renames the temporary file over the target.
    ///
    /// # Errors
    /// Flushing or renaming fails.
    pub fn commit(self) -> anyhow::Result<()> {
        match self {
            Output::Stdout(bytes) => {
                let mut out = io::stdout().lock();
                out.write_all(&bytes)
                    .and_then(|()| out.flush())
                    .context("cannot write to standard output")
            }
            Output::File { temp, target } => {
                let temp = temp
                    .into_inner()
                    .map_err(|e| e.into_error())
                    .with_context(|| format!("cannot write {}", target.display()))?;
                temp.as_file()
                    .sync_all()
                    .with_context(|| format!("cannot write {}", target.display()))?;
                let path = temp.path().to_path_buf();
                // Temporary files are private (0600); outputs get the usual 0644.
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt as _;
                    let _ = temp
                        .as_file()
                        .set_permissions(std::fs::Permissions::from_mode(0o644));
                }
                let done = temp
                    .persist(&target)
                    .map_err(|e| e.error)
                    .with_context(|| format!("cannot write {}", target.display()));
                crate::signals::unregister(&path);
                done.map(|_| ())
            }
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Output::Stdout(w) => w.write(buf),
            Output::File { temp, .. } => temp.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Output::Stdout(w) => w.write_all(buf),
            Output::File { temp, .. } => temp.write_all(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Output::Stdout(_) => Ok(()),
            Output::File { temp, .. } => temp.flush(),
        }
    }
}

/// Writes `bytes` to `path` all at once: a temporary file beside it, renamed into place.
///
/// # Errors
/// The file cannot be created, written or renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let mut out = Output::create(Some(path))?;
    out.write_all(bytes)
        .with_context(|| format!("cannot write {}", path.display()))?;
    out.commit()
}

/// The same file, as far as can be told before writing: both paths made absolute, their
/// folders resolved (symbolic links followed) where they exist.
fn same_file(a: &Path, b: &Path) -> bool {
    let key = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = p.canonicalize() {
            return Some(c);
        }
        let name = p.file_name()?;
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
            _ => std::env::current_dir().ok()?,
        };
        Some(dir.join(name))
    };
    match (key(a), key(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// Checks that no two of `files` (each with the flag that names it) are the same file,
/// so that no output silently replaces another, or an input. `-` (standard input or
/// output) is skipped.
///
/// # Errors
/// A message naming the two flags.
pub fn check_distinct(files: &[(&str, &Path)]) -> Result<(), String> {
    for (i, (flag_a, a)) in files.iter().enumerate() {
        if a.as_os_str() == "-" {
            continue;
        }
        for (flag_b, b) in &files[i + 1..] {
            if b.as_os_str() != "-" && same_file(a, b) {
                return Err(format!(
                    "{flag_a} and {flag_b} name the same file ({}); give each its own",
                    a.display()
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_file_under_two_names_is_refused() {
        let dir = tempfile::tempdir().expect("temp");
        let a = dir.path().join("a.fap");
        std::fs::write(&a, "").expect("write");
        let dotted = dir.path().join(".").join("a.fap");
        assert!(check_distinct(&[("-o", &a), ("--trace", &dotted)]).is_err());
        let new = dir.path().join("new.wav");
        let new2 = dir.path().join("sub/../new.wav");
        std::fs::create_dir(dir.path().join("sub")).expect("mkdir");
        let e = check_distinct(&[("INPUT", &a), ("--audio", &new), ("--timing-out", &new2)])
            .expect_err("same");
        assert!(e.contains("--audio and --timing-out"), "{e}");
        assert!(check_distinct(&[("-o", &a), ("--audio", &new)]).is_ok());
        let dash = Path::new("-");
        assert!(check_distinct(&[("INPUT", dash), ("-o", dash)]).is_ok());
    }
}
