//! Syllable timing from a TTS, and the viseme events it places.
//!
//! Two input formats:
//! - **Crystal TTVS** syllable files: one syllable per line, whitespace-separated columns
//!   `pinyin pause_before_s duration_s word_boundary tone stressed P A D`; `#` lines are
//!   comments. Syllable k starts after the pauses and durations of those before it plus its
//!   own pause.
//! - **TSV**: `start_s end_s syllable` per line (tone-numbered pinyin), `#` comments.
//!
//! [`viseme_events`] places each syllable's visemes inside its span: an initial takes the
//! first [`INITIAL_SHARE`] of the syllable, the final the rest (split among its parts by
//! their shares), and each viseme's target time t_c is the middle of its part. A silence
//! event is placed in every pause of at least [`MIN_PAUSE_S`], and before the first and
//! after the last syllable (the paper's left and right silences).

use crate::pinyin::{self, Decomposition, Syllable};
use crate::viseme::Viseme;

/// The share of a syllable taken by its initial, when it has one.
pub const INITIAL_SHARE: f64 = 0.3;

/// The shortest pause that gets a silence of its own, in seconds.
pub const MIN_PAUSE_S: f64 = 0.15;

/// How far before the first and after the last syllable the outer silences sit, seconds.
pub const EDGE_SILENCE_S: f64 = 0.15;

/// A syllable with its time span.
#[derive(Clone, Debug, PartialEq)]
pub struct TimedSyllable {
    /// The syllable.
    pub syllable: Syllable,
    /// Start, seconds.
    pub start_s: f64,
    /// End, seconds.
    pub end_s: f64,
    /// The line it came from (1-based).
    pub line: u32,
}

/// A timing file that could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{line}:{column}: {message}")]
pub struct TimingError {
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// What is wrong.
    pub message: String,
}

/// Binary input is reported as such, at its place.
fn refuse_binary(text: &str) -> Result<(), TimingError> {
    match fap_format::pos::find_binary(text) {
        Some((pos, c)) => Err(TimingError {
            line: pos.line,
            column: pos.column,
            message: fap_format::pos::binary_message(c),
        }),
        None => Ok(()),
    }
}

fn columns(line: &str) -> Vec<(u32, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line
        .char_indices()
        .chain(std::iter::once((line.len(), ' ')))
    {
        match (c.is_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                let column = line[..s].chars().count() as u32 + 1;
                out.push((column, &line[s..i]));
                start = None;
            }
            _ => {}
        }
    }
    out
}

fn seconds(line: u32, (column, text): (u32, &str), what: &str) -> Result<f64, TimingError> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(TimingError {
            line,
            column,
            message: format!("{what} `{text}` is not a non-negative number of seconds"),
        }),
    }
}

fn syllable(line: u32, column: u32, text: &str) -> Result<Syllable, TimingError> {
    pinyin::parse(text).map_err(|e| TimingError {
        line,
        column,
        message: e.to_string(),
    })
}

/// The content lines: `(line number, text)`, without comments and blank lines.
fn lines(text: &str) -> impl Iterator<Item = (u32, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i as u32 + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
}

/// Reads a Crystal TTVS syllable file.
///
/// # Errors
/// A line with fewer than 5 columns, a time or tone that is not a number, or a syllable
/// that is not pinyin, with its line and column.
pub fn parse_crystal(text: &str) -> Result<Vec<TimedSyllable>, TimingError> {
    refuse_binary(text)?;
    let mut out = Vec::new();
    let mut t = 0.0;
    for (line, l) in lines(text) {
        let cols = columns(l);
        if cols.len() < 5 {
            return Err(TimingError {
                line,
                column: 1,
                message: format!(
                    "{} column(s); expected at least 5: pinyin pause duration boundary tone",
                    cols.len()
                ),
            });
        }
        let pause = seconds(line, cols[1], "the pause")?;
        let duration = seconds(line, cols[2], "the duration")?;
        check_crystal_fields(line, &cols)?;
        let (tone_col, tone) = cols[4];
        if !matches!(tone, "0" | "1" | "2" | "3" | "4" | "5") {
            return Err(TimingError {
                line,
                column: tone_col,
                message: format!("the tone `{tone}` is not 0 to 5"),
            });
        }
        let s = syllable(line, cols[0].0, &format!("{}{tone}", cols[0].1))?;
        let start_s = t + pause;
        t = start_s + duration;
        out.push(TimedSyllable {
            syllable: s,
            start_s,
            end_s: t,
            line,
        });
    }
    Ok(out)
}

