//! eSpeak NG as a separate program (it is GPL-3.0; it is never linked): finding it, and
//! saying one syllable at a time into WAV files read back with hound.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The Debian package that provides the program, for messages.
pub(crate) const PACKAGE: &str = "espeak-ng";

/// The voice: Mandarin read from tone-numbered pinyin, so the syllables the front end chose
/// (polyphones included) are said as written.
pub(crate) const VOICE: &str = "cmn-latn-pinyin";

/// eSpeak NG's default speed, words (here syllables) a minute.
pub(crate) const DEFAULT_SPEED: u32 = 175;

/// The speeds eSpeak NG accepts.
pub(crate) const SPEEDS: std::ops::RangeInclusive<u32> = 80..=450;

/// Why speech could not be synthesized.
#[derive(Debug, thiserror::Error)]
pub enum EspeakError {
    /// The program is not on PATH (or not at the given path).
    #[error(
        "{0} was not found{1}; install Debian's `{PACKAGE}` package (apt-get install {PACKAGE}) or give --espeak PATH"
    )]
    NotFound(String, String),
    /// The program could not be started.
    #[error("cannot run {program}: {source}")]
    Start {
        /// The program.
        program: String,
        /// Why.
        source: std::io::Error,
    },
    /// The program failed for a syllable.
    #[error("{program} failed to say `{text}` ({status}){message}")]
    Failed {
        /// The program.
        program: String,
        /// What it was asked to say.
        text: String,
        /// Its exit status.
        status: String,
        /// What it printed on standard error, if anything.
        message: String,
    },
    /// Its WAV could not be read, or is not 16-bit mono PCM.
    #[error("{program} wrote an unusable WAV for `{text}`: {why}")]
    BadWav {
        /// The program.
        program: String,
        /// What it was asked to say.
        text: String,
        /// Why.
        why: String,
    },
    /// The program did not end within its time limit (it was stopped).
    #[error(
        "{program} did not finish saying `{text}` within {limit:.0?} (the time limit; {env} sets another); it was stopped",
        env = crate::program::TIME_LIMIT_ENV
    )]
    TimedOut {
        /// The program.
        program: String,
        /// What it was asked to say.
        text: String,
        /// The limit.
        limit: std::time::Duration,
    },
    /// A temporary file could not be made.
    #[error("cannot make a temporary folder for the audio: {0}")]
    Temp(std::io::Error),
}

/// The eSpeak NG program to run.
#[derive(Clone, Debug)]
pub struct Espeak {
    program: PathBuf,
}

/// One clip of speech: 16-bit samples at `sample_rate`.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    /// Samples per second.
    pub sample_rate: u32,
    /// The samples, mono.
    pub samples: Vec<i16>,
}

/// What to say: tone-numbered pinyin and a speed in words a minute.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Request {
    /// The text (`ba1`).
    pub text: String,
    /// Words a minute, within [`SPEEDS`].
    pub speed: u32,
}

impl Espeak {
    /// `explicit` if given (it must exist), else `espeak-ng` found on PATH.
    ///
    /// # Errors
    /// [`EspeakError::NotFound`].
    pub fn find(explicit: Option<&Path>) -> Result<Espeak, EspeakError> {
        if let Some(p) = explicit {
            // A bare name (`--espeak espeak-ng`) is looked for on PATH, as a shell would.
            if p.components().count() == 1 && !p.exists() {
                return on_path(p.as_os_str()).ok_or_else(|| {
                    EspeakError::NotFound(p.display().to_string(), " on PATH".into())
                });
            }
            return if p.is_dir() {
                Err(EspeakError::NotFound(
                    p.display().to_string(),
                    " (it is a folder, not the program)".into(),
                ))
            } else if p.is_file() {
                Ok(Espeak {
                    program: p.to_path_buf(),
                })
            } else {
                Err(EspeakError::NotFound(
                    p.display().to_string(),
                    String::new(),
                ))
            };
        }
        on_path("espeak-ng".as_ref())
            .ok_or_else(|| EspeakError::NotFound("espeak-ng".into(), " on PATH".into()))
    }

    /// The program's path.
    pub fn program(&self) -> &Path {
        &self.program
    }

