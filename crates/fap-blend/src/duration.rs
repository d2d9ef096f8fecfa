//! The duration model used when no TTS timing is given.
//!
//! A syllable lasts a base time by tone (Mandarin full tones 0.20-0.25 s, the neutral tone
//! much shorter), lengthened by [`PHRASE_FINAL_LENGTHENING`] before a pause or at the end,
//! plus [`ERHUA_EXTRA_S`] for an -r suffix, divided by the speaking rate. Pauses last what
//! the text gives ([`crate::ssml`]), divided by the rate. Speech starts after
//! [`LEAD_S`] of silence and the stream ends [`TAIL_S`] after the last syllable.

use crate::pinyin::Syllable;

/// Base syllable length by tone 1, 2, 3, 4, neutral (seconds).
pub const TONE_SECONDS: [f64; 5] = [0.22, 0.23, 0.25, 0.20, 0.13];
/// Factor for the last syllable before a pause or the end.
pub const PHRASE_FINAL_LENGTHENING: f64 = 1.3;
/// Extra length of an r-suffixed syllable, seconds.
pub const ERHUA_EXTRA_S: f64 = 0.03;
/// Silence before the first syllable, seconds.
pub const LEAD_S: f64 = 0.3;
/// Silence after the last syllable, seconds.
pub const TAIL_S: f64 = 0.4;

/// The length of a syllable, in seconds.
pub fn syllable_seconds(s: &Syllable, phrase_final: bool, rate: f64) -> f64 {
    let base = TONE_SECONDS[usize::from(s.tone.number().clamp(1, 5)) - 1];
    let mut d = base + if s.erhua { ERHUA_EXTRA_S } else { 0.0 };
    if phrase_final {
        d *= PHRASE_FINAL_LENGTHENING;
    }
    d / rate.clamp(0.2, 5.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pinyin::parse;

    #[test]
    fn tones_positions_and_rates() {
        let s = |t: &str| parse(t).expect("pinyin");
        assert!(syllable_seconds(&s("ma3"), false, 1.0) > syllable_seconds(&s("ma4"), false, 1.0));
        assert!(syllable_seconds(&s("ma5"), false, 1.0) < 0.15);
        let f = syllable_seconds(&s("ma1"), true, 1.0);
        assert!((f - 0.22 * 1.3).abs() < 1e-12);
        assert!((syllable_seconds(&s("ma1"), false, 2.0) - 0.11).abs() < 1e-12);
        assert!(
            syllable_seconds(&s("huar1"), false, 1.0) > syllable_seconds(&s("hua1"), false, 1.0)
        );
    }
}
