//! The audio track: where a syllable's sound is in its clip (energy envelope), and the
//! track built from clips and silences with fades at every edge (no clicks), normalised
//! in level without clipping, written as 16-bit PCM WAV with hound.

/// Length of one envelope window, seconds.
pub(crate) const WINDOW_S: f64 = 0.005;

/// The sound of a clip starts and ends where its envelope crosses this share of its
/// loudest window (about −26 dB).
pub(crate) const SOUND_THRESHOLD: f64 = 0.05;

/// A vowel is under way where the envelope first reaches this share of the loudest
/// window (−6 dB): the end of a nasal, liquid or fricative initial.
pub(crate) const VOWEL_THRESHOLD: f64 = 0.5;

/// Length of the raised-cosine fade at each edge of a clip, seconds.
pub(crate) const FADE_S: f64 = 0.005;

/// The RMS level the whole track is brought to, full scale = 1 (−20 dBFS) ...
pub(crate) const TARGET_RMS: f64 = 0.1;

/// ... unless its peak would then pass this (−1 dBFS).
pub(crate) const PEAK_LIMIT: f64 = 0.891;

/// Where the sound is in a clip, in samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Extent {
    /// First sample of the sound.
    pub onset: usize,
    /// First sample of the vowel (at or after `onset`).
    pub release: usize,
    /// One past the last sample of the sound.
    pub offset: usize,
}

/// RMS of each window of `samples` (full scale 1), `window` samples a window.
fn envelope(samples: &[i16], window: usize) -> Vec<f64> {
    samples
        .chunks(window.max(1))
        .map(|w| {
            let sum: f64 = w.iter().map(|&s| (f64::from(s) / 32768.0).powi(2)).sum();
            (sum / w.len() as f64).sqrt()
        })
        .collect()
}

/// Finds the sound in a clip, or `None` if it is silent.
pub fn measure(samples: &[i16], sample_rate: u32) -> Option<Extent> {
    let window = ((f64::from(sample_rate) * WINDOW_S).round() as usize).max(1);
    let env = envelope(samples, window);
    let peak = env.iter().copied().fold(0.0, f64::max);
    // Quieter than 1/1000 of full scale (−60 dBFS) throughout: nothing was said.
    if peak < 1e-3 {
        return None;
    }
    let on = env.iter().position(|&e| e >= peak * SOUND_THRESHOLD)?;
    let off = env.iter().rposition(|&e| e >= peak * SOUND_THRESHOLD)? + 1;
    let rise = env[on..off]
        .iter()
        .position(|&e| e >= peak * VOWEL_THRESHOLD)
        .map_or(on, |k| on + k);
    Some(Extent {
        onset: on * window,
        release: rise * window,
        offset: (off * window).min(samples.len()),
    })
}

/// A mono track being assembled, samples as floats (full scale 1).
#[derive(Clone, Debug)]
pub struct Track {
    sample_rate: u32,
    samples: Vec<f32>,
}

impl Track {
    /// An empty track at `sample_rate`.
    pub fn new(sample_rate: u32) -> Track {
        Track {
            sample_rate,
            samples: Vec::new(),
        }
    }

    /// Samples per second.
    pub fn sample_rate(&self) -> u32 {
        self.sample_rate
    }

    /// The length so far, seconds.
    pub fn seconds(&self) -> f64 {
        self.samples.len() as f64 / f64::from(self.sample_rate)
    }

    /// The samples.
    pub fn samples(&self) -> &[f32] {
        &self.samples
    }

    fn samples_for(&self, seconds: f64) -> usize {
        (seconds.max(0.0) * f64::from(self.sample_rate)).round() as usize
    }

    /// Appends `seconds` of silence.
    pub fn silence(&mut self, seconds: f64) {
        let n = self.samples_for(seconds);
        self.samples.resize(self.samples.len() + n, 0.0);
    }

    /// Appends `clip[from..to]`, faded in and out over [`FADE_S`]; returns the time, in
    /// seconds, at which it starts.
    pub fn clip(&mut self, clip: &[i16], from: usize, to: usize) -> f64 {
        let start = self.seconds();
        let part = clip.get(from..to.min(clip.len())).unwrap_or(&[]);
        let fade = self.samples_for(FADE_S).min(part.len() / 2);
        let len = part.len();
        self.samples.extend(part.iter().enumerate().map(|(k, &s)| {
            let edge = k.min(len - 1 - k);
            let gain = if edge < fade {
                // Raised cosine from 0 at the edge to 1 after `fade` samples.
                0.5 - 0.5 * (std::f64::consts::PI * (edge as f64 + 0.5) / fade as f64).cos()
            } else {
                1.0
            };
            (f64::from(s) / 32768.0 * gain) as f32
        }));
        start
    }

