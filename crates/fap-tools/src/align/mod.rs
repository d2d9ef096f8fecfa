//! Forced alignment without model weights: where each syllable of a text sounds in a
//! recording of it, so that the face can follow any voice.
//!
//! 1. **A reference.** eSpeak NG says the text as `fap-gen --audio` does ([`speech::speak`]),
//!    so every syllable's sound, release and closure in the reference are known. Long
//!    texts are said in pieces of about [`PIECE_SYLLABLES`] syllables, cut at pauses.
//! 2. **Features.** MFCCs of both ([`features`]), each normalised over its own speech
//!    frames; a frame is silent below [`silence_threshold_db`] of its signal.
//! 3. **Warping.** Multiscale dynamic time warping with a silence model ([`dtw`]): the
//!    recording's pauses sit at the reference's syllable edges and silences.
//! 4. **Mapping.** Each reference syllable's onset, release and end are carried through the
//!    path, then moved to the nearest edge of sound in the recording within
//!    [`SNAP_S`]; silence inside a syllable's span is cut off it, so pauses become rests.
//!    A stop's closure is the silence before its burst, up to [`MAX_CLOSURE_S`]; a nasal's
//!    onset found at an energy dip is no earlier than its reference murmur's length before
//!    its release, so that its closure (the murmur) is not timed from the syllable before.
//! 5. **Confidence** ([`Confidence`]): how much closer the path's frames are than chance,
//!    and whether the recording's speech is as long as the text's could be.

pub(crate) mod dtw;
pub mod features;
pub mod recording;

use std::path::Path;

use fap_blend::ssml::{Script, Unit};
use fap_blend::timing::{self, Sounded};
use fap_format::Pos;

use crate::speech::{self, Espeak, EspeakError, Item};
use features::{Features, HOP_S};

/// Pieces the reference is said in, syllables (each ends at the first pause after this many):
/// about 16 minutes of speech, a track of 85 MB; eSpeak NG says each distinct syllable once a
/// piece.
pub(crate) const PIECE_SYLLABLES: usize = 3000;

/// How far a mapped onset or end moves to an edge of sound in the recording, seconds.
pub(crate) const SNAP_S: f64 = 0.06;

/// The longest silence before a stop's burst taken as its closure, seconds: stop closures in
/// running speech last about 50 to 150 ms, and the lips' target sits in the middle of it, so
/// that an onset found a little late still leaves it inside the true closure.
pub(crate) const MAX_CLOSURE_S: f64 = 0.1;

/// How far an onset between two sounds (no silence between them) moves to the energy's
/// dip, seconds.
pub(crate) const DIP_S: f64 = 0.08;

/// What each frame (10 ms) away from the mapped onset costs a dip, dB.
pub(crate) const DIP_SLOPE_DB: f64 = 0.3;

/// The shortest silence inside a mapped syllable that is taken for a pause after it, seconds.
pub(crate) const PAUSE_S: f64 = 0.08;

/// The confidence below which an alignment is refused, by default.
pub const DEFAULT_MIN_CONFIDENCE: f64 = 0.5;

/// Why a recording could not be aligned.
#[derive(Debug, thiserror::Error)]
pub enum AlignError {
    /// The recording cannot be opened.
    #[error("cannot read {path}: {why}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        why: String,
    },
    /// The recording is no audio that can be read.
    #[error("{path}: {why}")]
    Unreadable {
        /// The file.
        path: String,
        /// Why.
        why: String,
    },
    /// The recording is no WAV and ffmpeg is not on PATH.
    #[error(
        "{path} is not a WAV hound reads ({why}); other formats are converted by ffmpeg, which was not found on PATH: install Debian's `{package}` package (apt-get install {package}) or convert it to WAV",
        package = recording::FFMPEG_PACKAGE
    )]
    NeedsFfmpeg {
        /// The file.
        path: String,
        /// What hound said.
        why: String,
    },
    /// eSpeak NG could not say the reference.
    #[error(transparent)]
    Espeak(#[from] EspeakError),
    /// The text has no syllable.
    #[error("the text has no syllable to align")]
    NoSyllables,
    /// The recording has no sound.
    #[error("{path} has no speech: it is silent (its loudest 5 % is at {peak_db:.1} dBFS)")]
    NoSpeech {
        /// The file.
        path: String,
        /// Its loud level.
        peak_db: f64,
    },
    /// The recording does not match the text well enough.
    #[error(
        "{path} does not sound like the text: alignment confidence {confidence:.2} is below {threshold:.2} ({why}); check that the recording says this text, or lower --min-confidence"
    )]
    Mismatch {
        /// The file.
        path: String,
        /// The confidence found.
        confidence: f64,
        /// The threshold.
        threshold: f64,
        /// What was wrong.
        why: String,
    },
}

