//! SRT and WebVTT subtitles with one cue per word.

use super::words::{push_syllables, spread};
use crate::timing::{TimedSyllable, TimingError};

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

/// A timestamp `[HH:]MM:SS(,|.)mmm` in seconds, or `None`.
fn timestamp(s: &str) -> Option<f64> {
    let (clock, millis) = s.split_once([',', '.'])?;
    if millis.is_empty() || millis.len() > 3 || !millis.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let parts: Vec<&str> = clock.split(':').collect();
    let number = |p: &str, max: u64| -> Option<u64> {
        (!p.is_empty() && p.len() <= 9 && p.bytes().all(|b| b.is_ascii_digit()))
            .then(|| p.parse::<u64>().ok())
            .flatten()
            .filter(|&v| v <= max)
    };
    let (h, m, sec) = match parts.as_slice() {
        [h, m, s] => (number(h, 999_999)?, number(m, 59)?, number(s, 59)?),
        [m, s] => (0, number(m, 59)?, number(s, 59)?),
        _ => return None,
    };
    let ms: f64 = format!("0.{millis}").parse().ok()?;
    Some((h * 3600 + m * 60 + sec) as f64 + ms)
}

/// Parses `start --> end [settings]` on line `line`; columns count from `line_text`.
fn timing_line(line_text: &str, line: u32) -> Result<(f64, f64), TimingError> {
    let column_of = |sub: &str| -> u32 {
        let at = sub.as_ptr() as usize - line_text.as_ptr() as usize;
        u32::try_from(line_text[..at].chars().count() + 1).unwrap_or(u32::MAX)
    };
    let (left, right) = line_text.split_once("-->").ok_or_else(|| TimingError {
        line,
        column: 1,
        message: "expected a cue timing `start --> end`".into(),
    })?;
    let start_text = left.trim();
    let end_text = right.split_whitespace().next().unwrap_or("");
    let start = timestamp(start_text).ok_or_else(|| TimingError {
        line,
        column: if start_text.is_empty() {
            1
        } else {
            column_of(start_text)
        },
        message: format!("`{start_text}` is not a timestamp (HH:MM:SS,mmm or MM:SS.mmm)"),
    })?;
    let end_column = if end_text.is_empty() {
        u32::try_from(line_text.chars().count() + 1).unwrap_or(u32::MAX)
    } else {
        column_of(end_text)
    };
    let end = timestamp(end_text).ok_or_else(|| TimingError {
        line,
        column: end_column,
        message: format!("`{end_text}` is not a timestamp (HH:MM:SS,mmm or MM:SS.mmm)"),
    })?;
    if end < start {
        return Err(TimingError {
            line,
            column: end_column,
            message: format!("the cue ends at {end} s, before its start {start} s"),
        });
    }
    Ok((start, end))
}

/// A cue's text without tags (`<i>`, `<c.x>`, `<00:00:01.000>`, `{\an8}`) and with the
/// entities subtitles use decoded.
fn plain(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut depth: Option<char> = None;
    for c in text.chars() {
        match (depth, c) {
            (None, '<') => depth = Some('>'),
            (None, '{') => depth = Some('}'),
            (Some(end), c) if c == end => depth = None,
            (Some(_), _) => {}
            (None, c) => out.push(c),
        }
    }
    out.replace("&nbsp;", " ")
        .replace("&lt;", " ")
        .replace("&gt;", " ")
        .replace("&amp;", " ")
}

/// One cue: its times, its text, and the line its text starts on.
struct Cue {
    start: f64,
    end: f64,
    text: String,
    line: u32,
    column: u32,
}

/// Reads cues from blocks of lines; `vtt` skips the header and NOTE, STYLE and REGION blocks.
fn cues(text: &str, vtt: bool) -> Result<Vec<Cue>, TimingError> {
    refuse_binary(text)?;
    let body_start = text.len() - text.trim_start_matches('\u{feff}').len();
    let lines: Vec<(u32, &str)> = text[body_start..]
        .lines()
        .enumerate()
        .map(|(k, l)| (u32::try_from(k + 1).unwrap_or(u32::MAX), l))
        .collect();
    let mut blocks: Vec<&[(u32, &str)]> = Vec::new();
    let mut from = 0;
    for k in 0..=lines.len() {
        if k == lines.len() || lines[k].1.trim().is_empty() {
            if k > from {
                blocks.push(&lines[from..k]);
            }
            from = k + 1;
        }
    }
    let mut out = Vec::new();
    for (b, block) in blocks.iter().enumerate() {
        let first = block[0].1.trim();
        if vtt
            && ((b == 0 && first.starts_with("WEBVTT"))
                || ["NOTE", "STYLE", "REGION"].iter().any(|k| {
                    first == *k
                        || first.starts_with(&format!("{k} "))
                        || first.starts_with(&format!("{k}\t"))
                }))
        {
            continue;
        }
        // An index (SRT) or identifier (WebVTT) line comes before the timing line.
        let timing_at = usize::from(!block[0].1.contains("-->"));
        let Some(&(line, timing)) = block.get(timing_at).filter(|(_, l)| l.contains("-->")) else {
            // After a cue number, the timing line was expected on the next line.
            let numbered = block.len() > 1 && first.bytes().all(|b| b.is_ascii_digit());
            return Err(TimingError {
                line: block[usize::from(numbered)].0,
                column: 1,
                message: "expected a cue timing `start --> end`".into(),
            });
        };
        if timing_at == 1 && !vtt && !first.bytes().all(|b| b.is_ascii_digit()) {
            let (l, c) = (block[0].0, 1);
            return Err(TimingError {
                line: l,
                column: c,
                message: format!("expected a cue number, found `{first}`"),
            });
        }
        let (start, end) = timing_line(timing, line)?;
        let rest = &block[timing_at + 1..];
        let text: Vec<String> = rest.iter().map(|(_, l)| plain(l)).collect();
        let (text_line, column) = rest.first().map_or((line, 1), |&(l, t)| {
            (
                l,
                u32::try_from(t.chars().take_while(|c| c.is_whitespace()).count() + 1).unwrap_or(1),
            )
        });
        out.push(Cue {
            start,
            end,
            text: text.join(" "),
            line: text_line,
            column,
        });
    }
    Ok(out)
}

