//! Reading a recording into features as it is read: WAV of any rate, mono or stereo (the
//! channels are averaged), 8/16/24/32-bit integer or 32-bit float, through hound; any other
//! format through ffmpeg (a separate program, found on PATH), which converts it to a
//! temporary 16 kHz mono WAV.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::AlignError;
use super::features::{Extractor, Features};

/// The Debian package that provides ffmpeg, for messages.
pub(crate) const FFMPEG_PACKAGE: &str = "ffmpeg";

/// The longest recording read, seconds (ten hours: 3.6 M frames, about 200 MB of features).
pub(crate) const MAX_SECONDS: f64 = 36_000.0;

/// Samples handed to the feature extractor at a time, per channel.
const BLOCK: usize = 4096;

/// A recording's features, its sample rate and its length.
#[derive(Clone, Debug)]
pub struct Recording {
    /// Its features.
    pub features: Features,
    /// Samples per second (of the file read: ffmpeg's output for other formats).
    pub sample_rate: u32,
    /// Length, seconds.
    pub seconds: f64,
}

fn ffmpeg_on_path() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

/// Reads `path` (converting it with ffmpeg into `tmp` if hound cannot read it); `upper_hz`
/// gives the mel bands' top for the file's sample rate.
///
/// # Errors
/// The file cannot be opened, is no audio hound or ffmpeg reads, ffmpeg is needed and
/// missing, or it is longer than [`MAX_SECONDS`].
pub fn read(
    path: &Path,
    tmp: &Path,
    upper_hz: &dyn Fn(u32) -> f64,
) -> Result<Recording, AlignError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| AlignError::Io {
        path: shown.clone(),
        why: e.to_string(),
    })?;
    match hound::WavReader::new(std::io::BufReader::new(file)) {
        Ok(reader) => from_wav(reader, &shown, upper_hz),
        Err(hound_error) => {
            let Some(ffmpeg) = ffmpeg_on_path() else {
                return Err(AlignError::NeedsFfmpeg {
                    path: shown,
                    why: hound_error.to_string(),
                });
            };
            let wav = tmp.join("recording.wav");
            let out = Command::new(&ffmpeg)
                .args(["-v", "error", "-nostdin", "-y", "-i"])
                .arg(path)
                .args([
                    "-vn",
                    "-ac",
                    "1",
                    "-ar",
                    "16000",
                    "-c:a",
                    "pcm_s16le",
                    "-f",
                    "wav",
                ])
                .arg(&wav)
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .output()
                .map_err(|e| AlignError::Io {
                    path: ffmpeg.display().to_string(),
                    why: e.to_string(),
                })?;
            if !out.status.success() {
                let said = String::from_utf8_lossy(&out.stderr);
                return Err(AlignError::Unreadable {
                    path: shown,
                    why: format!(
                        "not a WAV ({hound_error}), and ffmpeg could not read it: {}",
                        said.lines().last().unwrap_or("no message").trim()
                    ),
                });
            }
            let reader = hound::WavReader::open(&wav).map_err(|e| AlignError::Unreadable {
                path: shown.clone(),
                why: format!("ffmpeg's conversion is unreadable: {e}"),
            })?;
            let r = from_wav(reader, &shown, upper_hz);
            let _ = std::fs::remove_file(&wav);
            r
        }
    }
}

