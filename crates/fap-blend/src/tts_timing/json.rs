//! The JSON timings: ElevenLabs' character alignment, Azure Speech's and edge-tts's events.

use serde_json::Value;

use super::words::{check_time, position_of, push_syllables, spread};
use crate::timing::{TimedSyllable, TimingError};

/// 100 ns ticks a second (Azure's and edge-tts's unit).
const TICKS_PER_S: f64 = 1e7;

fn syntax(e: &serde_json::Error) -> TimingError {
    TimingError {
        line: u32::try_from(e.line().max(1)).unwrap_or(u32::MAX),
        column: u32::try_from(e.column().max(1)).unwrap_or(u32::MAX),
        message: format!("malformed JSON: {e}"),
    }
}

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

/// Where the `nth` (0-based) `"key"` is in `text`, or the start.
fn key_position(text: &str, key: &str, nth: usize) -> (u32, u32) {
    let quoted = format!("\"{key}\"");
    text.match_indices(&quoted)
        .nth(nth)
        .map_or((1, 1), |(at, _)| position_of(text, at))
}

/// Reads ElevenLabs' alignment: a with-timestamps response (its `alignment`, else its
/// `normalized_alignment`) or the alignment object alone.
///
/// # Errors
/// Malformed JSON, missing or mismatched arrays, times that are not seconds or out of order.
pub fn parse_elevenlabs(text: &str) -> Result<Vec<TimedSyllable>, TimingError> {
    refuse_binary(text)?;
    let body = text.trim_start_matches('\u{feff}');
    let value: Value = serde_json::from_str(body).map_err(|e| syntax(&e))?;
    let at = |key: &str| {
        let (line, column) = key_position(text, key, 0);
        move |message: String| TimingError {
            line,
            column,
            message,
        }
    };
    let alignment = ["alignment", "normalized_alignment"]
        .iter()
        .find_map(|k| value.get(k).filter(|v| v.is_object()))
        .unwrap_or(&value);
    let array = |key: &str| -> Result<&Vec<Value>, TimingError> {
        alignment
            .get(key)
            .and_then(Value::as_array)
            .ok_or_else(|| at(key)(format!("expected an array `{key}` in the alignment")))
    };
    let characters = array("characters")?;
    let starts = array("character_start_times_seconds")?;
    let ends = array("character_end_times_seconds")?;
    if starts.len() != characters.len() || ends.len() != characters.len() {
        return Err(at("characters")(format!(
            "{} characters but {} start and {} end times; they must match",
            characters.len(),
            starts.len(),
            ends.len()
        )));
    }
    let (line, column) = key_position(text, "characters", 0);
    let mut chars = Vec::with_capacity(characters.len());
    for (k, ((c, s), e)) in characters.iter().zip(starts).zip(ends).enumerate() {
        let c = c
            .as_str()
            .ok_or_else(|| at("characters")(format!("character {k} is not a string")))?;
        let time = |v: &Value, key: &str, what: &str| -> Result<f64, TimingError> {
            let (line, column) = key_position(text, key, 0);
            let v = v.as_f64().ok_or_else(|| TimingError {
                line,
                column,
                message: format!("{what} of character {k} (`{c}`) is not a number"),
            })?;
            check_time(
                v,
                line,
                column,
                &format!("{what} of character {k} (`{c}`):"),
            )
        };
        let start_s = time(s, "character_start_times_seconds", "the start")?;
        let end_s = time(e, "character_end_times_seconds", "the end")?;
        if end_s < start_s {
            return Err(at("character_end_times_seconds")(format!(
                "character {k} (`{c}`) ends at {end_s} s, before its start {start_s} s"
            )));
        }
        chars.extend(spread(c, start_s, end_s));
    }
    let mut out = Vec::new();
    push_syllables(&chars, line, column, &mut out)?;
    Ok(out)
}

/// One event of a JSON-lines (or JSON array) file, with where it starts.
struct Event {
    value: Value,
    line: u32,
    column: u32,
}

