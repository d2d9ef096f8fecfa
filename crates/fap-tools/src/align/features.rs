//! Spectral features of speech for alignment: mel-frequency cepstral coefficients (MFCCs)
//! and the frame's energy, every [`HOP_S`], computed as samples arrive so that a long
//! recording is never held whole.
//!
//! Each frame: [`WINDOW_S`] of samples centred on its time, pre-emphasised (0.97), a Hann
//! window, the power spectrum (realfft), [`MEL_BANDS`] triangular mel bands from
//! [`MIN_HZ`] to the upper frequency given, their logarithm and a DCT-II to [`COEFFS`]
//! coefficients (c0 included: it carries the loudness contour).

use std::sync::Arc;

use realfft::{RealFftPlanner, RealToComplex};

/// Frame step, seconds.
pub(crate) const HOP_S: f64 = 0.010;
/// Frame length, seconds.
pub(crate) const WINDOW_S: f64 = 0.025;
/// Cepstral coefficients per frame: c0 to c3, the broad shape of the spectrum. Measured on
/// eSpeak NG voices, pitch-shifted speech and Crystal TTVS's recording, the higher
/// coefficients (which carry more of the speaker) made matched and mismatched recordings
/// harder to tell apart: with 13, a true recording's path was 0.60 to 0.97 of the
/// backwards reference's; with 4, 0.50 to 0.77, against 0.97 or more for a wrong one.
pub(crate) const COEFFS: usize = 4;
/// Mel bands.
pub(crate) const MEL_BANDS: usize = 26;
/// Lowest frequency of the mel bands, Hz.
pub(crate) const MIN_HZ: f64 = 80.0;
/// Highest frequency of the mel bands when both signals allow it, Hz.
pub(crate) const MAX_HZ: f64 = 7600.0;

/// One frame's coefficients.
pub type Frame = [f32; COEFFS];

/// Features of a signal: one frame every [`HOP_S`], frame k centred at k × [`HOP_S`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Features {
    /// MFCCs.
    pub frames: Vec<Frame>,
    /// Energy of each frame, dB re full scale (−100 for digital silence).
    pub energy_db: Vec<f32>,
}

/// Computes [`Features`] from samples pushed in pieces of any size.
pub(crate) struct Extractor {
    /// Samples a frame, fractional: frame k starts at round(k × hop) samples, so frames
    /// stay exactly [`HOP_S`] apart at any rate.
    hop: f64,
    /// Frames made so far.
    made: u64,
    /// The absolute sample index of `pending[0]`.
    base: u64,
    window: Vec<f32>,
    fft: Arc<dyn RealToComplex<f32>>,
    /// Per band: its first FFT bin and weights.
    bands: Vec<(usize, Vec<f32>)>,
    /// DCT-II matrix, COEFFS × MEL_BANDS.
    dct: Vec<[f32; MEL_BANDS]>,
    pending: Vec<f32>,
    start: usize,
    input: Vec<f32>,
    spectrum: Vec<realfft::num_complex::Complex<f32>>,
    scratch: Vec<realfft::num_complex::Complex<f32>>,
    out: Features,
}

fn hz_to_mel(hz: f64) -> f64 {
    2595.0 * (1.0 + hz / 700.0).log10()
}

fn mel_to_hz(mel: f64) -> f64 {
    700.0 * (10f64.powf(mel / 2595.0) - 1.0)
}

/// The upper band edge for two sample rates: [`MAX_HZ`], or less where either signal has
/// no content (95 % of its Nyquist frequency).
pub fn upper_hz(rate_a: u32, rate_b: u32) -> f64 {
    let nyquist = f64::from(rate_a.min(rate_b)) / 2.0;
    MAX_HZ.min(0.95 * nyquist)
}