/// Checks the Crystal TTVS fields the generator does not use, so that a file that is not one
/// is refused rather than half read: the prosodic word boundary flag (0 or 1), the stressed
/// flag (0 or 1) and P, A, D (numbers), each where the line has it, and no more than nine
/// columns.
fn check_crystal_fields(line: u32, cols: &[(u32, &str)]) -> Result<(), TimingError> {
    let bad = |(column, text): (u32, &str), what: &str| TimingError {
        line,
        column,
        message: format!(
            "{what} `{}` is not {}",
            text.escape_debug(),
            if what.ends_with("flag") {
                "0 or 1"
            } else {
                "a number"
            }
        ),
    };
    if cols.len() > 9 {
        return Err(TimingError {
            line,
            column: cols[9].0,
            message: format!(
                "{} columns; a Crystal TTVS line has at most 9: pinyin pause duration boundary tone stressed P A D",
                cols.len()
            ),
        });
    }
    for (i, what) in [
        (3, "the prosodic word boundary flag"),
        (5, "the stressed flag"),
    ] {
        if let Some(&c) = cols.get(i)
            && !matches!(c.1, "0" | "1")
        {
            return Err(bad(c, what));
        }
    }
    for (i, what) in [(6, "P"), (7, "A"), (8, "D")] {
        if let Some(&c) = cols.get(i)
            && !c.1.parse::<f64>().is_ok_and(f64::is_finite)
        {
            return Err(bad(c, what));
        }
    }
    Ok(())
}

/// Reads a `start end syllable` TSV (seconds, tone-numbered pinyin).
///
/// # Errors
/// A line without three columns, times that are not numbers, an end before its start or a
/// start before the previous end, or a syllable that is not pinyin.
pub fn parse_tsv(text: &str) -> Result<Vec<TimedSyllable>, TimingError> {
    refuse_binary(text)?;
    let mut out: Vec<TimedSyllable> = Vec::new();
    for (line, l) in lines(text) {
        let cols = columns(l);
        if cols.len() != 3 {
            return Err(TimingError {
                line,
                column: 1,
                message: format!("{} column(s); expected 3: start end syllable", cols.len()),
            });
        }
        let start_s = seconds(line, cols[0], "the start")?;
        let end_s = seconds(line, cols[1], "the end")?;
        // A syllable may last no time (as in a Crystal TTVS file), but not end first.
        if end_s < start_s {
            return Err(TimingError {
                line,
                column: cols[1].0,
                message: format!("the end {end_s} is before the start {start_s}"),
            });
        }
        if let Some(prev) = out.last()
            && start_s < prev.end_s
        {
            return Err(TimingError {
                line,
                column: cols[0].0,
                message: format!(
                    "the start {start_s} is before the previous syllable's end {}",
                    prev.end_s
                ),
            });
        }
        let s = syllable(line, cols[2].0, cols[2].1)?;
        out.push(TimedSyllable {
            syllable: s,
            start_s,
            end_s,
            line,
        });
    }
    Ok(out)
}

/// Writes syllables `(start_s, end_s, syllable)` as the TSV [`parse_tsv`] reads: a comment
/// line naming the columns, then one line per syllable, times to 0.1 ms (what
/// `fap-gen --timing-out` writes from a trace's syllables).
pub fn write_tsv<'s>(syllables: impl IntoIterator<Item = (f64, f64, &'s str)>) -> String {
    use std::fmt::Write as _;
    let mut text = String::from("# start_s\tend_s\tsyllable (fap-gen --timing-out)\n");
    for (start, end, syllable) in syllables {
        // Writing to a String cannot fail.
        let _ = writeln!(text, "{start:.4}\t{end:.4}\t{syllable}");
    }
    text
}

/// A viseme placed in time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisemeEvent {
    /// The viseme.
    pub viseme: Viseme,
    /// Its target time t_c, seconds.
    pub t_c: f64,
    /// The syllable it belongs to (index in the input), `None` for silences.
    pub syllable: Option<usize>,
}

/// Places the visemes of one syllable spanning `start_s..end_s` (see the module
/// documentation), appending them to `out`.
pub fn syllable_events(
    syllable: &Syllable,
    start_s: f64,
    end_s: f64,
    index: Option<usize>,
    out: &mut Vec<VisemeEvent>,
) {
    let Decomposition {
        initial,
        final_parts,
    } = pinyin::decompose(syllable);
    let len = end_s - start_s;
    let mut t = start_s;
    let final_len = match initial {
        Some(v) => {
            let d = len * INITIAL_SHARE;
            out.push(VisemeEvent {
                viseme: v,
                t_c: t + d / 2.0,
                syllable: index,
            });
            t += d;
            len - d
        }
        None => len,
    };
    for (v, share) in final_parts {
        let d = final_len * f64::from(share);
        out.push(VisemeEvent {
            viseme: v,
            t_c: t + d / 2.0,
            syllable: index,
        });
        t += d;
    }
}

