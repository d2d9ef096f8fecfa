//! Writing outputs, all or nothing: to standard output (held in memory and written when
//! complete), or to a file (a temporary file in the same folder, renamed over the target
//! only when everything was written), so that an error never leaves partial output behind
//! or clobbers an existing file.
//!
//! What is at the path decides how: a symbolic link is followed (the temporary file is
//! made beside its target, and the link stays); a device, FIFO or socket (`/dev/null`, a
//! terminal, a named pipe) is written in place, as the output is produced (it cannot be
//! replaced, and holding a large output for it would cost its size in memory); anything
//! else is replaced atomically. New files get the usual mode, 0666 less the umask.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::Context;

/// Where an output really goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Destination {
    /// A regular file (or none yet): written beside it and renamed onto this path, which
    /// has every symbolic link resolved.
    File(PathBuf),
    /// A device, FIFO or socket: written in place.
    Special(PathBuf),
}

/// The most symbolic links followed for one path.
const MAX_LINKS: usize = 40;

/// Resolves `path` through symbolic links (dangling ones too) and says how to write it.
///
/// # Errors
/// A loop of links, or a link that cannot be read.
pub(crate) fn destination(path: &Path) -> io::Result<Destination> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            Ok(m) if !m.is_file() && !m.is_dir() => return Ok(Destination::Special(p)),
            _ => return Ok(Destination::File(p)),
        }
    }
    Err(io::Error::other(format!(
        "{}: more than {MAX_LINKS} symbolic links",
        path.display()
    )))
}

/// The folder a temporary file for `target` goes in.
pub(crate) fn parent_of(target: &Path) -> PathBuf {
    match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A builder for temporary outputs: hidden (`.fap-partial-…`) and, once renamed into
/// place, with the mode a new file gets (0666, or 0777 for a folder, less the umask).
pub(crate) fn temp_builder(folder: bool) -> tempfile::Builder<'static, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(".fap-partial-");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        b.permissions(std::fs::Permissions::from_mode(if folder {
            0o777
        } else {
            0o666
        }));
    }
    #[cfg(not(unix))]
    let _ = folder;
    b
}

/// Fails with EBADF when standard output was closed (`>&-`): writes to it would then go
/// nowhere without a word (the Rust runtime opens `/dev/null` in its place), and the
/// program would report success for output that went nowhere.
///
/// # Errors
/// Standard output is not open.
pub fn stdout_is_open() -> io::Result<()> {
    if crate::input::closed_at_start(1) {
        return Err(io::Error::from_raw_os_error(crate::input::EBADF));
    }
    Ok(())
}

/// Where output goes.
pub enum OutputSink {
    /// Standard output, written as the output is produced (every program checks its input
    /// before it writes the first byte, so an invalid input writes nothing; a stream of any
    /// length goes through in constant memory).
    Stdout(BufWriter<io::Stdout>),
    /// A temporary file that becomes `target` on [`OutputSink::commit`].
    File {
        /// The temporary file.
        temp: BufWriter<tempfile::NamedTempFile>,
        /// The final path.
        target: PathBuf,
    },
    /// A device, FIFO or socket, written as the output is produced.
    Special(BufWriter<std::fs::File>, PathBuf),
}

impl OutputSink {
    /// Standard output for `None` or `-`, otherwise a temporary file beside `path` (or,
    /// for a device, FIFO or socket, the path itself, opened for writing).
    ///
    /// # Errors
    /// The temporary file cannot be created (e.g. the folder does not exist).
    pub fn create(path: Option<&Path>) -> anyhow::Result<OutputSink> {
        match path {
            None => OutputSink::stdout(),
            Some(p) if p.as_os_str() == "-" => OutputSink::stdout(),
            Some(p) => {
                check_output(p)?;
                match destination(p).with_context(|| format!("cannot write {}", p.display()))? {
                    Destination::Special(d) => {
                        let f = std::fs::OpenOptions::new()
                            .write(true)
                            .open(&d)
                            .with_context(|| format!("cannot open {}", d.display()))?;
                        Ok(OutputSink::Special(
                            BufWriter::with_capacity(64 * 1024, f),
                            d,
                        ))
                    }
                    Destination::File(target) => {
                        let dir = parent_of(&target);
                        let temp = temp_builder(false).tempfile_in(&dir).with_context(|| {
                            format!("cannot create a file in {}", dir.display())
                        })?;
                        crate::signals::register(temp.path());
                        Ok(OutputSink::File {
                            temp: BufWriter::with_capacity(64 * 1024, temp),
                            target,
                        })
                    }
                }
            }
        }
    }

