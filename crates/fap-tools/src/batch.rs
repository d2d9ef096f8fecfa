//! Batches: several inputs, one output each in an `--out-dir` folder. Every input is
//! attempted; each failure is reported as it happens; the exit status is the worst one
//! (2 if any input could not be read or written, else 1 if any was invalid, else 0).

use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

use crate::exit::{self, Failure};

/// One input of a batch and the file its output goes to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Job {
    /// The input as given.
    pub input: PathBuf,
    /// `DIR/<input's file stem>.<extension>`.
    pub output: PathBuf,
}

/// The output path of `input` in `dir`: the input's file stem with `extension`.
pub(crate) fn output_path(dir: &Path, input: &Path, extension: &str) -> PathBuf {
    let mut name: OsString = input
        .file_stem()
        .map_or_else(|| OsString::from("output"), OsString::from);
    name.push(".");
    name.push(extension);
    dir.join(name)
}

/// Plans a batch: creates `dir` if needed and names each input's output there, with the
/// extension `extension(input)` gives.
///
/// # Errors
/// A usage error (exit 2), before any input is read: `-` among the inputs (standard input
/// has no name to name an output after), two inputs that would write the same output, an
/// output that would replace one of the inputs, or a folder that cannot be created.
pub fn plan(
    inputs: &[PathBuf],
    dir: &Path,
    extension: impl Fn(&Path) -> &'static str,
) -> Result<Vec<Job>, Failure> {
    if inputs.iter().any(|p| p.as_os_str() == "-") {
        return Err(Failure::usage(
            "--out-dir names each output after its input, so `-` (standard input) cannot be one of the inputs",
        ));
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::io(format!("{}: cannot create the folder: {e}", dir.display())))?;
    let canonical_dir = dir
        .canonicalize()
        .map_err(|e| Failure::io(format!("{}: {e}", dir.display())))?;
    let mut jobs = Vec::with_capacity(inputs.len());
    // Outputs by their canonical file name in the folder, to find collisions.
    let mut taken: HashMap<PathBuf, &Path> = HashMap::with_capacity(inputs.len());
    for input in inputs {
        let output = output_path(dir, input, extension(input));
        let key = output_path(&canonical_dir, input, extension(input));
        if let Some(earlier) = taken.insert(key.clone(), input) {
            return Err(Failure::usage(format!(
                "{} and {} would both be written to {}; convert them into different folders",
                earlier.display(),
                input.display(),
                output.display()
            )));
        }
        // Compared as files (device and inode), so a link in the folder that points at an
        // input, or another input of the batch, is caught as well as the input itself.
        if let Some(victim) = inputs.iter().find(|i| crate::output::same_file(&output, i)) {
            return Err(Failure::usage(if victim == input {
                format!(
                    "the output for {} would replace the input itself; choose another --out-dir",
                    input.display()
                )
            } else {
                format!(
                    "the output for {} ({}) would replace the input {}; choose another --out-dir",
                    input.display(),
                    output.display(),
                    victim.display()
                )
            }));
        }
        jobs.push(Job {
            input: input.clone(),
            output,
        });
    }
    Ok(jobs)
}

/// The outcomes of a batch so far.
#[derive(Debug, Default)]
pub struct Tally {
    /// Inputs that succeeded.
    pub ok: usize,
    /// Inputs with invalid content (exit 1).
    pub invalid: usize,
    /// Inputs that could not be read or written (exit 2).
    pub io: usize,
}

impl Tally {
    /// Counts one outcome, printing a failure as `program: message`.
    pub fn record(&mut self, program: &str, outcome: Result<(), Failure>) {
        match outcome {
            Ok(()) => self.ok += 1,
            Err(Failure::Invalid(e)) => {
                eprintln!("{program}: {e:#}");
                self.invalid += 1;
            }
            // A usage error that shows only at one input (a flag its kind of file does
            // not take) is counted with the inputs that could not be handled (exit 2).
            Err(Failure::Usage(e) | Failure::Io(e)) => {
                eprintln!("{program}: {e:#}");
                self.io += 1;
            }
        }
    }

    /// The batch's exit status: the worst outcome.
    pub fn exit_code(&self) -> u8 {
        if self.io > 0 {
            exit::USAGE_OR_IO
        } else if self.invalid > 0 {
            exit::INVALID
        } else {
            exit::OK
        }
    }

    /// The summary line: `N inputs: A <done>, B failed (C invalid, D unreadable or unwritable)`.
    pub fn summary(&self, done: &str) -> String {
        let total = self.ok + self.invalid + self.io;
        let inputs = if total == 1 { "input" } else { "inputs" };
        let failed = self.invalid + self.io;
        if failed == 0 {
            format!("{total} {inputs}: {} {done}", self.ok)
        } else {
            format!(
                "{total} {inputs}: {} {done}, {failed} failed ({} invalid, {} not readable or writable)",
                self.ok, self.invalid, self.io
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_are_named_after_inputs() {
        assert_eq!(
            output_path(Path::new("out"), Path::new("a/b/x.fap"), "json"),
            PathBuf::from("out/x.json")
        );
        assert_eq!(
            output_path(Path::new("out"), Path::new("noext"), "fap"),
            PathBuf::from("out/noext.fap")
        );
        assert_eq!(
            output_path(Path::new("out"), Path::new("a.b.ssml"), "fap"),
            PathBuf::from("out/a.b.fap")
        );
    }

    #[test]
    fn plan_refuses_collisions_stdin_and_overwriting_an_input() {
        let dir = tempfile::tempdir().expect("temp");
        let a = dir.path().join("a");
        let b = dir.path().join("b");
        std::fs::create_dir_all(&a).expect("mkdir");
        std::fs::create_dir_all(&b).expect("mkdir");
        let xa = a.join("x.fap");
        let xb = b.join("x.fap");
        std::fs::write(&xa, "").expect("write");
        std::fs::write(&xb, "").expect("write");
        let out = dir.path().join("out/deep");
        let ext = |_: &Path| "json";

        let jobs = plan(std::slice::from_ref(&xa), &out, ext).expect("plans");
        assert_eq!(jobs[0].output, out.join("x.json"));
        assert!(out.is_dir(), "the folder is created");

        let same_name = plan(&[xa.clone(), xb.clone()], &out, ext);
        assert!(matches!(same_name, Err(Failure::Usage(_))));

        let stdin = plan(&[PathBuf::from("-")], &out, ext);
        assert!(matches!(stdin, Err(Failure::Usage(_))));

        let onto_itself = plan(std::slice::from_ref(&xa), &a, |_: &Path| "fap");
        assert!(matches!(onto_itself, Err(Failure::Usage(_))));
    }

    #[test]
    fn the_worst_outcome_wins() {
        let mut t = Tally::default();
        t.record("p", Ok(()));
        assert_eq!(t.exit_code(), exit::OK);
        assert_eq!(t.summary("converted"), "1 input: 1 converted");
        t.record("p", Err(Failure::invalid("bad")));
        assert_eq!(t.exit_code(), exit::INVALID);
        t.record("p", Err(Failure::io("gone")));
        assert_eq!(t.exit_code(), exit::USAGE_OR_IO);
        t.record("p", Err(Failure::usage("--name applies to FAP streams")));
        assert_eq!(t.exit_code(), exit::USAGE_OR_IO);
        assert_eq!(
            t.summary("converted"),
            "4 inputs: 1 converted, 3 failed (1 invalid, 2 not readable or writable)"
        );
    }
}