    /// Says each request into its own clip, `jobs` programs at a time, in the order given.
    /// Temporary files go into `dir`.
    ///
    /// # Errors
    /// The first request the program could not say (or whose output is unusable).
    pub(crate) fn say_all(
        &self,
        requests: &[Request],
        dir: &Path,
        jobs: usize,
    ) -> Result<Vec<Clip>, EspeakError> {
        let mut clips = Vec::with_capacity(requests.len());
        for (chunk_index, chunk) in requests.chunks(jobs.max(1)).enumerate() {
            let mut running = Vec::with_capacity(chunk.len());
            for (k, r) in chunk.iter().enumerate() {
                let wav = dir.join(format!("{}.wav", chunk_index * jobs.max(1) + k));
                let mut child = Command::new(&self.program)
                    .args(["-v", VOICE, "-z", "-s", &r.speed.to_string(), "-w"])
                    .arg(&wav)
                    .arg("--")
                    .arg(&r.text)
                    .stdin(Stdio::null())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|source| EspeakError::Start {
                        program: self.program.display().to_string(),
                        source,
                    })?;
                let stderr = child.stderr.take().map(crate::program::Stderr::read);
                running.push((r, wav, child, stderr));
            }
            let limit = crate::program::time_limit(ESPEAK_TIME_LIMIT);
            let mut running = running.into_iter();
            while let Some((r, wav, mut child, stderr)) = running.next() {
                let waited = crate::program::wait_for(&mut child, limit);
                let waited = match waited {
                    Ok(Some(status)) => Ok(status),
                    Ok(None) => Err(EspeakError::TimedOut {
                        program: self.program.display().to_string(),
                        text: r.text.clone(),
                        limit,
                    }),
                    Err(source) => Err(EspeakError::Start {
                        program: self.program.display().to_string(),
                        source,
                    }),
                };
                let status = match waited {
                    Ok(s) => s,
                    Err(e) => {
                        // The others of the chunk are not waited for.
                        for (_, _, mut c, _) in running {
                            let _ = c.kill();
                            let _ = c.wait();
                        }
                        return Err(e);
                    }
                };
                if !status.success() {
                    // A child of the program may hold its standard error: not waited for long.
                    let stderr = stderr
                        .map(|e| e.take(crate::program::STDERR_GRACE))
                        .unwrap_or_default();
                    let first = crate::program::first_line(&stderr);
                    return Err(EspeakError::Failed {
                        program: self.program.display().to_string(),
                        text: r.text.clone(),
                        status: status.to_string(),
                        message: if first.is_empty() {
                            String::new()
                        } else {
                            format!(": {first}")
                        },
                    });
                }
                clips.push(read_clip(&wav).map_err(|why| EspeakError::BadWav {
                    program: self.program.display().to_string(),
                    text: r.text.clone(),
                    why,
                })?);
                let _ = std::fs::remove_file(&wav);
            }
        }
        Ok(clips)
    }
}

/// How long eSpeak NG may take to say one syllable (unless
/// [`crate::program::TIME_LIMIT_ENV`] says otherwise): it takes milliseconds.
pub(crate) const ESPEAK_TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(30);

/// The sample rates a clip may have (eSpeak NG writes 22,050 a second); a rate outside
/// them would make a syllable last minutes, or nothing.
pub(crate) const SAMPLE_RATES: std::ops::RangeInclusive<u32> = 8_000..=192_000;

/// The program found on PATH as `name`, if it is an executable file there.
fn on_path(name: &std::ffi::OsStr) -> Option<Espeak> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .map(|dir| dir.join(name))
        .find(|p| is_executable(p))
        .map(|program| Espeak { program })
}

/// The longest clip read back, samples (a syllable is well under a second; this is 30 s at
/// 48 kHz), so a misbehaving program cannot make us allocate without bound.
const MAX_CLIP_SAMPLES: u32 = 48_000 * 30;

fn read_clip(path: &Path) -> Result<Clip, String> {
    // Not a FIFO, device or folder left at the path: opening one could wait for ever.
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_file() => {}
        Ok(_) => return Err("it is not a regular file (a FIFO, a device or a link?)".into()),
        Err(e) => return Err(e.to_string()),
    }
    let reader = hound::WavReader::open(path).map_err(|e| e.to_string())?;
    let spec = reader.spec();
    if !SAMPLE_RATES.contains(&spec.sample_rate) {
        return Err(format!(
            "{} samples a second; expected {} to {}",
            spec.sample_rate,
            SAMPLE_RATES.start(),
            SAMPLE_RATES.end()
        ));
    }
    if spec.channels != 1
        || spec.bits_per_sample != 16
        || spec.sample_format != hound::SampleFormat::Int
    {
        return Err(format!(
            "{} channels, {}-bit {:?}; expected 16-bit mono PCM",
            spec.channels, spec.bits_per_sample, spec.sample_format
        ));
    }
    if reader.len() > MAX_CLIP_SAMPLES {
        return Err(format!("{} samples is more than a syllable", reader.len()));
    }
    let samples = reader
        .into_samples::<i16>()
        .collect::<Result<Vec<i16>, _>>()
        .map_err(|e| e.to_string())?;
    Ok(Clip {
        sample_rate: spec.sample_rate,
        samples,
    })
}

#[cfg(unix)]
fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt as _;
    p.metadata()
        .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(not(unix))]
fn is_executable(p: &Path) -> bool {
    p.is_file()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_program_names_the_package() {
        let e = Espeak::find(Some(Path::new("/nonexistent/espeak-ng"))).expect_err("missing");
        let text = e.to_string();
        assert!(text.contains("apt-get install espeak-ng"), "{text}");
        assert!(text.contains("/nonexistent/espeak-ng"), "{text}");
    }

    #[test]
    fn clips_must_be_16_bit_mono() {
        let dir = tempfile::tempdir().expect("temp");
        let path = dir.path().join("x.wav");
        let spec = hound::WavSpec {
            channels: 2,
            sample_rate: 22050,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut w = hound::WavWriter::create(&path, spec).expect("create");
        w.write_sample(0i16).expect("write");
        w.write_sample(0i16).expect("write");
        w.finalize().expect("finalize");
        assert!(read_clip(&path).expect_err("stereo").contains("2 channels"));
        let spec = hound::WavSpec {
            channels: 1,
            ..spec
        };
        let mut w = hound::WavWriter::create(&path, spec).expect("create");
        for s in [1i16, -2, 3] {
            w.write_sample(s).expect("write");
        }
        w.finalize().expect("finalize");
        assert_eq!(
            read_clip(&path).expect("mono"),
            Clip {
                sample_rate: 22050,
                samples: vec![1, -2, 3]
            }
        );
    }
}