    fn stdout() -> anyhow::Result<OutputSink> {
        stdout_is_open().context("cannot write to standard output")?;
        Ok(OutputSink::Stdout(BufWriter::with_capacity(
            64 * 1024,
            io::stdout(),
        )))
    }

    /// Flushes, and for a file renames the temporary file over the target.
    ///
    /// # Errors
    /// Flushing or renaming fails.
    pub fn commit(self) -> anyhow::Result<()> {
        match self {
            OutputSink::Stdout(mut w) => w.flush().context("cannot write to standard output"),
            OutputSink::Special(mut w, path) => w
                .flush()
                .with_context(|| format!("cannot write {}", path.display())),
            OutputSink::File { temp, target } => {
                let temp = temp
                    .into_inner()
                    .map_err(|e| e.into_error())
                    .with_context(|| format!("cannot write {}", target.display()))?;
                temp.as_file()
                    .sync_all()
                    .with_context(|| format!("cannot write {}", target.display()))?;
                let path = temp.path().to_path_buf();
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

/// Writes `bytes` into a device, FIFO or socket at `path`, in place.
///
/// # Errors
/// It cannot be opened or written.
pub(crate) fn write_special(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    f.write_all(bytes)
        .and_then(|()| f.flush())
        .with_context(|| format!("cannot write {}", path.display()))
}

impl Write for OutputSink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            OutputSink::Stdout(w) => w.write(buf),
            OutputSink::Special(w, _) => w.write(buf),
            OutputSink::File { temp, .. } => temp.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            OutputSink::Stdout(w) => w.write_all(buf),
            OutputSink::Special(w, _) => w.write_all(buf),
            OutputSink::File { temp, .. } => temp.write_all(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            OutputSink::Stdout(w) => w.flush(),
            OutputSink::Special(w, _) => w.flush(),
            OutputSink::File { temp, .. } => temp.flush(),
        }
    }
}

/// Writes `bytes` to `path` all at once: a temporary file beside it, renamed into place.
///
/// # Errors
/// The file cannot be created, written or renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let mut out = OutputSink::create(Some(path))?;
    out.write_all(bytes)
        .with_context(|| format!("cannot write {}", path.display()))?;
    out.commit()
}

/// Several files written all or nothing (an `.obj` with its `.mtl` and textures, an
/// exported face): each is written whole into a temporary file beside its target as it is
/// added, and only [`FileSet::commit`] renames them all into place. If anything fails
/// before that (a full disk, say), dropping the set removes every temporary file, and no
/// target is touched.
#[derive(Default)]
pub struct FileSet {
    pending: Vec<OutputSink>,
}

impl FileSet {
    /// An empty set.
    pub fn new() -> FileSet {
        FileSet::default()
    }

    /// Writes `bytes` for `path` (into its temporary file, flushed to the disk, so that a
    /// full disk shows here).
    ///
    /// # Errors
    /// `path` is an input, or the temporary file cannot be created or written.
    pub fn add(&mut self, path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
        let mut out = OutputSink::create(Some(path))?;
        out.write_all(bytes)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if let OutputSink::File { temp, target } = &mut out {
            temp.flush()
                .and_then(|()| temp.get_ref().as_file().sync_all())
                .with_context(|| format!("cannot write {}", target.display()))?;
        }
        self.pending.push(out);
        Ok(())
    }

    /// Renames every file into place, in the order added.
    ///
    /// # Errors
    /// A rename fails (the files renamed before it stay).
    pub fn commit(self) -> anyhow::Result<()> {
        for out in self.pending {
            out.commit()?;
        }
        Ok(())
    }
}

/// What identifies a file that exists: its device and inode (or, where there are none,
/// its resolved path). Symbolic links are followed, and hard links give the same key.
#[derive(Clone, Debug, PartialEq, Eq)]
enum FileKey {
    /// An existing file: device and inode.
    Inode(u64, u64),
    /// A file that does not exist (yet): its absolute path, with its folder resolved.
    Path(PathBuf),
}

fn file_key(p: &Path) -> Option<FileKey> {
    if let Ok(m) = std::fs::metadata(p) {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt as _;
            return Some(FileKey::Inode(m.dev(), m.ino()));
        }
        #[cfg(not(unix))]
        {
            let _ = m;
            return p.canonicalize().ok().map(FileKey::Path);
        }
    }
    // Not there (or a dangling link): where writing it would put the file.
    let target = match destination(p).ok()? {
        Destination::File(t) | Destination::Special(t) => t,
    };
    let name = target.file_name()?;
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
        _ => std::env::current_dir().ok()?,
    };
    Some(FileKey::Path(dir.join(name)))
}