/// What the alignment's confidence is made of, each 0 to 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Confidence {
    /// The product of the parts.
    pub overall: f64,
    /// 1 − (mean distance of the speech frames along the path) / (the same along the
    /// path that aligns the recording to the reference played backwards: the same sounds in
    /// an order no recording of the text has), scaled so that [`SPECTRAL_FULL`] counts as 1.
    pub spectral: f64,
    /// The recording's speech time against the text's (its reference's): 1 from half to
    /// twice, falling to 0 at a quarter or four times.
    pub length: f64,
    /// The share of syllables left with a sound of at least [`MIN_SOUND_S`].
    pub sounded: f64,
}

/// A path this much closer than the backwards reference's counts as a full match
/// (measured: 0.23 to 0.50 for true recordings, 0.03 or less for wrong ones).
pub(crate) const SPECTRAL_FULL: f64 = 0.25;

/// A syllable with less sound than this after alignment counts as squeezed out.
pub(crate) const MIN_SOUND_S: f64 = 0.03;

/// A finished alignment.
#[derive(Clone, Debug)]
pub struct Alignment {
    /// Syllables where they sound in the recording, and marks, in order (what the face
    /// generator is fed, as for `--audio`).
    pub items: Vec<Item>,
    /// How sure the alignment is.
    pub confidence: Confidence,
    /// The recording's length, seconds.
    pub recording_s: f64,
    /// Fallbacks eSpeak NG took for the reference, with where in the text.
    pub warnings: Vec<(Pos, String)>,
    /// Seconds spent waiting for eSpeak NG.
    pub engine_s: f64,
}

/// The reference: its features and its items, timed on its own timeline.
#[derive(Clone, Debug, Default)]
pub struct Reference {
    /// Features of the reference speech.
    pub features: Features,
    /// Its syllables and marks.
    pub items: Vec<Item>,
    /// eSpeak NG's fallbacks.
    pub warnings: Vec<(Pos, String)>,
    /// Seconds spent in eSpeak NG.
    pub engine_s: f64,
}

/// Says `script` with eSpeak NG, in pieces, and computes its features (bands up to
/// `upper_hz`).
///
/// # Errors
/// eSpeak NG failing.
pub fn reference(
    script: &Script,
    engine: &Espeak,
    dir: &Path,
    jobs: usize,
    upper_hz: f64,
) -> Result<Reference, EspeakError> {
    let mut out = Reference::default();
    let mut piece: Vec<Unit> = Vec::new();
    let mut syllables = 0;
    let flush = |piece: &mut Vec<Unit>, out: &mut Reference| -> Result<(), EspeakError> {
        if piece.is_empty() {
            return Ok(());
        }
        let s = Script {
            units: std::mem::take(piece),
            warnings: Vec::new(),
        };
        let sp = speech::speak(&s, engine, dir, jobs)?;
        let offset = out.features.frames.len() as f64 * HOP_S;
        let f = features::of_samples(sp.track.samples(), sp.track.sample_rate(), upper_hz);
        out.features.frames.extend(f.frames);
        out.features.energy_db.extend(f.energy_db);
        out.items
            .extend(sp.items.into_iter().map(|it| shift(it, offset)));
        out.warnings.extend(sp.warnings);
        out.engine_s += sp.engine_s;
        Ok(())
    };
    for u in &script.units {
        let pause = matches!(u, Unit::Pause { .. });
        if matches!(u, Unit::Syllable { .. }) {
            syllables += 1;
        }
        piece.push(u.clone());
        if pause && syllables >= PIECE_SYLLABLES {
            flush(&mut piece, &mut out)?;
            syllables = 0;
        }
    }
    flush(&mut piece, &mut out)?;
    Ok(out)
}

fn shift(item: Item, by: f64) -> Item {
    match item {
        Item::Syllable {
            syllable,
            style,
            times,
        } => Item::Syllable {
            syllable,
            style,
            times: Sounded {
                start_s: times.start_s + by,
                release_s: times.release_s + by,
                end_s: times.end_s + by,
                closure_s: times.closure_s,
            },
        },
        Item::Mark { name, t } => Item::Mark { name, t: t + by },
    }
}