impl Extractor {
    /// An extractor for samples at `sample_rate` (at least 4 kHz), bands up to `upper_hz`.
    pub fn new(sample_rate: u32, upper_hz: f64) -> Extractor {
        let rate = f64::from(sample_rate.max(4000));
        let hop = rate * HOP_S;
        let win = ((rate * WINDOW_S).round() as usize).max(2);
        let fft_len = win.next_power_of_two();
        let fft = RealFftPlanner::<f32>::new().plan_fft_forward(fft_len);
        let window = (0..win)
            .map(|k| {
                (0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (win - 1) as f64).cos())
                    as f32
            })
            .collect();
        let bins = fft_len / 2 + 1;
        let bin_hz = rate / fft_len as f64;
        let upper = upper_hz.clamp(MIN_HZ + 200.0, rate / 2.0);
        let (lo, hi) = (hz_to_mel(MIN_HZ), hz_to_mel(upper));
        let edges: Vec<f64> = (0..MEL_BANDS + 2)
            .map(|k| mel_to_hz(lo + (hi - lo) * k as f64 / (MEL_BANDS + 1) as f64))
            .collect();
        let bands = (0..MEL_BANDS)
            .map(|b| {
                let (l, c, r) = (edges[b], edges[b + 1], edges[b + 2]);
                let first = ((l / bin_hz).floor() as usize).min(bins - 1);
                let last = ((r / bin_hz).ceil() as usize).min(bins - 1);
                let weights = (first..=last)
                    .map(|k| {
                        let f = k as f64 * bin_hz;
                        let w = if f <= c {
                            (f - l) / (c - l)
                        } else {
                            (r - f) / (r - c)
                        };
                        w.max(0.0) as f32
                    })
                    .collect();
                (first, weights)
            })
            .collect();
        let dct = (0..COEFFS)
            .map(|q| {
                let mut row = [0f32; MEL_BANDS];
                for (b, w) in row.iter_mut().enumerate() {
                    *w = (std::f64::consts::PI * q as f64 * (b as f64 + 0.5) / MEL_BANDS as f64)
                        .cos() as f32;
                }
                row
            })
            .collect();
        let input = fft.make_input_vec();
        let spectrum = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        Extractor {
            hop,
            made: 0,
            base: 0,
            // Half a window of silence first, so that frame k is centred at k hops.
            pending: vec![0.0; win / 2],
            window,
            fft,
            bands,
            dct,
            start: 0,
            input,
            spectrum,
            scratch,
            out: Features::default(),
        }
    }

    /// Adds samples (full scale 1).
    pub fn push(&mut self, samples: &[f32]) {
        self.pending.extend_from_slice(samples);
        let win = self.window.len();
        loop {
            let at = (self.made as f64 * self.hop).round() as u64;
            self.start = (at - self.base) as usize;
            if self.pending.len() < self.start + win {
                break;
            }
            self.frame();
            self.made += 1;
        }
        if self.start > 1 << 14 {
            // One sample before the next frame stays, for its pre-emphasis.
            let drop = self.start - 1;
            self.pending.drain(..drop);
            self.base += drop as u64;
            self.start = 1;
        }
    }

    fn frame(&mut self) {
        let win = self.window.len();
        let s = &self.pending[self.start..self.start + win];
        let energy = s.iter().map(|&x| f64::from(x) * f64::from(x)).sum::<f64>() / win as f64;
        self.input.fill(0.0);
        let mut prev = if self.start > 0 {
            self.pending[self.start - 1]
        } else {
            0.0
        };
        for (k, (&x, &w)) in s.iter().zip(&self.window).enumerate() {
            self.input[k] = (x - 0.97 * prev) * w;
            prev = x;
        }
        // The lengths are the plan's own, so the transform cannot fail.
        let _ =
            self.fft
                .process_with_scratch(&mut self.input, &mut self.spectrum, &mut self.scratch);
        let mut logs = [0f32; MEL_BANDS];
        for (l, (first, weights)) in logs.iter_mut().zip(&self.bands) {
            let e: f32 = weights
                .iter()
                .zip(&self.spectrum[*first..])
                .map(|(w, c)| w * c.norm_sqr())
                .sum();
            *l = (e + 1e-10).ln();
        }
        let mut frame = [0f32; COEFFS];
        for (c, row) in frame.iter_mut().zip(&self.dct) {
            *c = row.iter().zip(&logs).map(|(a, b)| a * b).sum();
        }
        self.out.frames.push(frame);
        self.out
            .energy_db
            .push((10.0 * (energy + 1e-10).log10()).max(-100.0) as f32);
    }

    /// Flushes the last frames (the signal padded with half a window of silence).
    pub fn finish(mut self) -> Features {
        let half = self.window.len() / 2;
        self.push(&vec![0.0; half]);
        self.out
    }
}

/// The features of a whole signal.
pub fn of_samples(samples: &[f32], sample_rate: u32, upper_hz: f64) -> Features {
    let mut x = Extractor::new(sample_rate, upper_hz);
    x.push(samples);
    x.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(hz: f64, rate: u32, seconds: f64) -> Vec<f32> {
        (0..(seconds * f64::from(rate)) as usize)
            .map(|k| {
                (0.3 * (2.0 * std::f64::consts::PI * hz * k as f64 / f64::from(rate)).sin()) as f32
            })
            .collect()
    }

    #[test]
    fn one_frame_a_hop_at_any_rate_and_piece_size() {
        for rate in [8000, 16_000, 22_050, 44_100, 48_000] {
            let f = of_samples(&tone(440.0, rate, 1.0), rate, upper_hz(rate, 22_050));
            assert!(
                (f.frames.len() as i64 - 100).abs() <= 1,
                "{rate}: {}",
                f.frames.len()
            );
            assert_eq!(f.frames.len(), f.energy_db.len());
        }
        let signal = tone(300.0, 16_000, 0.5);
        let whole = of_samples(&signal, 16_000, 7600.0);
        let mut x = Extractor::new(16_000, 7600.0);
        for piece in signal.chunks(37) {
            x.push(piece);
        }
        assert_eq!(x.finish(), whole);
    }

    #[test]
    fn the_same_sound_at_two_rates_has_close_features() {
        let hi = upper_hz(16_000, 44_100);
        let a = of_samples(&tone(500.0, 16_000, 0.3), 16_000, hi);
        let b = of_samples(&tone(500.0, 44_100, 0.3), 44_100, hi);
        let c = of_samples(&tone(2500.0, 44_100, 0.3), 44_100, hi);
        let d = |x: &Frame, y: &Frame| -> f32 {
            x.iter()
                .zip(y)
                .skip(1)
                .map(|(p, q)| (p - q).powi(2))
                .sum::<f32>()
                .sqrt()
        };
        let (same, other) = (
            d(&a.frames[15], &b.frames[15]),
            d(&a.frames[15], &c.frames[15]),
        );
        assert!(same * 3.0 < other, "{same} {other}");
        // Silence is -100 dB, the tone about -13.5 dB (RMS 0.3/sqrt 2).
        let quiet = of_samples(&[0.0; 1600], 16_000, hi);
        assert!(quiet.energy_db.iter().all(|&e| e == -100.0));
        assert!((a.energy_db[15] + 13.5).abs() < 0.5, "{}", a.energy_db[15]);
    }
}
