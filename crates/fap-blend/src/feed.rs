//! What a [`Generator`] is fed, and the feeding: a script's units (timed by the duration
//! model), syllables timed by a timing file, or syllables where they sound in audio.
//!
//! A [`Feed`] holds one of these inputs; [`Feed::push_all`] gives it to a generator in
//! order and calls back after every push, so that the caller can take the frames that
//! became final. Feeding the same [`Feed`] twice gives the same calls, so a timing-only
//! generator ([`Generator::timing_only`]) and the real one see the same input.
//!
//! ```
//! use fap_blend::feed::Feed;
//! use fap_blend::{Generator, model::Model, ssml};
//! let script = ssml::parse("你好", Default::default())?;
//! let mut g = Generator::new(Model::builtin(), Default::default())?;
//! let mut frames = Vec::new();
//! let feed = Feed::Text(&script);
//! let syllables = feed.push_all(&mut g, &mut |g| {
//!     g.poll(&mut frames);
//!     Ok::<(), std::convert::Infallible>(())
//! })?;
//! g.finish(&mut frames);
//! assert_eq!(syllables, 2);
//! assert!(!frames.is_empty());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use fap_format::Pos;

use crate::generate::{GenError, Generator};
use crate::pinyin::Syllable;
use crate::ssml::{Script, Style};
use crate::timing::{Sounded, TimedSyllable};

/// One item of speech whose sound is known, in order: a syllable where it sounds, or a
/// mark.
#[derive(Clone, Debug)]
pub enum SoundedItem {
    /// A syllable, where it sounds.
    Syllable {
        /// The syllable (as the face says it).
        syllable: Syllable,
        /// Its style.
        style: Style,
        /// Its times in the audio.
        times: Sounded,
    },
    /// An SSML `<mark>` at `t` seconds, where it falls in the audio
    /// ([`Generator::push_mark`]): the trace lists it there.
    Mark {
        /// Its name.
        name: String,
        /// Seconds.
        t: f64,
    },
}