    /// Pads with silence (or cuts) to exactly `seconds`.
    pub fn set_length(&mut self, seconds: f64) {
        let n = self.samples_for(seconds);
        self.samples.resize(n, 0.0);
    }

    /// Brings the RMS level to [`TARGET_RMS`], or less where the peak would pass
    /// [`PEAK_LIMIT`]; returns the gain applied. A silent track is left as it is.
    pub fn normalise(&mut self) -> f64 {
        let peak = self
            .samples
            .iter()
            .fold(0.0f64, |m, &s| m.max(f64::from(s.abs())));
        if peak == 0.0 {
            return 1.0;
        }
        let rms = (self
            .samples
            .iter()
            .map(|&s| f64::from(s) * f64::from(s))
            .sum::<f64>()
            / self.samples.len() as f64)
            .sqrt();
        let gain = (TARGET_RMS / rms).min(PEAK_LIMIT / peak);
        for s in &mut self.samples {
            *s = (f64::from(*s) * gain) as f32;
        }
        gain
    }

    /// The track as a 16-bit PCM mono WAV file.
    ///
    /// # Errors
    /// Only if hound fails (it writes into memory).
    pub fn to_wav(&self) -> Result<Vec<u8>, hound::Error> {
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: self.sample_rate,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut bytes = std::io::Cursor::new(Vec::with_capacity(44 + 2 * self.samples.len()));
        let mut w = hound::WavWriter::new(&mut bytes, spec)?;
        {
            let mut w16 = w.get_i16_writer(u32::try_from(self.samples.len()).unwrap_or(u32::MAX));
            for &s in self.samples.iter().take(u32::MAX as usize) {
                w16.write_sample((f64::from(s) * 32767.0).round().clamp(-32768.0, 32767.0) as i16);
            }
            w16.flush()?;
        }
        w.finalize()?;
        Ok(bytes.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 0.1 s of silence, 0.05 s of a quiet buzz, 0.2 s of a loud tone, 0.1 s of silence.
    fn syllable(rate: u32) -> Vec<i16> {
        let n = |s: f64| (s * f64::from(rate)) as usize;
        let tone = |amp: f64, k: usize| {
            (amp * (2.0 * std::f64::consts::PI * 200.0 * k as f64 / f64::from(rate)).sin()) as i16
        };
        let mut v = vec![0i16; n(0.1)];
        v.extend((0..n(0.05)).map(|k| tone(3000.0, k)));
        v.extend((0..n(0.2)).map(|k| tone(20000.0, k)));
        v.extend(vec![0i16; n(0.1)]);
        v
    }

    #[test]
    fn finds_onset_release_and_offset() {
        let rate = 22050;
        let e = measure(&syllable(rate), rate).expect("sound");
        let s = |k: usize| k as f64 / f64::from(rate);
        assert!((s(e.onset) - 0.1).abs() < 0.006, "{e:?}");
        assert!((s(e.release) - 0.15).abs() < 0.006, "{e:?}");
        assert!((s(e.offset) - 0.35).abs() < 0.006, "{e:?}");
        assert_eq!(measure(&vec![0i16; 5000], rate), None);
        assert_eq!(measure(&[], rate), None);
    }

    #[test]
    fn clips_are_faded_at_both_edges_and_placed_in_time() {
        let rate = 22050;
        let clip = vec![20000i16; 2205];
        let mut t = Track::new(rate);
        t.silence(0.5);
        let start = t.clip(&clip, 0, clip.len());
        assert!((start - 0.5).abs() < 1e-9);
        let s = t.samples();
        let first = s[11025];
        let last = s[s.len() - 1];
        assert!(first.abs() < 0.01 && last.abs() < 0.01, "{first} {last}");
        // The middle is untouched.
        assert!((s[11025 + 1100] - 20000.0 / 32768.0).abs() < 1e-6);
        // No step anywhere bigger than a fade allows.
        let step = s
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0f32, f32::max);
        assert!(step < 0.2, "{step}");
        t.set_length(1.0);
        // One second at 22 050 samples a second.
        assert_eq!(t.samples().len(), 22050);
    }

    #[test]
    fn normalising_never_clips() {
        let mut t = Track::new(8000);
        let mut clip = vec![100i16; 800];
        clip[400] = 30000;
        t.clip(&clip, 0, clip.len());
        let gain = t.normalise();
        let peak = t.samples().iter().fold(0.0f32, |m, s| m.max(s.abs()));
        assert!(peak <= PEAK_LIMIT as f32 + 1e-6, "{peak} (gain {gain})");
        let wav = t.to_wav().expect("wav");
        let r = hound::WavReader::new(&wav[..]).expect("reads back");
        assert_eq!(r.spec().bits_per_sample, 16);
        // Every sample of the 800 of the clip, none added or dropped.
        assert_eq!(r.len(), 800);
    }
}