/// Where one syllable sounds in synthesized or recorded audio, as measured on the samples
/// (see [`sounded_events`]). Unlike a [`TimedSyllable`], whose span holds all of the
/// syllable, `start_s` is where its sound begins: after the silent closure of a stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sounded {
    /// The onset of the sound (a stop's burst), seconds.
    pub start_s: f64,
    /// Where the vowel's energy rises: the end of a nasal, liquid or fricative initial.
    pub release_s: f64,
    /// The end of the sound, seconds.
    pub end_s: f64,
    /// The silence before `start_s` that a stop's closure takes, seconds (0: none).
    pub closure_s: f64,
}

/// The shortest initial [`sounded_events`] takes from a measured release, seconds; below
/// it the initial gets [`INITIAL_SHARE`] of the syllable.
pub const MIN_SOUNDED_INITIAL_S: f64 = 0.02;

/// True for the initials that close the vocal tract in silence before a burst (stops and
/// affricates): their viseme belongs in the silence before the syllable's sound.
pub fn closes_before_sound(initial: &str) -> bool {
    matches!(
        initial,
        "b" | "p" | "d" | "t" | "g" | "k" | "j" | "q" | "z" | "c" | "zh" | "ch"
    )
}

/// True for the nasal initials, which close the mouth while they sound (a murmur through the
/// nose) up to the vowel's release: their viseme belongs in that murmur.
pub fn closes_in_murmur(initial: &str) -> bool {
    matches!(initial, "m" | "n")
}

/// Places the visemes of a syllable from where it sounds: a stop's or affricate's viseme
/// in the middle of its closure (the `closure_s` of silence before the burst), another
/// initial's in the middle of `start_s..release_s` (a nasal's murmur, a fricative's noise),
/// and the final's parts over the rest up to `end_s`, by their shares.
pub fn sounded_events(
    syllable: &Syllable,
    times: Sounded,
    index: Option<usize>,
    out: &mut Vec<VisemeEvent>,
) {
    let Decomposition {
        initial,
        final_parts,
    } = pinyin::decompose(syllable);
    let Sounded {
        start_s,
        release_s,
        end_s,
        closure_s,
    } = times;
    let mut t = start_s;
    if let Some(v) = initial {
        let stop = syllable.initial.is_some_and(closes_before_sound) && closure_s > 0.0;
        let (from, to) = if stop {
            (start_s - closure_s, start_s)
        } else if release_s >= start_s + MIN_SOUNDED_INITIAL_S && release_s < end_s {
            (start_s, release_s)
        } else {
            (start_s, start_s + (end_s - start_s) * INITIAL_SHARE)
        };
        out.push(VisemeEvent {
            viseme: v,
            t_c: (from + to) / 2.0,
            syllable: index,
        });
        t = to;
    }
    let final_len = end_s - t;
    for (v, share) in final_parts {
        let d = final_len * f64::from(share);
        out.push(VisemeEvent {
            viseme: v,
            t_c: t + d / 2.0,
            syllable: index,
        });
        t += d;
    }
}

/// A silence segment: plateau start, target time, plateau end (seconds).
pub type SilenceSpan = (f64, f64, f64);

/// The left silence before a first syllable starting at `start_s`: t_c is
/// [`EDGE_SILENCE_S`] before it (not before 0), its plateau runs from 0 to t_c.
pub fn left_silence(start_s: f64) -> SilenceSpan {
    let t_c = (start_s - EDGE_SILENCE_S).max(0.0);
    (0.0, t_c, t_c)
}

/// The silence in a pause from `prev_end_s` to `next_start_s`, if it lasts at least
/// [`MIN_PAUSE_S`]: t_c in its middle, plateau from [`EDGE_SILENCE_S`] after the pause starts
/// to as much before it ends.
pub fn pause_silence(prev_end_s: f64, next_start_s: f64) -> Option<SilenceSpan> {
    let gap = next_start_s - prev_end_s;
    (gap >= MIN_PAUSE_S).then(|| {
        let t_c = prev_end_s + gap / 2.0;
        (
            (prev_end_s + EDGE_SILENCE_S).min(t_c),
            t_c,
            (next_start_s - EDGE_SILENCE_S).max(t_c),
        )
    })
}