/// The `q`-quantile of `v` (0 for an empty slice).
fn quantile(v: &[f32], q: f64) -> f32 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    let k = ((s.len() - 1) as f64 * q).round() as usize;
    let (_, x, _) = s.select_nth_unstable_by(k, f32::total_cmp);
    *x
}

/// The level below which a frame of a signal is silent: [`FLOOR_MARGIN_DB`] above its
/// floor (10th percentile: the noise between words), but no more than half the way from
/// there to its loud level (95th percentile), and no lower than 40 dB below the loud level.
pub(crate) fn silence_threshold_db(energy_db: &[f32]) -> f32 {
    let floor = quantile(energy_db, 0.10);
    let loud = quantile(energy_db, 0.95);
    (floor + FLOOR_MARGIN_DB.min(0.5 * (loud - floor))).max(loud - 40.0)
}

/// How far above a recording's noise floor sound starts, dB.
pub(crate) const FLOOR_MARGIN_DB: f32 = 3.0;

/// Normalises each coefficient to mean 0 and variance 1 over the frames that sound.
fn normalise(f: &mut [features::Frame], silent: &[bool]) {
    let speech: Vec<usize> = (0..f.len()).filter(|&k| !silent[k]).collect();
    let chosen: Vec<usize> = if speech.len() >= 10 {
        speech
    } else {
        (0..f.len()).collect()
    };
    for q in 0..features::COEFFS {
        let n = chosen.len().max(1) as f64;
        let mean = chosen.iter().map(|&k| f64::from(f[k][q])).sum::<f64>() / n;
        let var = chosen
            .iter()
            .map(|&k| (f64::from(f[k][q]) - mean).powi(2))
            .sum::<f64>()
            / n;
        let sd = var.sqrt().max(1e-3);
        for frame in f.iter_mut() {
            frame[q] = ((f64::from(frame[q]) - mean) / sd) as f32;
        }
    }
}

fn frame_of(t: f64, len: usize) -> usize {
    ((t / HOP_S).round().max(0.0) as usize).min(len.saturating_sub(1))
}

