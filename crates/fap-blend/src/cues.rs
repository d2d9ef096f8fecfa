//! Cue lists of the generator's own viseme track: which of the paper's visemes holds when,
//! and which syllable is said when, for the rigs that take cues (Rhubarb's `mouthCues`,
//! TalkingHead's visemes and words) and for the Oculus and Rhubarb shapes of
//! `fap_format::rig`.

use fap_format::rig::cues::{Cue, CueBuilder};
use fap_format::rig::{OculusViseme, RhubarbShape};

use crate::viseme::Viseme;

/// A syllable as the generator placed it ([`crate::GenOptions::keep_visemes`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedSyllable {
    /// The syllable, tone-numbered pinyin (`ni3`).
    pub syllable: String,
    /// When it starts, seconds.
    pub start: f64,
    /// When it ends, seconds.
    pub end: f64,
    /// Its visemes with their target times t_c, in order.
    pub visemes: Vec<(Viseme, f64)>,
}

/// The viseme that holds at every time from 0 to `duration`: silence outside the
/// syllables; inside one, each viseme holds over its part of the syllable. The timing
/// model puts each t_c in the middle of its part, so the parts are rebuilt from the
/// syllable's start: a part ends as far after its t_c as it began before it (where that
/// does not fit, halfway to the next t_c).
pub fn viseme_cues(placed: &[PlacedSyllable], duration: f64) -> Vec<Cue<Viseme>> {
    let mut b = CueBuilder::new();
    b.push(0.0, Viseme::Sil);
    for s in placed {
        let mut from = s.start;
        for (i, &(v, t_c)) in s.visemes.iter().enumerate() {
            b.push(from, v);
            let next = s.visemes.get(i + 1).map_or(s.end, |n| n.1);
            let mirrored = 2.0 * t_c - from;
            from = if i + 1 == s.visemes.len() {
                s.end
            } else if mirrored > t_c && mirrored <= next {
                mirrored
            } else {
                (t_c + next) / 2.0
            };
        }
        b.push(s.end, Viseme::Sil);
    }
    b.finish(duration)
}

/// The syllables as words (TalkingHead shows them as subtitles).
pub fn word_cues(placed: &[PlacedSyllable]) -> Vec<Cue<String>> {
    placed
        .iter()
        .map(|s| Cue {
            start: s.start,
            end: s.end,
            value: s.syllable.clone(),
        })
        .collect()
}

/// The syllables of a generated stream as a rig writer's cue track
/// ([`fap_format::rig::CueTrack`]): its visemes as Oculus visemes or Rhubarb shapes, and
/// its syllables as words.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SyllableTrack {
    /// The syllables as placed.
    pub placed: Vec<PlacedSyllable>,
}

impl fap_format::rig::CueTrack for SyllableTrack {
    fn oculus(&self, duration_s: f64) -> Vec<Cue<OculusViseme>> {
        map_cues(&viseme_cues(&self.placed, duration_s), |r| r.oculus)
    }

    fn rhubarb(&self, duration_s: f64) -> Vec<Cue<RhubarbShape>> {
        map_cues(&viseme_cues(&self.placed, duration_s), |r| r.rhubarb)
    }

    fn words(&self) -> Vec<Cue<String>> {
        word_cues(&self.placed)
    }
}

