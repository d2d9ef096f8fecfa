//! Neutral Mandarin speech for a script, in sync with its face by construction: every
//! syllable is said on its own by eSpeak NG (a separate program), its sound is found in
//! the clip, and the clips are laid end to end with the script's pauses as silence. The
//! times where each syllable sounds are what the face generator is given
//! ([`fap_blend::Generator::push_sounded`]), so the face follows the audio.
//!
//! - Before a stop or affricate (b p d t g k j q z c zh ch) that follows another syllable, a
//!   closure of [`CLOSURE_S`] of silence is left: the lips close there, before the burst.
//! - Pauses (punctuation, `<break>`) are silence of the length the duration model gives
//!   them; `<prosody rate>` sets eSpeak NG's speed so that its syllables last 1/rate as
//!   long (up to about 2.5×, where eSpeak NG stops shortening them) and divides the pauses.
//! - Third tones before a third tone are said as second tones (the sandhi eSpeak NG makes
//!   inside a phrase, lost when syllables are said alone).
//! - Fallbacks, each with a warning: an erhua syllable (`huar1`) is said without its `r`,
//!   because eSpeak NG's pinyin voice reads it as two syllables (`hua` and `er`); a
//!   syllable eSpeak NG gives no sound for stands as a silence of the duration model's
//!   length (the face still says it).

pub mod espeak;
pub mod track;

use std::collections::BTreeMap;

use fap_blend::duration::{self, LEAD_S};
use fap_blend::pinyin::Syllable;
use fap_blend::ssml::{Script, Unit};
use fap_blend::timing::{self, Sounded};
use fap_format::Pos;

pub use espeak::{Espeak, EspeakError};
pub use track::Track;

/// The silence left for a stop's closure between two syllables, seconds (at rate 1).
pub(crate) const CLOSURE_S: f64 = 0.06;

/// One item of the speech, in order: what the face generator is fed
/// ([`fap_blend::feed::Feed::Sounded`]).
pub use fap_blend::feed::SoundedItem as Item;

/// Speech for a script: the track (not yet normalised or padded) and the timed items.
#[derive(Clone, Debug)]
pub struct Speech {
    /// The audio.
    pub track: Track,
    /// Syllables and marks with their times.
    pub items: Vec<Item>,
    /// Fallbacks taken, with where in the text.
    pub warnings: Vec<(Pos, String)>,
    /// Seconds spent waiting for eSpeak NG.
    pub engine_s: f64,
}

/// The tone-numbered text eSpeak NG is given for `s` (followed by `next` in its phrase), and
/// a warning if it is not the syllable as written.
fn espeak_text(s: &Syllable, next: Option<&Syllable>) -> (String, Option<String>) {
    let mut spelling = s.spelling.clone();
    let mut note = None;
    if s.erhua && s.final_ != "er" && spelling.ends_with('r') {
        spelling.pop();
        note = Some(format!(
            "eSpeak NG reads the erhua syllable `{s}` as two syllables; it is said as `{spelling}{}` (the face keeps the r)",
            s.tone.number()
        ));
    }
    let tone = match (s.tone.number(), next.map(|n| n.tone.number())) {
        (3, Some(3)) => 2,
        (t, _) => t,
    };
    (format!("{spelling}{tone}"), note)
}

/// How eSpeak NG's syllable length follows its speed: measured with espeak-ng 1.51 on the
/// voice's syllables from 80 to 350 words a minute, length ∝ speed^−1.35.
const SPEED_EXPONENT: f64 = 1.35;

/// Above this speed eSpeak NG's syllables get no shorter (measured: 0.59 s at 350 and
/// 0.58 s at 450 for the same seven syllables).
const FASTEST_USEFUL_SPEED: u32 = 350;

/// eSpeak NG's speed for a rate multiplier, so that syllables last 1/rate as long.
fn speed(rate: f64) -> u32 {
    let wpm = f64::from(espeak::DEFAULT_SPEED) * rate.clamp(0.2, 5.0).powf(1.0 / SPEED_EXPONENT);
    (wpm.round() as u32).clamp(*espeak::SPEEDS.start(), FASTEST_USEFUL_SPEED)
}