/// Whether `a` and `b` are the same file: compared by device and inode where both exist
/// (through symbolic links and hard links alike), otherwise by where writing them would
/// put the file (links followed, folders resolved). Path strings are never compared.
pub(crate) fn same_file(a: &Path, b: &Path) -> bool {
    match (file_key(a), file_key(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// The inputs of this run, as [`protect_input`] registered them: no output may be written
/// over one.
static INPUTS: Mutex<Vec<(u64, u64, PathBuf)>> = Mutex::new(Vec::new());

/// Registers `path` as an input of this run: from now on every output (through
/// [`OutputSink::create`], [`write_atomic`], [`check_output`]) that is the same file,
/// however it is named, is refused. Only regular files are kept (`-`, devices and FIFOs
/// cannot be replaced); a path that does not exist is ignored.
pub fn protect_input(path: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        if path.as_os_str() == "-" {
            return;
        }
        let Ok(m) = std::fs::metadata(path) else {
            return;
        };
        if !m.is_file() {
            return;
        }
        let mut g = match INPUTS.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        if !g.iter().any(|(d, i, _)| (*d, *i) == (m.dev(), m.ino())) {
            g.push((m.dev(), m.ino(), path.to_path_buf()));
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// Refuses an output at `target` that is one of the inputs [`protect_input`] registered
/// (the same file, through symbolic or hard links), so that no program ever replaces
/// what it reads.
///
/// # Errors
/// A message naming the output and the input it would replace.
pub fn check_output(target: &Path) -> anyhow::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        let Ok(m) = std::fs::metadata(target) else {
            return Ok(());
        };
        let g = match INPUTS.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        if let Some((_, _, input)) = g.iter().find(|(d, i, _)| (*d, *i) == (m.dev(), m.ino())) {
            if input == target {
                anyhow::bail!(
                    "{}: is the input; writing it would destroy the input, so choose another output",
                    target.display()
                );
            }
            anyhow::bail!(
                "{}: is the input {} (the same file); writing it would destroy the input, so choose another output",
                target.display(),
                input.display()
            );
        }
    }
    #[cfg(not(unix))]
    let _ = target;
    Ok(())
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

    #[test]
    fn a_file_set_is_written_all_or_nothing() {
        let dir = tempfile::tempdir().expect("temp");
        let a = dir.path().join("a.obj");
        let b = dir.path().join("b.mtl");
        let mut set = FileSet::new();
        set.add(&a, b"a").expect("a");
        set.add(&b, b"b").expect("b");
        // A failure (here a folder that is not there) before the commit: nothing is left.
        let err = set.add(&dir.path().join("missing/c.png"), b"c");
        assert!(err.is_err());
        drop(set);
        let left: Vec<_> = std::fs::read_dir(dir.path()).expect("dir").collect();
        assert!(left.is_empty(), "{left:?}");
        let mut set = FileSet::new();
        set.add(&a, b"a").expect("a");
        set.add(&b, b"b").expect("b");
        set.commit().expect("commit");
        assert_eq!(std::fs::read(&a).expect("a"), b"a");
        assert_eq!(std::fs::read(&b).expect("b"), b"b");
    }

    #[test]
    fn files_are_compared_through_links() {
        let dir = tempfile::tempdir().expect("temp");
        let a = dir.path().join("a.fap");
        std::fs::write(&a, "x").expect("write");
        let soft = dir.path().join("soft.gif");
        let hard = dir.path().join("hard.csv");
        std::os::unix::fs::symlink(&a, &soft).expect("symlink");
        std::fs::hard_link(&a, &hard).expect("hard link");
        assert!(same_file(&a, &soft));
        assert!(same_file(&hard, &soft));
        assert!(!same_file(&a, &dir.path().join("other.fap")));
        // A dangling link is where writing it would create the file.
        let dangling = dir.path().join("dangling.json");
        std::os::unix::fs::symlink(dir.path().join("new.json"), &dangling).expect("symlink");
        std::fs::create_dir(dir.path().join("sub")).expect("mkdir");
        assert!(same_file(&dangling, &dir.path().join("sub/../new.json")));

        protect_input(&a);
        let e = check_output(&soft).expect_err("the input");
        assert!(e.to_string().contains("is the input"), "{e}");
        assert!(check_output(&dir.path().join("other.fap")).is_ok());
    }
}