/// The objects of a JSON-lines file (any whitespace between them), or of one JSON array;
/// `key` locates array elements for messages.
fn events(text: &str, key: &str) -> Result<Vec<Event>, TimingError> {
    refuse_binary(text)?;
    let bom = text.len() - text.trim_start_matches('\u{feff}').len();
    let body = &text[bom..];
    let mut out = Vec::new();
    let mut stream = serde_json::Deserializer::from_str(body).into_iter::<Value>();
    let mut from = 0;
    while let Some(next) = stream.next() {
        let value = next.map_err(|e| {
            let mut err = syntax(&e);
            if bom > 0 && err.line == 1 {
                err.column = err.column.saturating_add(1);
            }
            err
        })?;
        let skipped = body[from..].len() - body[from..].trim_start().len();
        let (line, column) = position_of(text, bom + from + skipped);
        from = stream.byte_offset();
        match value {
            Value::Array(items) => {
                for (k, value) in items.into_iter().enumerate() {
                    let (line, column) = key_position(text, key, k);
                    out.push(Event {
                        value,
                        line,
                        column,
                    });
                }
            }
            value => out.push(Event {
                value,
                line,
                column,
            }),
        }
    }
    Ok(out)
}

fn field_error(ev: &Event, message: String) -> TimingError {
    TimingError {
        line: ev.line,
        column: ev.column,
        message,
    }
}

fn ticks(ev: &Event, key: &str) -> Result<Option<f64>, TimingError> {
    match ev.value.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => {
            let t = v.as_f64().ok_or_else(|| {
                field_error(ev, format!("`{key}` is not a number of 100 ns ticks"))
            })?;
            check_time(t / TICKS_PER_S, ev.line, ev.column, &format!("`{key}`")).map(Some)
        }
    }
}

fn text_of<'a>(ev: &'a Event, key: &str) -> Result<Option<&'a str>, TimingError> {
    match ev.value.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(_) => Err(field_error(ev, format!("`{key}` is not a string"))),
    }
}

/// A word with its start and, when the file gives it, its end.
struct Word<'a> {
    text: &'a str,
    start_s: f64,
    end_s: Option<f64>,
    line: u32,
    column: u32,
}

