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
            return if p.is_file() {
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
        let path = std::env::var_os("PATH").unwrap_or_default();
        std::env::split_paths(&path)
            .map(|dir| dir.join("espeak-ng"))
            .find(|p| is_executable(p))
            .map(|program| Espeak { program })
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
                let child = Command::new(&self.program)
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
                running.push((r, wav, child));
            }
            for (r, wav, child) in running {
                let out = child
                    .wait_with_output()
                    .map_err(|source| EspeakError::Start {
                        program: self.program.display().to_string(),
                        source,
                    })?;
                if !out.status.success() {
                    let text = String::from_utf8_lossy(&out.stderr);
                    let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
                    return Err(EspeakError::Failed {
                        program: self.program.display().to_string(),
                        text: r.text.clone(),
                        status: out.status.to_string(),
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

/// The longest clip read back, samples (a syllable is well under a second; this is 30 s at
/// 48 kHz), so a misbehaving program cannot make us allocate without bound.
const MAX_CLIP_SAMPLES: u32 = 48_000 * 30;

fn read_clip(path: &Path) -> Result<Clip, String> {
    let reader = hound::WavReader::open(path).map_err(|e| e.to_string())?;
    let spec = reader.spec();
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
