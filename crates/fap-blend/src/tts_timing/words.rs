//! Words (or characters) with times, read into timed syllables.

use crate::ssml::{self, TextOptions, Unit};
use crate::timing::{TimedSyllable, TimingError};

/// A character with its span, seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TimedChar {
    pub c: char,
    pub start_s: f64,
    pub end_s: f64,
}

/// 1-based line and column (characters) of byte `offset` in `text`.
pub(crate) fn position_of(text: &str, offset: usize) -> (u32, u32) {
    let mut at = offset.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |k| k + 1);
    let column = before[line_start..].chars().count() + 1;
    (
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(column).unwrap_or(u32::MAX),
    )
}

/// A time read from a file: finite and not negative.
pub(crate) fn check_time(v: f64, line: u32, column: u32, what: &str) -> Result<f64, TimingError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(TimingError {
            line,
            column,
            message: format!("{what} {v} is not a non-negative number of seconds"),
        })
    }
}

/// The characters of a word spanning `start_s..end_s`, each an equal share.
pub(crate) fn spread(text: &str, start_s: f64, end_s: f64) -> Vec<TimedChar> {
    let n = text.chars().count().max(1) as f64;
    let len = end_s - start_s;
    text.chars()
        .enumerate()
        .map(|(k, c)| TimedChar {
            c,
            start_s: start_s + len * k as f64 / n,
            end_s: start_s + len * (k as f64 + 1.0) / n,
        })
        .collect()
}

/// Characters that are read as text; markup characters stand as spaces, so that a word is
/// always plain text.
fn readable(c: char) -> char {
    if matches!(c, '<' | '>' | '&') || c.is_control() {
        ' '
    } else {
        c
    }
}

/// Appends the syllables `chars` read as, each spanning the characters it was read from
/// (several syllables read from the same characters, a number's, share their span
/// equally). `line` and `column` locate the word for errors.
///
/// # Errors
/// A word the text reader refuses (bad pinyin, over its limits), or times out of order.
pub(crate) fn push_syllables(
    chars: &[TimedChar],
    line: u32,
    column: u32,
    out: &mut Vec<TimedSyllable>,
) -> Result<(), TimingError> {
    let text: String = chars.iter().map(|t| readable(t.c)).collect();
    let script = ssml::parse(&text, TextOptions::default()).map_err(|e| TimingError {
        line,
        column,
        message: format!("the word `{}` cannot be read: {e}", text.trim()),
    })?;
    // Byte offset of each character, to find the characters a syllable came from.
    let offsets: Vec<usize> = text.char_indices().map(|(b, _)| b).collect();
    let mut groups: Vec<(usize, usize, Vec<crate::pinyin::Syllable>)> = Vec::new();
    for u in script.units {
        let Unit::Syllable {
            syllable,
            text: t,
            pos,
            ..
        } = u
        else {
            continue;
        };
        let first = offsets.partition_point(|&b| (b as u64) < pos.offset);
        let count = t.chars().count().max(1);
        let last = (first + count)
            .min(chars.len())
            .max(first + 1)
            .min(chars.len());
        let first = first.min(last.saturating_sub(1));
        match groups.last_mut() {
            Some((f, _, syls)) if *f == first => syls.push(syllable),
            _ => groups.push((first, last, vec![syllable])),
        }
    }
    for (first, last, syls) in groups {
        let start = chars[first].start_s;
        let end = chars[last - 1].end_s.max(start);
        let n = syls.len() as f64;
        for (k, s) in syls.into_iter().enumerate() {
            let start_s = start + (end - start) * k as f64 / n;
            let end_s = start + (end - start) * (k as f64 + 1.0) / n;
            push_in_order(out, s, start_s, end_s, line, column)?;
        }
    }
    Ok(())
}

/// Appends one syllable, cutting the previous one's end where they overlap.
fn push_in_order(
    out: &mut Vec<TimedSyllable>,
    syllable: crate::pinyin::Syllable,
    start_s: f64,
    end_s: f64,
    line: u32,
    column: u32,
) -> Result<(), TimingError> {
    if let Some(prev) = out.last_mut() {
        if start_s < prev.start_s {
            return Err(TimingError {
                line,
                column,
                message: format!(
                    "this word starts at {start_s} s, before the previous one (at {} s); events must be in order",
                    prev.start_s
                ),
            });
        }
        prev.end_s = prev.end_s.min(start_s);
    }
    out.push(TimedSyllable {
        syllable,
        start_s,
        end_s,
        line,
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_word_is_split_into_its_syllables() {
        let mut out = Vec::new();
        push_syllables(&spread("你好", 1.0, 1.4), 3, 5, &mut out).expect("reads");
        let got: Vec<(String, f64, f64)> = out
            .iter()
            .map(|s| (s.syllable.to_string(), s.start_s, s.end_s))
            .collect();
        assert_eq!(
            got,
            [("ni3".into(), 1.0, 1.2), ("hao3".into(), 1.2, 1.4)],
            "{got:?}"
        );
        // Punctuation reads as no syllable; markup characters are plain text.
        push_syllables(&spread("，<&>", 1.4, 1.5), 4, 1, &mut out).expect("reads");
        assert_eq!(out.len(), 2);
        // A word that starts before the previous one is refused at its place.
        let e = push_syllables(&spread("吗", 0.5, 0.6), 9, 2, &mut out).expect_err("order");
        assert_eq!((e.line, e.column), (9, 2));
        assert_eq!(position_of("ab\n你好x", 9), (2, 3));
    }
}