/// The right silence after a last syllable ending at `end_s`: t_c [`EDGE_SILENCE_S`] after
/// it, plateau to `stream_end_s`.
pub fn right_silence(end_s: f64, stream_end_s: f64) -> SilenceSpan {
    let t_c = end_s + EDGE_SILENCE_S;
    (t_c, t_c, stream_end_s.max(t_c))
}

/// Places the visemes of timed syllables (see the module documentation).
pub fn viseme_events(syllables: &[TimedSyllable]) -> Vec<VisemeEvent> {
    let mut out = Vec::new();
    let Some(first) = syllables.first() else {
        return out;
    };
    let silence = |t_c: f64| VisemeEvent {
        viseme: Viseme::Sil,
        t_c,
        syllable: None,
    };
    out.push(silence(left_silence(first.start_s).1));
    for (k, s) in syllables.iter().enumerate() {
        if k > 0
            && let Some((_, t_c, _)) = pause_silence(syllables[k - 1].end_s, s.start_s)
        {
            out.push(silence(t_c));
        }
        syllable_events(&s.syllable, s.start_s, s.end_s, Some(k), &mut out);
    }
    if let Some(last) = syllables.last() {
        out.push(silence(right_silence(last.end_s, last.end_s).1));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crystal_fields_not_read_are_still_checked() {
        let good = "zhei 0.000000 0.291000 1 4 1 0.0 0.0 0.0\nge 0.3 0.232 1 4\n";
        assert_eq!(parse_crystal(good).expect("a Crystal file").len(), 2);
        for (text, want) in [
            (
                "ge 0.3 0.2 2 4 1 0 0 0\n",
                (1, 12, "the prosodic word boundary flag `2` is not 0 or 1"),
            ),
            (
                "ge 0.3 0.2 1 4 yes 0 0 0\n",
                (1, 16, "the stressed flag `yes` is not 0 or 1"),
            ),
            ("ge 0.3 0.2 1 4 1 0 x 0\n", (1, 20, "A `x` is not a number")),
            (
                "ge 0.3 0.2 1 4 1 0 0 inf\n",
                (1, 22, "D `inf` is not a number"),
            ),
            (
                "ge 0.3 0.2 1 4 1 0 0 0 9\n",
                (1, 24, "10 columns; a Crystal TTVS line has at most 9"),
            ),
        ] {
            let e = parse_crystal(text).expect_err(text);
            assert_eq!((e.line, e.column), (want.0, want.1), "{text}: {e:?}");
            assert!(e.message.starts_with(want.2), "{text}: {}", e.message);
        }
    }

    fn sounded(text: &str, times: Sounded) -> Vec<(&'static str, f64)> {
        let s = pinyin::parse(text).expect("syllable");
        let mut out = Vec::new();
        sounded_events(&s, times, Some(0), &mut out);
        out.iter().map(|e| (e.viseme.label(), e.t_c)).collect()
    }

    #[test]
    fn a_stop_closes_in_the_silence_before_its_burst() {
        let t = Sounded {
            start_s: 1.0,
            release_s: 1.05,
            end_s: 1.2,
            closure_s: 0.06,
        };
        let e = sounded("ba1", t);
        assert_eq!(e[0].0, "b");
        // The middle of the closure, 1.0 - 0.06 = 0.94 to 1.0.
        assert!((e[0].1 - 0.97).abs() < 1e-9, "{e:?}");
        // The final takes all of the sound: the middle of 1.0..1.2.
        assert!((e[1].1 - 1.1).abs() < 1e-9, "{e:?}");
        // Without a closure, the stop is placed like any initial.
        let e = sounded(
            "ba1",
            Sounded {
                closure_s: 0.0,
                ..t
            },
        );
        // In the middle of its sound up to the release, 1.0..1.05.
        assert!((e[0].1 - 1.025).abs() < 1e-9, "{e:?}");
    }

    #[test]
    fn a_nasal_closes_during_its_murmur() {
        let t = Sounded {
            start_s: 2.0,
            release_s: 2.08,
            end_s: 2.3,
            closure_s: 0.06,
        };
        let e = sounded("ma1", t);
        // m in the middle of its murmur (2.0..2.08; a nasal takes no closure), a over the
        // rest (2.08..2.3, middle 2.19).
        assert!((e[0].1 - 2.04).abs() < 1e-9, "{e:?}");
        assert!((e[1].1 - 2.19).abs() < 1e-9, "{e:?}");
        // A release too near the onset (or outside the sound) falls back to the share.
        let e = sounded(
            "ma1",
            Sounded {
                release_s: 2.005,
                ..t
            },
        );
        assert!((e[0].1 - (2.0 + 0.3 * 0.3 / 2.0)).abs() < 1e-9, "{e:?}");
        // A syllable without an initial is all final.
        let e = sounded("a1", t);
        assert_eq!(e.len(), 1);
        // The middle of 2.0..2.3.
        assert!((e[0].1 - 2.15).abs() < 1e-9, "{e:?}");
    }

    const CRYSTAL: &str = "# Pinyin Bef_Pause_Duration Syllable_Duration Prosodic_Word_Boundary_Flag Tone Stressed_Flag P A D\n#\n\
        er 0.000000 0.250000 1 4 1 0.0 0.0 0.0\n\
        ba 0.300000 0.200000 1 2 1 0.0 0.0 0.0\n";

    #[test]
    fn crystal_file_timing() {
        let s = parse_crystal(CRYSTAL).expect("valid");
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].syllable.to_string(), "er4");
        assert_eq!((s[0].start_s, s[0].end_s), (0.0, 0.25));
        // ba starts after er (0.25 s) and its own pause (0.3 s), and lasts 0.2 s.
        assert!((s[1].start_s - 0.55).abs() < 1e-12 && (s[1].end_s - 0.75).abs() < 1e-12);
        assert_eq!(s[1].line, 4);
    }

    #[test]
    fn events_fall_inside_their_syllables() {
        let s = parse_crystal(CRYSTAL).expect("valid");
        let e = viseme_events(&s);
        let labels: Vec<&str> = e.iter().map(|v| v.viseme.label()).collect();
        assert_eq!(labels, ["sil", "er", "sil", "b", "a", "sil"]);
        for ev in &e {
            if let Some(k) = ev.syllable {
                assert!(ev.t_c > s[k].start_s && ev.t_c < s[k].end_s, "{ev:?}");
            }
        }
        // b takes the first 30 % of ba (0.55..0.75): t_c at 0.58; a the rest: t_c at 0.68.
        assert!(
            (e[3].t_c - 0.58).abs() < 1e-9 && (e[4].t_c - 0.68).abs() < 1e-9,
            "{e:?}"
        );
    }

    #[test]
    fn written_tsv_reads_back() {
        let text = write_tsv([(0.1, 0.35, "ni3"), (0.35, 0.600_04, "hao3")]);
        assert_eq!(
            text,
            "# start_s\tend_s\tsyllable (fap-gen --timing-out)\n0.1000\t0.3500\tni3\n0.3500\t0.6000\thao3\n"
        );
        let back = parse_tsv(&text).expect("valid");
        assert_eq!(
            back.iter()
                .map(|t| (t.start_s, t.end_s, t.syllable.to_string(), t.line))
                .collect::<Vec<_>>(),
            [
                (0.1, 0.35, "ni3".to_owned(), 2),
                (0.35, 0.6, "hao3".to_owned(), 3)
            ]
        );
    }

    #[test]
    fn tsv_timing_and_its_errors() {
        let s =
            parse_tsv("# start end syllable\n0.10\t0.35\tni3\n0.35 0.60 hao3\n").expect("valid");
        assert_eq!(
            s.iter().map(|t| t.syllable.to_string()).collect::<Vec<_>>(),
            ["ni3", "hao3"]
        );
        let e = parse_tsv("0.1 0.3 ni3\n0.2 0.5 hao3\n").expect_err("overlap");
        assert_eq!((e.line, e.column), (2, 1));
        let e = parse_tsv("0.1 0.05 ni3\n").expect_err("end before start");
        assert_eq!((e.line, e.column), (1, 5));
        // A syllable that lasts no time reads, as it does from a Crystal TTVS file
        // (found by the timing_parse fuzz target: Crystal accepted what TSV refused).
        let zero = parse_tsv("0.2 0.2 ni3\n").expect("zero length");
        assert_eq!((zero[0].start_s, zero[0].end_s), (0.2, 0.2));
        let crystal = parse_crystal("ni 0.2 0.0 1 3 1 0 0 0\n").expect("crystal");
        assert_eq!(crystal[0].start_s, crystal[0].end_s);
        let e = parse_tsv("0.1 0.3 nx3\n").expect_err("not pinyin");
        assert_eq!((e.line, e.column), (1, 9));
        assert!(parse_tsv("0.1 0.3\n").is_err());
        let e = parse_crystal("ba 0.0 abc 1 2 1 0 0 0\n").expect_err("duration");
        assert_eq!(
            (e.line, e.column, e.message.as_str()),
            (
                1,
                8,
                "the duration `abc` is not a non-negative number of seconds"
            )
        );
        let e = parse_crystal("ba 0.0 0.2 1 7 1 0 0 0\n").expect_err("tone");
        assert_eq!(e.column, 14);
    }
}