/// Aligns a recording's features to a reference and places the reference's items in the
/// recording. `path` names the recording in messages.
///
/// # Errors
/// [`AlignError::NoSyllables`], [`AlignError::NoSpeech`], or [`AlignError::Mismatch`] below
/// `min_confidence`.
pub fn place(
    path: &str,
    recording: &Features,
    reference: &Reference,
    min_confidence: f64,
) -> Result<(Vec<Item>, Confidence), AlignError> {
    let syllable_count = reference
        .items
        .iter()
        .filter(|i| matches!(i, Item::Syllable { .. }))
        .count();
    if syllable_count == 0 || reference.features.frames.is_empty() {
        return Err(AlignError::NoSyllables);
    }
    let loud = f64::from(quantile(&recording.energy_db, 0.95));
    let rec_threshold = silence_threshold_db(&recording.energy_db);
    let rec_silent: Vec<bool> = recording
        .energy_db
        .iter()
        .map(|&e| e < rec_threshold)
        .collect();
    let rec_speech_frames = rec_silent.iter().filter(|s| !**s).count();
    if recording.frames.is_empty() || loud < -60.0 || (rec_speech_frames as f64) * HOP_S < 0.1 {
        return Err(AlignError::NoSpeech {
            path: path.to_owned(),
            peak_db: loud,
        });
    }
    let ref_threshold = silence_threshold_db(&reference.features.energy_db);
    let ref_silent: Vec<bool> = reference
        .features
        .energy_db
        .iter()
        .map(|&e| e < ref_threshold)
        .collect();
    let m = ref_silent.len();
    let mut pausable = ref_silent.clone();
    for it in &reference.items {
        if let Item::Syllable { times, .. } = it {
            for t in [times.start_s - times.closure_s, times.start_s, times.end_s] {
                let c = frame_of(t, m);
                for p in pausable
                    .iter_mut()
                    .take((c + 3).min(m))
                    .skip(c.saturating_sub(3))
                {
                    *p = true;
                }
            }
        }
    }
    let mut rec = dtw::Sequence {
        frames: recording.frames.clone(),
        silent: rec_silent,
        pausable: Vec::new(),
    };
    rec.pausable = rec.silent.clone();
    let mut refs = dtw::Sequence {
        frames: reference.features.frames.clone(),
        silent: ref_silent,
        pausable,
    };
    normalise(&mut rec.frames, &rec.silent);
    normalise(&mut refs.frames, &refs.silent);
    let costs = dtw::Costs { silence: 1.0 };
    let warp = dtw::align(&rec, &refs, costs);

    // First and last recording frame on the path for each reference frame.
    let mut first = vec![usize::MAX; m];
    let mut last = vec![0usize; m];
    for &(i, j) in &warp {
        first[j] = first[j].min(i);
        last[j] = last[j].max(i);
    }
    let n = rec.frames.len();
    let snap = (SNAP_S / HOP_S).round() as usize;
    let silent = &rec.silent;
    // The nearest frame k within `snap` of `at` where silence turns to sound (`rising`) or
    // sound to silence.
    let edge = |at: usize, rising: bool| -> Option<usize> {
        (0..=snap)
            .flat_map(|d| [at.checked_sub(d), Some(at + d)])
            .flatten()
            .filter(|&k| k >= 1 && k < n)
            .find(|&k| {
                if rising {
                    silent[k - 1] && !silent[k]
                } else {
                    !silent[k - 1] && silent[k]
                }
            })
    };
    let energy = &recording.energy_db;
    let reach = (DIP_S / HOP_S).round() as usize;
    // The frame of least energy within [`DIP_S`] of `at` (each frame away costs
    // [`DIP_SLOPE_DB`]), after the previous onset.
    let dip = |at: usize, prev_on: usize| -> usize {
        let from = at.saturating_sub(reach).max(prev_on + 4).min(at);
        let to = (at + reach).min(n - 1);
        (from..=to)
            .min_by(|&a, &b| {
                let cost = |k: usize| f64::from(energy[k]) + DIP_SLOPE_DB * k.abs_diff(at) as f64;
                cost(a).total_cmp(&cost(b))
            })
            .unwrap_or(at)
    };
    // The recording's tempo against the reference's: its speech time over theirs (within a
    // factor of 2; the confidence refuses more).
    let speech = |s: &[bool]| s.iter().filter(|s| !**s).count().max(1) as f64;
    let tempo = (speech(&rec.silent) / speech(&refs.silent)).clamp(0.5, 2.0);
    let mut items = Vec::with_capacity(reference.items.len());
    let mut prev_end = 0usize;
    let mut prev_on = 0usize;
    let mut squeezed = 0usize;
    for it in &reference.items {
        match it {
            Item::Syllable {
                syllable,
                style,
                times,
            } => {
                let j_on = frame_of(times.start_s, m);
                let j_rel = frame_of(times.release_s, m);
                let j_end = frame_of(times.end_s, m).max(j_on);
                let mut on = first[j_on].min(n - 1);
                let mut end = (last[j_end.saturating_sub(1).max(j_on)] + 1).min(n);
                let mut at_dip = false;
                match edge(on, true) {
                    Some(k) => on = k,
                    // Between two sounds with no silence, the boundary is the energy's dip.
                    None if !silent[on] => {
                        on = dip(on, prev_on);
                        at_dip = true;
                    }
                    None => {}
                }
                if let Some(k) = edge(end, false) {
                    end = k;
                }
                on = on.max(prev_end).min(n - 1);
                end = end.max(on + 1).min(n);
                // Silence at either side of the span is a pause, not the syllable.
                while on + 1 < end && silent[on] {
                    on += 1;
                }
                // A syllable holds no pause: its sound ends where a silence of at least
                // [`PAUSE_S`] begins (the warp may hold a syllable's last frame through one).
                let pause = (PAUSE_S / HOP_S).round() as usize;
                if let Some(k) = (on + 1..end).find(|&k| {
                    silent[k - 1..(k + pause).min(n)].iter().skip(1).all(|&s| s)
                        && !silent[k - 1]
                        && k + pause <= n
                }) {
                    end = k;
                }
                while end > on + 1 && silent[end - 1] {
                    end -= 1;
                }
                // A dip is the weakest of the aligned boundaries: the quiet tail of the
                // syllable before dips as well. A nasal's closure (its murmur, the mouth shut)
                // ends at the release, which the path finds by the vowel's rise, and lasts
                // about as long as the reference's at the recording's tempo: so its onset, and
                // the closure timed from it, are no earlier than that before the release
                // (an m's lips close in its murmur, not in the syllable before). Fricatives'
                // noise varies too much in length to be bounded this way.
                let lead_s = times.release_s - times.start_s;
                if at_dip
                    && syllable.initial.is_some_and(timing::closes_in_murmur)
                    && lead_s >= timing::MIN_SOUNDED_INITIAL_S
                {
                    let lead = (lead_s * tempo / HOP_S).round() as usize;
                    on = on
                        .max(first[j_rel].saturating_sub(lead))
                        .min(end.saturating_sub(1));
                }
                let release = first[j_rel].clamp(on, end);
                if ((end - on) as f64) * HOP_S < MIN_SOUND_S {
                    squeezed += 1;
                }
                let closes = syllable.initial.is_some_and(timing::closes_before_sound);
                let gap = (on - prev_end.min(on)) as f64 * HOP_S;
                let closure_s = if closes { MAX_CLOSURE_S.min(gap) } else { 0.0 };
                items.push(Item::Syllable {
                    syllable: syllable.clone(),
                    style: *style,
                    times: Sounded {
                        start_s: on as f64 * HOP_S,
                        release_s: release as f64 * HOP_S,
                        end_s: end as f64 * HOP_S,
                        closure_s,
                    },
                });
                prev_end = end;
                prev_on = on;
            }
            Item::Mark { name, t } => {
                let j = frame_of(*t, m);
                items.push(Item::Mark {
                    name: name.clone(),
                    t: first[j].min(n - 1).max(prev_end) as f64 * HOP_S,
                });
            }
        }
    }

    let confidence = confidence(&rec, &refs, &warp, costs, syllable_count, squeezed);
    if confidence.overall < min_confidence {
        let mut why = Vec::new();
        if confidence.spectral < 0.7 {
            why.push(format!(
                "its sounds fit the text's {:.0} % as well as a true recording's do",
                confidence.spectral * 100.0
            ));
        }
        if confidence.length < 0.7 {
            why.push("its speech is far longer or shorter than the text's".to_owned());
        }
        if confidence.sounded < 0.9 {
            why.push(format!(
                "{squeezed} of {syllable_count} syllables find no sound of their own"
            ));
        }
        if why.is_empty() {
            why.push("several parts fall short together".to_owned());
        }
        return Err(AlignError::Mismatch {
            path: path.to_owned(),
            confidence: confidence.overall,
            threshold: min_confidence,
            why: why.join("; "),
        });
    }
    Ok((items, confidence))
}