/// Synthesizes `script`, `jobs` eSpeak NG programs at a time, temporary files in `dir`.
///
/// # Errors
/// eSpeak NG could not be run, failed, or wrote something unreadable.
pub fn speak(
    script: &Script,
    engine: &Espeak,
    dir: &std::path::Path,
    jobs: usize,
) -> Result<Speech, EspeakError> {
    // What to say for each syllable (the next syllable of its phrase decides sandhi).
    let mut said: Vec<Option<(espeak::Request, Option<String>)>> =
        Vec::with_capacity(script.units.len());
    for (k, u) in script.units.iter().enumerate() {
        said.push(match u {
            Unit::Syllable {
                syllable, style, ..
            } => {
                let next = script.units[k + 1..]
                    .iter()
                    .find(|u| !matches!(u, Unit::Mark { .. }))
                    .and_then(|u| match u {
                        Unit::Syllable { syllable, .. } => Some(syllable),
                        _ => None,
                    });
                let (text, note) = espeak_text(syllable, next);
                Some((
                    espeak::Request {
                        text,
                        speed: speed(style.rate),
                    },
                    note,
                ))
            }
            _ => None,
        });
    }
    // Each distinct request once.
    let mut distinct: BTreeMap<&espeak::Request, usize> = BTreeMap::new();
    for (r, _) in said.iter().flatten() {
        let n = distinct.len();
        distinct.entry(r).or_insert(n);
    }
    let mut requests: Vec<espeak::Request> = vec![
        espeak::Request {
            text: String::new(),
            speed: 0
        };
        distinct.len()
    ];
    for (r, &k) in &distinct {
        requests[k] = (*r).clone();
    }
    let started = std::time::Instant::now();
    let clips = engine.say_all(&requests, dir, jobs)?;
    let engine_s = started.elapsed().as_secs_f64();
    let sample_rate = clips.first().map_or(22_050, |c| c.sample_rate);
    if let Some(c) = clips.iter().find(|c| c.sample_rate != sample_rate) {
        return Err(EspeakError::BadWav {
            program: engine.program().display().to_string(),
            text: String::new(),
            why: format!(
                "clips at {} and {} samples a second",
                sample_rate, c.sample_rate
            ),
        });
    }
    let extents: Vec<Option<track::Extent>> = clips
        .iter()
        .map(|c| track::measure(&c.samples, c.sample_rate))
        .collect();

    let mut track = Track::new(sample_rate);
    track.silence(LEAD_S);
    let mut items = Vec::new();
    let mut warnings = Vec::new();
    let mut after_syllable = false;
    let mut last_end = 0.0;
    for (u, said) in script.units.iter().zip(&said) {
        match (u, said) {
            (
                Unit::Syllable {
                    syllable,
                    style,
                    pos,
                    ..
                },
                Some((request, note)),
            ) => {
                if let Some(n) = note {
                    warnings.push((*pos, n.clone()));
                }
                let k = distinct[request];
                let closes = syllable.initial.is_some_and(timing::closes_before_sound);
                let closure = CLOSURE_S / style.rate.clamp(0.2, 5.0);
                if closes && after_syllable {
                    track.silence(closure);
                }
                let times = match extents[k] {
                    Some(e) => {
                        let rate = f64::from(sample_rate);
                        let start = track.clip(&clips[k].samples, e.onset, e.offset);
                        Sounded {
                            start_s: start,
                            release_s: start + (e.release - e.onset) as f64 / rate,
                            end_s: start + (e.offset - e.onset) as f64 / rate,
                            closure_s: if closes {
                                closure.min(start - last_end).max(0.0)
                            } else {
                                0.0
                            },
                        }
                    }
                    None => {
                        warnings.push((
                            *pos,
                            format!(
                                "eSpeak NG gave no sound for `{}`; a silence of the duration model's length stands in (the face still says it)",
                                request.text
                            ),
                        ));
                        let start = track.seconds();
                        let len = duration::syllable_seconds(syllable, false, style.rate);
                        track.silence(len);
                        Sounded {
                            start_s: start,
                            release_s: start,
                            end_s: start + len,
                            closure_s: 0.0,
                        }
                    }
                };
                last_end = times.end_s;
                after_syllable = true;
                items.push(Item::Syllable {
                    syllable: syllable.clone(),
                    style: *style,
                    times,
                });
            }
            (Unit::Pause { seconds, style, .. }, _) => {
                track.silence(seconds / style.rate.clamp(0.2, 5.0));
                after_syllable = false;
            }
            (Unit::Mark { name, .. }, _) => items.push(Item::Mark {
                name: name.clone(),
                t: track.seconds(),
            }),
            (Unit::Syllable { .. }, None) => {}
        }
    }
    Ok(Speech {
        track,
        items,
        warnings,
        engine_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn syl(t: &str) -> Syllable {
        fap_blend::pinyin::parse(t).expect("pinyin")
    }

    #[test]
    fn espeak_gets_sandhi_and_erhua_fallback() {
        assert_eq!(espeak_text(&syl("ni3"), Some(&syl("hao3"))).0, "ni2");
        assert_eq!(espeak_text(&syl("hao3"), None).0, "hao3");
        assert_eq!(espeak_text(&syl("hao3"), Some(&syl("ma5"))).0, "hao3");
        let (text, note) = espeak_text(&syl("huar1"), None);
        assert_eq!(text, "hua1");
        assert!(note.expect("a warning").contains("huar1"));
        let (text, note) = espeak_text(&syl("er2"), None);
        assert_eq!((text.as_str(), note), ("er2", None));
    }

    #[test]
    fn rates_map_to_espeak_speeds() {
        // speed = 175 × rate^(1/1.35), rounded: length ∝ speed^−1.35 makes syllables last
        // 1/rate as long. 175 × 2^0.7407 = 292.43 and 175 × 0.5^0.7407 = 104.73; a rate of
        // 0.1 is first raised to 0.2 (53.1 words a minute), which is below eSpeak NG's
        // slowest 80; 10 is first cut to 5 (576.5), above the fastest useful 350.
        assert_eq!(speed(1.0), 175);
        assert_eq!(speed(2.0), 292);
        assert_eq!(speed(0.5), 105);
        assert_eq!(speed(0.1), 80);
        assert_eq!(speed(10.0), 350);
    }
}