/// What a generator is fed.
#[derive(Clone, Debug)]
pub enum Feed<'a> {
    /// A script's units, timed by the duration model ([`Generator::push`]).
    Text(&'a Script),
    /// Syllables with their own times, syllable k in style k ([`Generator::push_timed`]);
    /// [`Feed::timed`] makes one.
    Timed {
        /// The syllables.
        syllables: Vec<TimedSyllable>,
        /// Their styles, one each.
        styles: Vec<Style>,
    },
    /// Syllables where they sound in audio ([`Generator::push_sounded`]), and marks at
    /// their own times ([`Generator::push_mark`]).
    Sounded(&'a [SoundedItem]),
    /// [`Feed::Sounded`] from a recording, then a rest to its end
    /// ([`Generator::rest_until`]), so that the stream lasts at least as long, the face
    /// in the last syllable's style.
    Recorded {
        /// The syllables and marks.
        items: &'a [SoundedItem],
        /// The recording's length, seconds.
        recording_s: f64,
    },
}

/// A text and a timing file that time different numbers of syllables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the text has {text} syllables but the timing times {timing}; they must match")]
pub struct SyllableCountError {
    /// The text's syllables.
    pub text: usize,
    /// The timing's syllables.
    pub timing: usize,
}

/// Why [`Feed::push_all`] stopped.
#[derive(Debug, thiserror::Error)]
pub enum FeedError<E> {
    /// The generator refused an input: a unit at `pos` in the text, a timed syllable at
    /// line `pos.line` (column 1) of the timing file, or (no `pos`) a sounded syllable, a
    /// mark or the rest after a recording.
    #[error("{}{source}", pos.map_or_else(String::new, |p| format!("{p}: ")))]
    Refused {
        /// Where the input came from, when it has a place.
        pos: Option<Pos>,
        /// What the generator said.
        #[source]
        source: GenError,
    },
    /// The callback failed.
    #[error("the callback stopped the feed")]
    Stopped(E),
}

impl<'a> Feed<'a> {
    /// Timed syllables, each in the style of the script's syllable at the same place (in
    /// the default style without a script).
    ///
    /// # Errors
    /// The script and the timing have different numbers of syllables.
    pub fn timed(
        syllables: Vec<TimedSyllable>,
        script: Option<&Script>,
    ) -> Result<Feed<'a>, SyllableCountError> {
        let styles: Vec<Style> = match script {
            Some(s) => {
                let styles: Vec<Style> = s.syllable_styles().collect();
                if styles.len() != syllables.len() {
                    return Err(SyllableCountError {
                        text: styles.len(),
                        timing: syllables.len(),
                    });
                }
                styles
            }
            None => vec![Style::default(); syllables.len()],
        };
        Ok(Feed::Timed { syllables, styles })
    }

    /// Gives everything to `g` in order, calling `each` after every push (to take the
    /// frames that became final). Returns the number of syllables. The input is not
    /// ended: call [`Generator::end_input`] after.
    ///
    /// # Errors
    /// [`FeedError::Refused`] with the generator's error and the input's place;
    /// [`FeedError::Stopped`] with the error of `each`.
    pub fn push_all<'m, E>(
        &self,
        g: &mut Generator<'m>,
        each: &mut dyn FnMut(&mut Generator<'m>) -> Result<(), E>,
    ) -> Result<usize, FeedError<E>> {
        let refused = |pos: Option<Pos>| move |source| FeedError::Refused { pos, source };
        match self {
            Feed::Text(s) => {
                for u in &s.units {
                    g.push(u).map_err(refused(Some(u.pos())))?;
                    each(g).map_err(FeedError::Stopped)?;
                }
                Ok(s.syllables().count())
            }
            Feed::Timed { syllables, styles } => {
                for (s, style) in syllables.iter().zip(styles) {
                    g.push_timed(&s.syllable, s.start_s, s.end_s, *style)
                        .map_err(refused(Some(Pos::new(s.line, 1, 0))))?;
                    each(g).map_err(FeedError::Stopped)?;
                }
                Ok(syllables.len())
            }
            Feed::Recorded { items, recording_s } => {
                let n = Feed::Sounded(items).push_all(g, each)?;
                let style = items
                    .iter()
                    .rev()
                    .find_map(|i| match i {
                        SoundedItem::Syllable { style, .. } => Some(*style),
                        SoundedItem::Mark { .. } => None,
                    })
                    .unwrap_or_default();
                g.rest_until(*recording_s, style).map_err(refused(None))?;
                each(g).map_err(FeedError::Stopped)?;
                Ok(n)
            }
            Feed::Sounded(items) => {
                let mut n = 0;
                for item in *items {
                    match item {
                        SoundedItem::Syllable {
                            syllable,
                            style,
                            times,
                        } => {
                            g.push_sounded(syllable, *times, *style)
                                .map_err(refused(None))?;
                            n += 1;
                        }
                        SoundedItem::Mark { name, t } => {
                            g.push_mark(name, *t).map_err(refused(None))?;
                        }
                    }
                    each(g).map_err(FeedError::Stopped)?;
                }
                Ok(n)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::GenOptions;
    use crate::model::Model;
    use crate::ssml;
    use crate::timing;

    type Never = std::convert::Infallible;

    fn frames_of(feed: &Feed<'_>) -> (usize, Vec<fap_format::fap::Frame>) {
        let mut g = Generator::new(Model::builtin(), GenOptions::default()).expect("options");
        let mut frames = Vec::new();
        let n = feed
            .push_all(&mut g, &mut |g| {
                g.poll(&mut frames);
                Ok::<(), Never>(())
            })
            .expect("fed");
        g.finish(&mut frames);
        (n, frames)
    }

    #[test]
    fn a_text_feed_gives_the_frames_of_generate() {
        let script = ssml::parse("你好，妈妈。", Default::default()).expect("text");
        let (n, frames) = frames_of(&Feed::Text(&script));
        assert_eq!(n, 4);
        let whole =
            crate::generate(&script, Model::builtin(), GenOptions::default()).expect("generated");
        assert_eq!(frames, whole.stream.frames);
    }

    #[test]
    fn a_timed_feed_takes_the_texts_styles_and_counts_must_match() {
        let timed = timing::parse_tsv("0.1\t0.3\tni3\n0.3\t0.6\thao3\n").expect("tsv");
        let script = ssml::parse(
            "<expression type=\"joy\">你好</expression>",
            Default::default(),
        )
        .expect("text");
        let Feed::Timed { styles, .. } = Feed::timed(timed.clone(), Some(&script)).expect("2")
        else {
            panic!("a timed feed");
        };
        assert_eq!(styles, script.syllable_styles().collect::<Vec<_>>());
        let one = ssml::parse("你", Default::default()).expect("text");
        assert_eq!(
            Feed::timed(timed.clone(), Some(&one)).err(),
            Some(SyllableCountError { text: 1, timing: 2 })
        );
        let feed = Feed::timed(timed, None).expect("no text");
        assert_eq!(frames_of(&feed).0, 2);
    }

    #[test]
    fn a_sounded_feeds_marks_are_at_their_own_times() {
        let sounded = |p: &str, start_s: f64, end_s: f64| SoundedItem::Syllable {
            syllable: crate::pinyin::parse(p).expect("pinyin"),
            style: Style::default(),
            times: Sounded {
                start_s,
                release_s: start_s + 0.05,
                end_s,
                closure_s: 0.0,
            },
        };
        let mark = |name: &str, t: f64| SoundedItem::Mark {
            name: name.to_owned(),
            t,
        };
        // A recording whose speech starts at 0.1 s, a mark before it and one in the pause
        // after the first syllable, and one in the silence after the last.
        let items = [
            mark("start", 0.05),
            sounded("ni3", 0.1, 0.4),
            mark("pause", 0.7),
            sounded("hao3", 0.9, 1.2),
            mark("end", 1.5),
        ];
        let mut g = Generator::new(Model::builtin(), GenOptions::default()).expect("options");
        let feed = Feed::Recorded {
            items: &items,
            recording_s: 2.0,
        };
        let n = feed
            .push_all(&mut g, &mut |_| Ok::<(), Never>(()))
            .expect("a mark before the first syllable is no obstacle");
        assert_eq!(n, 2);
        let marks: Vec<(String, f64)> = g
            .into_trace()
            .marks
            .into_iter()
            .map(|m| (m.name, m.t))
            .collect();
        assert_eq!(
            marks,
            [
                ("start".to_owned(), 0.05),
                ("pause".to_owned(), 0.7),
                ("end".to_owned(), 1.5)
            ]
        );
        // The frames are those of the same feed without marks: a mark places no segment.
        let unmarked: Vec<SoundedItem> = items
            .iter()
            .filter(|i| matches!(i, SoundedItem::Syllable { .. }))
            .cloned()
            .collect();
        let with = frames_of(&Feed::Sounded(&items));
        let without = frames_of(&Feed::Sounded(&unmarked));
        assert_eq!(with, without);
    }

    #[test]
    fn refusals_carry_the_place_and_callback_errors_come_back() {
        // The second syllable starts before the first ends: line 2 of the timing.
        let timed = [("ni3", 0.1, 0.5), ("hao3", 0.3, 0.6)]
            .into_iter()
            .zip(1..)
            .map(|((p, start_s, end_s), line)| TimedSyllable {
                syllable: crate::pinyin::parse(p).expect("pinyin"),
                start_s,
                end_s,
                line,
            })
            .collect();
        let feed = Feed::timed(timed, None).expect("no text");
        let mut g = Generator::new(Model::builtin(), GenOptions::default()).expect("options");
        let e = feed
            .push_all(&mut g, &mut |_| Ok::<(), Never>(()))
            .expect_err("out of order");
        assert!(
            matches!(
                e,
                FeedError::Refused {
                    pos: Some(Pos {
                        line: 2,
                        column: 1,
                        ..
                    }),
                    source: GenError::Order { .. }
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().starts_with("2:1: the syllable `hao3`"), "{e}");
        let script = ssml::parse("你好", Default::default()).expect("text");
        let mut g = Generator::new(Model::builtin(), GenOptions::default()).expect("options");
        let mut calls = 0;
        let e = Feed::Text(&script)
            .push_all(&mut g, &mut |_| {
                calls += 1;
                Err("stop")
            })
            .expect_err("stopped");
        assert!(matches!(e, FeedError::Stopped("stop")), "{e:?}");
        assert_eq!(calls, 1);
    }
}