/// Words without an end end at the next word's start, or (the last) at the duration model's
/// nominal [`LAST_SYLLABLE_S`] a syllable; `stops` (silences) end them sooner.
fn push_words(words: &[Word<'_>], stops: &[f64]) -> Result<Vec<TimedSyllable>, TimingError> {
    let mut out = Vec::new();
    for (k, w) in words.iter().enumerate() {
        let next = words.get(k + 1).map(|n| n.start_s);
        let end_s = match w.end_s {
            Some(e) => e,
            None => {
                let stop = stops.iter().copied().find(|&t| t > w.start_s);
                let nominal = w.start_s + LAST_SYLLABLE_S * w.text.chars().count().max(1) as f64;
                match (next, stop) {
                    (Some(n), Some(s)) => n.min(s),
                    (Some(n), None) => n,
                    (None, Some(s)) => s,
                    (None, None) => nominal,
                }
            }
        };
        if end_s < w.start_s {
            return Err(TimingError {
                line: w.line,
                column: w.column,
                message: format!(
                    "the word ends at {end_s} s, before its start {} s",
                    w.start_s
                ),
            });
        }
        push_syllables(
            &spread(w.text, w.start_s, end_s),
            w.line,
            w.column,
            &mut out,
        )?;
    }
    Ok(out)
}

/// The length given to each syllable of a last word whose end nothing tells, seconds.
pub const LAST_SYLLABLE_S: f64 = 0.25;

/// Reads Azure Speech events, one JSON object a line (or a JSON array of them):
/// word boundaries (`AudioOffset`, `Text`, optional `Duration`, `WordLength`,
/// `BoundaryType`; punctuation and sentence boundaries are skipped) and visemes
/// (`AudioOffset`, `VisemeId`). A word without `Duration` ends at the next word, or at the
/// next silence viseme (`VisemeId` 0) if that is sooner.
///
/// # Errors
/// Malformed JSON, an event without `AudioOffset`, a word boundary without `Text`, values of
/// the wrong type, times out of order, or no word boundary at all.
pub fn parse_azure(text: &str) -> Result<Vec<TimedSyllable>, TimingError> {
    let evs = events(text, "AudioOffset")?;
    let mut words = Vec::new();
    let mut stops = Vec::new();
    let mut visemes = 0usize;
    for ev in &evs {
        if !ev.value.is_object() {
            return Err(field_error(ev, "expected an event object".into()));
        }
        let start_s = ticks(ev, "AudioOffset")?
            .ok_or_else(|| field_error(ev, "the event has no `AudioOffset`".into()))?;
        if let Some(id) = ev.value.get("VisemeId") {
            let id = id
                .as_u64()
                .filter(|&v| v <= 21)
                .ok_or_else(|| field_error(ev, "`VisemeId` is not 0 to 21".into()))?;
            visemes += 1;
            if id == 0 {
                stops.push(start_s);
            }
            continue;
        }
        let boundary = text_of(ev, "BoundaryType")?.unwrap_or("Word");
        if boundary.contains("Punctuation") || boundary.contains("Sentence") {
            continue;
        }
        let word = text_of(ev, "Text")?.ok_or_else(|| {
            field_error(
                ev,
                "a word boundary without `Text` (or a viseme without `VisemeId`)".into(),
            )
        })?;
        if let Some(n) = ev.value.get("WordLength")
            && n.as_u64().is_none()
        {
            return Err(field_error(ev, "`WordLength` is not a count".into()));
        }
        let end_s = ticks(ev, "Duration")?.map(|d| start_s + d);
        words.push(Word {
            text: word,
            start_s,
            end_s,
            line: ev.line,
            column: ev.column,
        });
    }
    if words.is_empty() && visemes > 0 {
        return Err(TimingError {
            line: 1,
            column: 1,
            message: format!(
                "{visemes} viseme events but no word boundary: visemes alone carry no syllables; \
                 include the WordBoundary events (AudioOffset, Text)"
            ),
        });
    }
    stops.sort_by(f64::total_cmp);
    push_words(&words, &stops)
}

/// Reads edge-tts WordBoundary events (`offset`, `duration`, `text`, in 100 ns ticks), one
/// JSON object a line or a JSON array; events of another `type` (SentenceBoundary) are
/// skipped.
///
/// # Errors
/// Malformed JSON, a missing or mistyped field, or times out of order.
pub fn parse_edge_tts(text: &str) -> Result<Vec<TimedSyllable>, TimingError> {
    let evs = events(text, "offset")?;
    let mut words = Vec::new();
    for ev in &evs {
        if !ev.value.is_object() {
            return Err(field_error(ev, "expected an event object".into()));
        }
        if text_of(ev, "type")?.is_some_and(|t| t != "WordBoundary") {
            continue;
        }
        let start_s = ticks(ev, "offset")?
            .ok_or_else(|| field_error(ev, "the event has no `offset`".into()))?;
        let duration = ticks(ev, "duration")?
            .ok_or_else(|| field_error(ev, "the event has no `duration`".into()))?;
        let word = text_of(ev, "text")?
            .ok_or_else(|| field_error(ev, "the event has no `text`".into()))?;
        words.push(Word {
            text: word,
            start_s,
            end_s: Some(start_s + duration),
            line: ev.line,
            column: ev.column,
        });
    }
    push_words(&words, &[])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(s: &[TimedSyllable]) -> Vec<(String, f64, f64)> {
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
    fn elevenlabs_characters_keep_their_times() {
        let text = r#"{"audio_base64": "", "alignment": {
  "characters": ["你", "好", "，", "世", "界"],
  "character_start_times_seconds": [0.1, 0.3, 0.5, 0.7, 0.9],
  "character_end_times_seconds": [0.3, 0.5, 0.7, 0.9, 1.2]}}"#;
        let s = parse_elevenlabs(text).expect("reads");
        assert_eq!(
            summary(&s),
            [
                ("ni3".into(), 0.1, 0.3),
                ("hao3".into(), 0.3, 0.5),
                ("shi4".into(), 0.7, 0.9),
                ("jie4".into(), 0.9, 1.2)
            ]
        );
        let e = parse_elevenlabs(
            "{\"characters\": [\"a\"],\n \"character_start_times_seconds\": [0.1, 0.2],\n \"character_end_times_seconds\": [0.2]}",
        )
        .expect_err("lengths");
        assert_eq!((e.line, e.column), (1, 2), "{e}");
        let e = parse_elevenlabs("{\"characters\": [\"你\"],\n\"character_start_times_seconds\": [-1],\n\"character_end_times_seconds\": [0.2]}")
            .expect_err("negative");
        assert_eq!((e.line, e.column), (2, 1), "{e}");
        let e = parse_elevenlabs("{\"characters\": [\"你\",\n ]}").expect_err("syntax");
        assert_eq!((e.line, e.column), (2, 2), "{e}");
    }

    #[test]
    fn azure_words_end_at_the_next_word_or_silence() {
        let text = "{\"AudioOffset\": 1000000, \"Duration\": 4000000, \"Text\": \"你好\", \"WordLength\": 2, \"BoundaryType\": \"WordBoundary\"}\n\
            {\"AudioOffset\": 5000000, \"Text\": \"，\", \"BoundaryType\": \"PunctuationBoundary\"}\n\
            {\"AudioOffset\": 6000000, \"Text\": \"世界\", \"WordLength\": 2}\n\
            {\"AudioOffset\": 6000000, \"VisemeId\": 4}\n\
            {\"AudioOffset\": 9000000, \"VisemeId\": 0}\n";
        let s = parse_azure(text).expect("reads");
        assert_eq!(
            summary(&s),
            [
                ("ni3".into(), 0.1, 0.3),
                ("hao3".into(), 0.3, 0.5),
                ("shi4".into(), 0.6, 0.75),
                ("jie4".into(), 0.75, 0.9)
            ]
        );
        assert_eq!(s[2].line, 3);
        let e = parse_azure("{\"AudioOffset\": 1, \"VisemeId\": 2}\n").expect_err("visemes only");
        assert!(e.message.contains("WordBoundary"), "{e}");
        let e = parse_azure("{\"AudioOffset\": 1, \"Text\": \"你\"}\n  {\"AudioOffset\": \"x\"}\n")
            .expect_err("type");
        assert_eq!((e.line, e.column), (2, 3), "{e}");
        let e = parse_azure("{\"AudioOffset\": 1, \"Text\": \"你\"}\n{\"AudioOffset\": 2,}\n")
            .expect_err("syntax");
        assert_eq!(e.line, 2, "{e}");
    }

    #[test]
    fn edge_tts_events_as_lines_or_an_array() {
        let lines = "{\"type\": \"WordBoundary\", \"offset\": 1000000, \"duration\": 3000000, \"text\": \"你好\"}\n\
            {\"type\": \"SentenceBoundary\", \"offset\": 0, \"duration\": 9000000, \"text\": \"你好吗\"}\n\
            {\"type\": \"WordBoundary\", \"offset\": 4000000, \"duration\": 2000000, \"text\": \"吗\"}\n";
        let array = format!("[{}]", lines.lines().collect::<Vec<_>>().join(",\n"));
        for t in [lines.to_owned(), array] {
            let s = parse_edge_tts(&t).expect("reads");
            assert_eq!(
                summary(&s),
                [
                    ("ni3".into(), 0.1, 0.25),
                    ("hao3".into(), 0.25, 0.4),
                    ("ma5".into(), 0.4, 0.6)
                ]
            );
        }
        let e = parse_edge_tts("[{\"offset\": 1, \"duration\": 2, \"text\": \"你\"},\n {\"offset\": 1, \"text\": \"好\"}]")
            .expect_err("no duration");
        assert_eq!((e.line, e.column), (2, 3), "{e}");
    }
}