fn push_cues(cues: &[Cue]) -> Result<Vec<TimedSyllable>, TimingError> {
    let mut out = Vec::new();
    for c in cues {
        push_syllables(
            &spread(c.text.trim(), c.start, c.end),
            c.line,
            c.column,
            &mut out,
        )?;
    }
    Ok(out)
}

/// Reads SubRip (SRT) subtitles: blocks of a cue number, `HH:MM:SS,mmm --> HH:MM:SS,mmm` and
/// the cue's text (one word), separated by blank lines.
///
/// # Errors
/// A block without a number or timing line, a timestamp that is not one, cues out of order.
pub fn parse_srt(text: &str) -> Result<Vec<TimedSyllable>, TimingError> {
    push_cues(&cues(text, false)?)
}

/// Reads WebVTT subtitles: a `WEBVTT` header, then cues of an optional identifier,
/// `[HH:]MM:SS.mmm --> [HH:]MM:SS.mmm [settings]` and the cue's text (one word); NOTE,
/// STYLE and REGION blocks are skipped, tags are removed.
///
/// # Errors
/// As [`parse_srt`].
pub fn parse_vtt(text: &str) -> Result<Vec<TimedSyllable>, TimingError> {
    push_cues(&cues(text, true)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(s: &[TimedSyllable]) -> Vec<(String, f64, f64)> {
        s.iter()
            .map(|t| {
                (
                    t.syllable.to_string(),
                    (t.start_s * 1e4).round() / 1e4,
                    (t.end_s * 1e4).round() / 1e4,
                )
            })
            .collect()
    }

    #[test]
    fn srt_cues_are_words() {
        let srt = "1\n00:00:00,100 --> 00:00:00,500\n你好\n\n2\n00:00:00,600 --> 00:00:00,800\n<i>吗</i>\n";
        let s = parse_srt(srt).expect("reads");
        assert_eq!(
            names(&s),
            [
                ("ni3".into(), 0.1, 0.3),
                ("hao3".into(), 0.3, 0.5),
                ("ma5".into(), 0.6, 0.8)
            ]
        );
        assert_eq!(s[2].line, 7);
        let e = parse_srt("1\n00:00:00,100 --> 00:00:0x,500\n你\n").expect_err("timestamp");
        assert_eq!((e.line, e.column), (2, 18), "{e}");
        let e = parse_srt("1\n00:00:00,500 --> 00:00:00,100\n你\n").expect_err("backwards");
        assert_eq!((e.line, e.column), (2, 18), "{e}");
        let e = parse_srt("x\n00:00:00,100 --> 00:00:00,500\n你\n").expect_err("number");
        assert_eq!((e.line, e.column), (1, 1), "{e}");
    }

    #[test]
    fn vtt_skips_notes_and_tags() {
        let vtt = "WEBVTT - words\n\nNOTE made by hand\n\nw1\n00:00.100 --> 00:00.500 align:start\n<v Speaker>你好</v>\n\n00:00:00.600 --> 00:00:00.800\n吗\n";
        let s = parse_vtt(vtt).expect("reads");
        assert_eq!(
            names(&s),
            [
                ("ni3".into(), 0.1, 0.3),
                ("hao3".into(), 0.3, 0.5),
                ("ma5".into(), 0.6, 0.8)
            ]
        );
        let e = parse_vtt("WEBVTT\n\n00:00.100 --> 00:00.300\n你\n\n00:00.050 --> 00:00.300\n好\n")
            .expect_err("out of order");
        assert_eq!((e.line, e.column), (7, 1), "{e}");
        assert_eq!(timestamp("01:02:03.5"), Some(3723.5));
        assert_eq!(timestamp("61:00.000"), None);
    }
}