fn from_wav<R: std::io::Read>(
    reader: hound::WavReader<R>,
    shown: &str,
    upper_hz: &dyn Fn(u32) -> f64,
) -> Result<Recording, AlignError> {
    let spec = reader.spec();
    let bad = |why: String| AlignError::Unreadable {
        path: shown.to_owned(),
        why,
    };
    if spec.channels == 0 || !(4000..=384_000).contains(&spec.sample_rate) {
        return Err(bad(format!(
            "{} channels at {} Hz; expected 1 or more channels at 4 to 384 kHz",
            spec.channels, spec.sample_rate
        )));
    }
    let channels = usize::from(spec.channels);
    let mut x = Extractor::new(spec.sample_rate, upper_hz(spec.sample_rate));
    let mut block: Vec<f32> = Vec::with_capacity(BLOCK);
    let mut frame_sum = 0f32;
    let mut in_frame = 0usize;
    let mut count = 0u64;
    let max = (MAX_SECONDS * f64::from(spec.sample_rate)) as u64;
    let mut push = |v: f32, block: &mut Vec<f32>, x: &mut Extractor| -> Result<(), AlignError> {
        frame_sum += v;
        in_frame += 1;
        if in_frame == channels {
            block.push(frame_sum / channels as f32);
            frame_sum = 0.0;
            in_frame = 0;
            count += 1;
            if count > max {
                return Err(bad(format!("longer than {MAX_SECONDS} s")));
            }
            if block.len() == BLOCK {
                x.push(block);
                block.clear();
            }
        }
        Ok(())
    };
    match spec.sample_format {
        hound::SampleFormat::Float => {
            for s in reader.into_samples::<f32>() {
                let v =
                    s.map_err(|e| bad(format!("its samples end early or cannot be read ({e})")))?;
                push(if v.is_finite() { v } else { 0.0 }, &mut block, &mut x)?;
            }
        }
        hound::SampleFormat::Int => {
            let scale = 1.0 / (1u64 << (spec.bits_per_sample.clamp(1, 32) - 1)) as f32;
            for s in reader.into_samples::<i32>() {
                let v =
                    s.map_err(|e| bad(format!("its samples end early or cannot be read ({e})")))?;
                push(v as f32 * scale, &mut block, &mut x)?;
            }
        }
    }
    x.push(&block);
    let seconds = count as f64 / f64::from(spec.sample_rate);
    Ok(Recording {
        features: x.finish(),
        sample_rate: spec.sample_rate,
        seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(path: &Path, spec: hound::WavSpec, seconds: f64) {
        let mut w = hound::WavWriter::create(path, spec).expect("create");
        let n = (seconds * f64::from(spec.sample_rate)) as usize;
        for k in 0..n {
            let v = 0.25
                * (2.0 * std::f64::consts::PI * 220.0 * k as f64 / f64::from(spec.sample_rate))
                    .sin();
            for _ in 0..spec.channels {
                match (spec.sample_format, spec.bits_per_sample) {
                    (hound::SampleFormat::Float, _) => w.write_sample(v as f32).expect("write"),
                    (_, 16) => w.write_sample((v * 32767.0) as i16).expect("write"),
                    (_, bits) => w
                        .write_sample((v * f64::from((1i32 << (bits - 1)) - 1)) as i32)
                        .expect("write"),
                }
            }
        }
        w.finalize().expect("finalize");
    }

    #[test]
    fn every_common_wav_reads_alike() {
        let dir = tempfile::tempdir().expect("temp");
        let mut energies = Vec::new();
        for (rate, channels, bits, format) in [
            (16_000, 1, 16, hound::SampleFormat::Int),
            (44_100, 2, 16, hound::SampleFormat::Int),
            (48_000, 1, 24, hound::SampleFormat::Int),
            (22_050, 2, 32, hound::SampleFormat::Float),
        ] {
            let p = dir.path().join(format!("{rate}_{channels}_{bits}.wav"));
            let spec = hound::WavSpec {
                channels,
                sample_rate: rate,
                bits_per_sample: bits,
                sample_format: format,
            };
            write(&p, spec, 0.5);
            let r = read(&p, dir.path(), &|_| 7600.0).expect("reads");
            assert!((r.seconds - 0.5).abs() < 1e-3, "{p:?} {}", r.seconds);
            assert!((r.features.frames.len() as i64 - 50).abs() <= 1);
            energies.push(r.features.energy_db[25]);
        }
        // The same tone, the same level (-15 dB: RMS 0.25 / sqrt 2), whatever the format.
        for e in &energies {
            assert!((e + 15.05).abs() < 0.3, "{energies:?}");
        }
    }

    #[test]
    fn an_unreadable_file_says_why() {
        let dir = tempfile::tempdir().expect("temp");
        let p = dir.path().join("x.wav");
        std::fs::write(&p, b"not audio at all").expect("write");
        let e = read(&p, dir.path(), &|_| 7600.0).expect_err("refused");
        let text = e.to_string();
        assert!(text.contains("x.wav"), "{text}");
        // A WAV cut short says so.
        let whole = dir.path().join("whole.wav");
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: 16_000,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        write(&whole, spec, 0.5);
        let bytes = std::fs::read(&whole).expect("read");
        let cut = dir.path().join("cut.wav");
        std::fs::write(&cut, &bytes[..bytes.len() / 2 + 1]).expect("write");
        let e = read(&cut, dir.path(), &|_| 7600.0).expect_err("cut short");
        assert!(e.to_string().contains("end early"), "{e}");
        let missing =
            read(&dir.path().join("none.wav"), dir.path(), &|_| 7600.0).expect_err("missing");
        assert!(matches!(missing, AlignError::Io { .. }), "{missing}");
    }
}