/// Mean distance of the speech frames matched along `path`.
fn path_cost(rec: &dtw::Sequence, refs: &dtw::Sequence, path: &[(usize, usize)]) -> f64 {
    let (mut sum, mut count) = (0f64, 0usize);
    for &(i, j) in path {
        if rec.silent[i] || refs.silent[j] {
            continue;
        }
        sum += f64::from(dtw::distance(&rec.frames[i], &refs.frames[j]));
        count += 1;
    }
    if count == 0 {
        f64::INFINITY
    } else {
        sum / count as f64
    }
}

/// The reference backwards: the same sounds in an order no recording of the text has, the
/// yardstick of how well warping fits speech that does not match.
fn reversed(s: &dtw::Sequence) -> dtw::Sequence {
    dtw::Sequence {
        frames: s.frames.iter().rev().copied().collect(),
        silent: s.silent.iter().rev().copied().collect(),
        pausable: s.pausable.iter().rev().copied().collect(),
    }
}

/// Scores an alignment (see [`Confidence`]).
fn confidence(
    rec: &dtw::Sequence,
    refs: &dtw::Sequence,
    path: &[(usize, usize)],
    costs: dtw::Costs,
    syllables: usize,
    squeezed: usize,
) -> Confidence {
    let fitted = path_cost(rec, refs, path);
    let backwards = reversed(refs);
    let null = path_cost(rec, &backwards, &dtw::align(rec, &backwards, costs));
    let spectral = if fitted.is_finite() && null.is_finite() && null > 0.0 {
        ((1.0 - fitted / null) / SPECTRAL_FULL).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let rec_speech = rec.silent.iter().filter(|s| !**s).count().max(1) as f64;
    let ref_speech = refs.silent.iter().filter(|s| !**s).count().max(1) as f64;
    let ratio = (rec_speech / ref_speech).log2().abs();
    // 1 within a factor of 2, 0 at a factor of 4.
    let length = (2.0 - ratio).clamp(0.0, 1.0);
    let sounded = 1.0 - squeezed as f64 / syllables.max(1) as f64;
    Confidence {
        overall: spectral * length * sounded,
        spectral,
        length,
        sounded,
    }
}

/// Aligns the recording at `recording` to `script`: reads it, says the reference, warps and
/// places. Temporary files go into `dir`.
///
/// # Errors
/// See [`AlignError`].
pub fn align(
    script: &Script,
    recording_path: &Path,
    engine: &Espeak,
    dir: &Path,
    jobs: usize,
    min_confidence: f64,
) -> Result<Alignment, AlignError> {
    if script.syllables().next().is_none() {
        return Err(AlignError::NoSyllables);
    }
    let ref_rate = 22_050;
    let rec = recording::read(recording_path, dir, &|rate| {
        features::upper_hz(rate, ref_rate)
    })?;
    let upper = features::upper_hz(rec.sample_rate, ref_rate);
    let reference = reference(script, engine, dir, jobs, upper)?;
    let (items, confidence) = place(
        &recording_path.display().to_string(),
        &rec.features,
        &reference,
        min_confidence,
    )?;
    Ok(Alignment {
        items,
        confidence,
        recording_s: rec.seconds,
        warnings: reference.warnings,
        engine_s: reference.engine_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fap_blend::ssml::Style;

    /// Harmonic "syllables" of 0.2 s (each its own pitch and spectral peak, by `kinds`) with
    /// the gap before each given, at 16 kHz; returns the samples and each syllable's span.
    fn sounds(kinds: &[usize], gaps: &[f64]) -> (Vec<f32>, Vec<(f64, f64)>) {
        let r = 16_000.0;
        let mut out = Vec::new();
        let mut spans = Vec::new();
        for (&k, &gap) in kinds.iter().zip(gaps) {
            out.extend(std::iter::repeat_n(0.0f32, (gap * r) as usize));
            let start = out.len() as f64 / r;
            let f0 = 110.0 + 25.0 * (k % 4) as f64;
            let peak = 400.0 + 450.0 * (k % 6) as f64;
            for i in 0..(0.2 * r) as usize {
                let t = i as f64 / r;
                let v: f64 = (1..30)
                    .map(|h| {
                        let f = f0 * f64::from(h);
                        (-((f - peak) / 300.0).powi(2)).exp()
                            * (2.0 * std::f64::consts::PI * f * t).sin()
                    })
                    .sum();
                out.push((0.05 * v) as f32);
            }
            spans.push((start, out.len() as f64 / r));
        }
        out.extend(std::iter::repeat_n(0.0f32, 8000));
        (out, spans)
    }

    fn reference(kinds: &[usize]) -> (Reference, Vec<(f64, f64)>) {
        let gaps: Vec<f64> = (0..kinds.len())
            .map(|k| if k == 0 { 0.3 } else { 0.04 })
            .collect();
        let (samples, spans) = sounds(kinds, &gaps);
        let syllable = fap_blend::pinyin::parse("ma1").expect("pinyin");
        let items = spans
            .iter()
            .map(|&(s, e)| Item::Syllable {
                syllable: syllable.clone(),
                style: Style::default(),
                times: Sounded {
                    start_s: s,
                    release_s: s + 0.05,
                    end_s: e,
                    closure_s: 0.0,
                },
            })
            .collect();
        let r = Reference {
            features: features::of_samples(&samples, 16_000, 7600.0),
            items,
            ..Reference::default()
        };
        (r, spans)
    }

    fn starts(items: &[Item]) -> Vec<f64> {
        items
            .iter()
            .filter_map(|i| match i {
                Item::Syllable { times, .. } => Some(times.start_s),
                Item::Mark { .. } => None,
            })
            .collect()
    }

    const KINDS: [usize; 12] = [0, 1, 2, 3, 4, 5, 1, 3, 5, 0, 2, 4];

    #[test]
    fn pauses_in_the_recording_become_rests_and_onsets_are_found() {
        let (reference, _) = reference(&KINDS);
        // The recording pauses 0.6 s before the fifth syllable and 0.1 s elsewhere.
        let gaps: Vec<f64> = (0..KINDS.len())
            .map(|k| match k {
                0 => 0.5,
                4 => 0.6,
                _ => 0.1,
            })
            .collect();
        let (rec, truth) = sounds(&KINDS, &gaps);
        let f = features::of_samples(&rec, 16_000, 7600.0);
        let (items, confidence) = place("rec.wav", &f, &reference, 0.5).expect("aligned");
        for (found, (start, _)) in starts(&items).iter().zip(&truth) {
            assert!((found - start).abs() <= 0.02, "{found} against {start}");
        }
        // The pause is not part of the fourth syllable.
        if let Item::Syllable { times, .. } = &items[3] {
            assert!((times.end_s - truth[3].1).abs() <= 0.025, "{times:?}");
        }
        assert!(confidence.overall >= 0.5, "{confidence:?}");
    }

    #[test]
    fn silence_and_the_wrong_sounds_are_refused() {
        let (reference, _) = reference(&KINDS);
        let quiet = features::of_samples(&vec![0.0; 32_000], 16_000, 7600.0);
        assert!(matches!(
            place("quiet.wav", &quiet, &reference, 0.5),
            Err(AlignError::NoSpeech { .. })
        ));
        // Other sounds in another order.
        let other: Vec<usize> = KINDS.iter().rev().map(|k| (k + 3) % 6).collect();
        let gaps: Vec<f64> = (0..other.len())
            .map(|k| if k == 0 { 0.3 } else { 0.05 })
            .collect();
        let (rec, _) = sounds(&other, &gaps);
        let f = features::of_samples(&rec, 16_000, 7600.0);
        match place("other.wav", &f, &reference, 0.5) {
            Err(AlignError::Mismatch { confidence, .. }) => assert!(confidence < 0.5),
            other => panic!("accepted: {:?}", other.map(|(_, c)| c)),
        }
    }

    /// Features of runs of frames: (frame, energy dB, count) each.
    fn runs(parts: &[(features::Frame, f32, usize)]) -> Features {
        let mut f = Features::default();
        for &(frame, db, count) in parts {
            for k in 0..count {
                // A little movement, so that no coefficient is constant.
                let wobble = 0.05 * (k % 3) as f32;
                f.frames.push(frame.map(|c| c + wobble));
                f.energy_db.push(db);
            }
        }
        f
    }

    #[test]
    fn a_nasal_after_a_quiet_tail_keeps_its_lips_in_its_murmur() {
        const A: features::Frame = [3.0, 0.0, 0.0, 0.0];
        const M: features::Frame = [0.0, 3.0, 0.0, 0.0];
        const V: features::Frame = [0.0, 0.0, 3.0, 0.0];
        const Q: features::Frame = [0.0; 4];
        // The reference: silence, a syllable, then `ma1` straight after it (a murmur of
        // 60 ms, its vowel), silence.
        let features = runs(&[
            (Q, -100.0, 30),
            (A, -20.0, 20),
            (M, -30.0, 6),
            (V, -20.0, 20),
            (Q, -100.0, 30),
        ]);
        let ma = fap_blend::pinyin::parse("ma1").expect("pinyin");
        let ta = fap_blend::pinyin::parse("ta1").expect("pinyin");
        let item =
            |syllable: &fap_blend::pinyin::Syllable, start_s, release_s, end_s| Item::Syllable {
                syllable: syllable.clone(),
                style: Style::default(),
                times: Sounded {
                    start_s,
                    release_s,
                    end_s,
                    closure_s: 0.0,
                },
            };
        let reference = Reference {
            features,
            items: vec![item(&ta, 0.30, 0.35, 0.50), item(&ma, 0.50, 0.56, 0.76)],
            ..Reference::default()
        };
        // The recording: the first syllable ends in a quiet tail of 130 ms that sounds like
        // the murmur (the path gives it to `ma1`), then the murmur and the vowel, with no
        // silence anywhere between: the onset is the energy's dip, which lies in the tail.
        let recording = runs(&[
            (Q, -100.0, 30),
            (A, -20.0, 20),
            (M, -42.0, 13),
            (M, -30.0, 6),
            (V, -20.0, 20),
            (Q, -100.0, 30),
        ]);
        let (items, _) = place("rec.wav", &recording, &reference, 0.0).expect("placed");
        let Item::Syllable { times, .. } = &items[1] else {
            panic!("{items:?}")
        };
        // The true murmur is frames 63 to 69 (0.63 s to 0.69 s).
        let lips = 0.5 * (times.start_s + times.release_s);
        assert!((0.63..=0.69).contains(&lips), "{times:?}");
        assert!((times.start_s - 0.63).abs() <= 0.03, "{times:?}");
        assert!((times.release_s - 0.69).abs() <= 0.02, "{times:?}");
    }
}