/// The paper-viseme cues as another rig's shapes, runs merged.
fn map_cues<T: PartialEq + Copy>(
    cues: &[Cue<Viseme>],
    shape: impl Fn(&fap_format::rig::VisemeRow) -> T,
) -> Vec<Cue<T>> {
    let mut b = CueBuilder::new();
    let mut end = 0.0;
    for c in cues {
        if let Some(row) = rig_row(c.value) {
            b.push(c.start, shape(row));
        }
        end = c.end;
    }
    b.finish(end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_rebuilt_around_their_targets() {
        // ba: initial over 30 % of 0.3-0.5 s (t_c 0.33), final over the rest (t_c 0.43).
        let placed = vec![PlacedSyllable {
            syllable: "ba1".into(),
            start: 0.3,
            end: 0.5,
            visemes: vec![(Viseme::B, 0.33), (Viseme::A, 0.43)],
        }];
        let cues = viseme_cues(&placed, 0.9);
        let got: Vec<(f64, f64, Viseme)> = cues
            .iter()
            .map(|c| {
                (
                    (c.start * 1e6).round() / 1e6,
                    (c.end * 1e6).round() / 1e6,
                    c.value,
                )
            })
            .collect();
        assert_eq!(
            got,
            vec![
                (0.0, 0.3, Viseme::Sil),
                (0.3, 0.36, Viseme::B),
                (0.36, 0.5, Viseme::A),
                (0.5, 0.9, Viseme::Sil)
            ]
        );
        assert_eq!(word_cues(&placed)[0].value, "ba1");
    }

    #[test]
    fn a_syllable_track_gives_the_rigs_shapes_of_its_visemes_and_its_words() {
        use fap_format::rig::CueTrack as _;
        let track = SyllableTrack {
            placed: vec![PlacedSyllable {
                syllable: "ba1".into(),
                start: 0.3,
                end: 0.5,
                visemes: vec![(Viseme::B, 0.33), (Viseme::A, 0.43)],
            }],
        };
        fn spans<T>(cues: &[Cue<T>]) -> Vec<(f64, f64)> {
            cues.iter()
                .map(|c| ((c.start * 1e6).round() / 1e6, (c.end * 1e6).round() / 1e6))
                .collect()
        }
        let a = rig_row(Viseme::A).expect("a row");
        let rhubarb = track.rhubarb(0.9);
        assert_eq!(
            rhubarb.iter().map(|c| c.value).collect::<Vec<_>>(),
            [RhubarbShape::X, RhubarbShape::A, a.rhubarb, RhubarbShape::X]
        );
        assert_eq!(
            spans(&rhubarb),
            [(0.0, 0.3), (0.3, 0.36), (0.36, 0.5), (0.5, 0.9)]
        );
        let oculus = track.oculus(0.9);
        assert_eq!(
            oculus.iter().map(|c| c.value).collect::<Vec<_>>(),
            [
                OculusViseme::Sil,
                OculusViseme::Pp,
                a.oculus,
                OculusViseme::Sil
            ]
        );
        assert_eq!(spans(&oculus), spans(&rhubarb));
        let words = track.words();
        assert_eq!(words.len(), 1);
        assert_eq!(
            (words[0].start, words[0].end, words[0].value.as_str()),
            (0.3, 0.5, "ba1")
        );
    }
}

/// The row of `fap_format::rig`'s viseme table for a paper viseme: its Oculus viseme,
/// Rhubarb shape and VRM vowel. Every viseme has one (a test checks it).
pub fn rig_row(v: Viseme) -> Option<&'static fap_format::rig::VisemeRow> {
    fap_format::rig::VisemeTable::standard().by_label(v.label())
}

#[cfg(test)]
mod table_tests {
    use super::*;
    use crate::model::Model;
    use fap_format::FapId;
    use fap_format::fap::Frame;
    use fap_format::rig::mouth_features;

    #[test]
    fn every_viseme_has_a_row_whose_prototype_is_its_model_target() {
        let model = Model::default_model();
        for v in Viseme::ALL {
            let row = rig_row(v).unwrap_or_else(|| panic!("{} has no row", v.label()));
            if v == Viseme::Sil {
                assert_eq!(row.prototype, [0.0; 6]);
                continue;
            }
            let mut f = Frame::new(0);
            for t in &model.viseme(v).targets {
                f.set(t.fap, t.target as f32).expect("low level");
            }
            let got = mouth_features(&f);
            for (a, b) in got.iter().zip(row.prototype) {
                assert!(
                    (a - b).abs() < 0.01,
                    "{}: {got:?} vs {:?}",
                    v.label(),
                    row.prototype
                );
            }
            // Only the mouth FAPs the features read.
            for t in &model.viseme(v).targets {
                assert!(
                    [3, 4, 5, 6, 7, 8, 9, 10, 11, 16, 17].contains(&t.fap.number()),
                    "{} moves FAP {}",
                    v.label(),
                    FapId::number(t.fap)
                );
            }
        }
    }
}
