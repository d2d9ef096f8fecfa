//! Syllable timing from the word and character timings that TTS services return, read into
//! the same [`TimedSyllable`]s as the Crystal TTVS and TSV readers of [`crate::timing`].
//!
//! Five inputs, told apart by their content ([`detect`]):
//! - **ElevenLabs**: the `alignment` (or `normalized_alignment`) object of a
//!   with-timestamps response, or that object alone: `characters`,
//!   `character_start_times_seconds`, `character_end_times_seconds`.
//! - **Azure Speech**: word-boundary events (`AudioOffset` in 100 ns ticks, `Text`,
//!   optional `Duration` in ticks, `WordLength`, `BoundaryType`) and viseme events
//!   (`AudioOffset`, `VisemeId`) as JSON lines (or a JSON array).
//! - **edge-tts**: `WordBoundary` events (`offset`, `duration` in 100 ns ticks, `text`) as
//!   JSON lines (or a JSON array).
//! - **SRT** and **WebVTT** subtitles with one cue per word.
//!
//! A word's text is read as the project reads any text ([`crate::ssml::parse`]); a word of
//! several syllables has its span split among them, each character an equal share (with
//! ElevenLabs, every character has its own times). Punctuation, and words that read as no
//! syllable, are skipped. An event that starts before the previous one ended cuts the
//! previous syllable's end; one that starts before the previous one started is an error.

mod json;
mod subtitle;
mod words;

use crate::timing::{TimedSyllable, TimingError};

pub use json::{parse_azure, parse_edge_tts, parse_elevenlabs};
pub use subtitle::{parse_srt, parse_vtt};

/// A TTS service's timing format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ServiceFormat {
    /// ElevenLabs' character alignment (JSON).
    ElevenLabs,
    /// Azure Speech word-boundary and viseme events (JSON lines).
    Azure,
    /// edge-tts WordBoundary events (JSON lines).
    EdgeTts,
    /// SubRip subtitles, one cue per word.
    Srt,
    /// WebVTT subtitles, one cue per word.
    WebVtt,
}

impl ServiceFormat {
    /// The format's name, as messages and `--timing-format` spell it.
    pub fn name(self) -> &'static str {
        match self {
            ServiceFormat::ElevenLabs => "elevenlabs",
            ServiceFormat::Azure => "azure",
            ServiceFormat::EdgeTts => "edge-tts",
            ServiceFormat::Srt => "srt",
            ServiceFormat::WebVtt => "vtt",
        }
    }
}

/// Tells a service's timing file by its content: `None` for anything else (Crystal TTVS or
/// TSV, which [`crate::timing`] reads).
///
/// # Errors
/// JSON that is none of the three JSON formats (it is no Crystal or TSV file either).
pub fn detect(text: &str) -> Result<Option<ServiceFormat>, TimingError> {
    let body = text.trim_start_matches('\u{feff}');
    let Some(first) = body.trim_start().chars().next() else {
        return Ok(None);
    };
    if first == '{' || first == '[' {
        // Key names decide; each format has one the others lack.
        return if body.contains("\"character_start_times_seconds\"") {
            Ok(Some(ServiceFormat::ElevenLabs))
        } else if body.contains("\"AudioOffset\"") {
            Ok(Some(ServiceFormat::Azure))
        } else if body.contains("\"offset\"") {
            Ok(Some(ServiceFormat::EdgeTts))
        } else {
            let (line, column) = words::position_of(text, text.len() - body.trim_start().len());
            Err(TimingError {
                line,
                column,
                message: "JSON that is no known timing: expected ElevenLabs' alignment \
                          (character_start_times_seconds), Azure events (AudioOffset) or \
                          edge-tts WordBoundary events (offset)"
                    .into(),
            })
        };
    }
    let mut lines = body.lines().map(str::trim).filter(|l| !l.is_empty());
    let head = lines.next().unwrap_or("");
    if head == "WEBVTT" || head.starts_with("WEBVTT ") || head.starts_with("WEBVTT\t") {
        return Ok(Some(ServiceFormat::WebVtt));
    }
    let srt_index = !head.is_empty() && head.bytes().all(|b| b.is_ascii_digit());
    if (srt_index && lines.next().is_some_and(|l| l.contains("-->"))) || head.contains("-->") {
        return Ok(Some(ServiceFormat::Srt));
    }
    Ok(None)
}

/// Reads a service's timing file in `format`.
///
/// # Errors
/// Malformed input, with its line and column.
pub fn parse(text: &str, format: ServiceFormat) -> Result<Vec<TimedSyllable>, TimingError> {
    match format {
        ServiceFormat::ElevenLabs => parse_elevenlabs(text),
        ServiceFormat::Azure => parse_azure(text),
        ServiceFormat::EdgeTts => parse_edge_tts(text),
        ServiceFormat::Srt => parse_srt(text),
        ServiceFormat::WebVtt => parse_vtt(text),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Words of one to three characters, each read as one syllable, with their spans in
    /// milliseconds (gaps allowed).
    fn words() -> impl Strategy<Value = Vec<(String, u64, u64)>> {
        let word = (
            proptest::collection::vec(
                proptest::sample::select(vec!['天', '好', '我', '们', '大', '山']),
                1..4,
            ),
            0u64..400,
            30u64..900,
        );
        proptest::collection::vec(word, 1..12).prop_map(|ws| {
            let mut t = 0;
            ws.into_iter()
                .map(|(chars, gap, len)| {
                    let start = t + gap;
                    t = start + len;
                    (chars.into_iter().collect(), start, t)
                })
                .collect()
        })
    }

    fn clock(ms: u64, sep: char) -> String {
        format!(
            "{:02}:{:02}:{:02}{sep}{:03}",
            ms / 3_600_000,
            ms / 60_000 % 60,
            ms / 1000 % 60,
            ms % 1000
        )
    }

    proptest! {
        #[test]
        fn every_format_gives_back_the_words_it_was_written_with(ws in words()) {
            let srt: String = ws.iter().enumerate().map(|(k, (w, s, e))| {
                format!("{}\n{} --> {}\n{w}\n\n", k + 1, clock(*s, ','), clock(*e, ','))
            }).collect();
            let vtt = format!("WEBVTT\n\n{}", ws.iter().map(|(w, s, e)| {
                format!("{} --> {}\n{w}\n\n", clock(*s, '.'), clock(*e, '.'))
            }).collect::<String>());
            let edge: String = ws.iter().map(|(w, s, e)| {
                format!("{{\"type\": \"WordBoundary\", \"offset\": {}, \"duration\": {}, \"text\": \"{w}\"}}\n", s * 10_000, (e - s) * 10_000)
            }).collect();
            let azure: String = ws.iter().map(|(w, s, e)| {
                format!("{{\"AudioOffset\": {}, \"Duration\": {}, \"Text\": \"{w}\", \"WordLength\": {}}}\n", s * 10_000, (e - s) * 10_000, w.chars().count())
            }).collect();
            let mut chars = Vec::new();
            let mut starts = Vec::new();
            let mut ends = Vec::new();
            for (w, s, e) in &ws {
                let n = w.chars().count() as u64;
                for (k, c) in w.chars().enumerate() {
                    let k = k as u64;
                    chars.push(format!("\"{c}\""));
                    starts.push(format!("{}", (s + (e - s) * k / n) as f64 / 1000.0));
                    ends.push(format!("{}", (s + (e - s) * (k + 1) / n) as f64 / 1000.0));
                }
            }
            let eleven = format!(
                "{{\"alignment\": {{\"characters\": [{}], \"character_start_times_seconds\": [{}], \"character_end_times_seconds\": [{}]}}}}",
                chars.join(", "), starts.join(", "), ends.join(", ")
            );
            let expected: Vec<f64> = ws.iter().map(|(_, s, _)| *s as f64 / 1000.0).collect();
            let count: usize = ws.iter().map(|(w, _, _)| w.chars().count()).sum();
            for (text, format) in [
                (srt, ServiceFormat::Srt),
                (vtt, ServiceFormat::WebVtt),
                (edge, ServiceFormat::EdgeTts),
                (azure, ServiceFormat::Azure),
                (eleven, ServiceFormat::ElevenLabs),
            ] {
                prop_assert_eq!(detect(&text).expect("detects"), Some(format));
                let got = parse(&text, format).expect("reads");
                prop_assert_eq!(got.len(), count, "{}", text);
                // Each word's first syllable starts where the word does.
                let mut k = 0;
                for ((w, _, _), start) in ws.iter().zip(&expected) {
                    prop_assert!((got[k].start_s - start).abs() < 1e-3, "{} {:?}", text, got[k]);
                    k += w.chars().count();
                }
                for pair in got.windows(2) {
                    prop_assert!(pair[0].end_s <= pair[1].start_s + 1e-9);
                }
            }
        }
    }

    #[test]
    fn formats_are_told_by_content() {
        let d = |t: &str| detect(t).expect("detects");
        assert_eq!(
            d("{\"alignment\": {\"characters\": [], \"character_start_times_seconds\": []}}"),
            Some(ServiceFormat::ElevenLabs)
        );
        assert_eq!(
            d("{\"AudioOffset\": 500000, \"Text\": \"你好\"}\n"),
            Some(ServiceFormat::Azure)
        );
        assert_eq!(
            d("[{\"type\": \"WordBoundary\", \"offset\": 1, \"duration\": 2, \"text\": \"你\"}]"),
            Some(ServiceFormat::EdgeTts)
        );
        assert_eq!(
            d("WEBVTT\n\n00:00.000 --> 00:00.300\n你\n"),
            Some(ServiceFormat::WebVtt)
        );
        assert_eq!(
            d("\u{feff}1\n00:00:00,000 --> 00:00:00,300\n你\n"),
            Some(ServiceFormat::Srt)
        );
        // Crystal TTVS and TSV are left to their own readers.
        assert_eq!(d("# comment\nzhei 0.0 0.29 1 4 1 0 0 0\n"), None);
        assert_eq!(d("0.1\t0.3\tni3\n"), None);
        assert_eq!(d(""), None);
        let e = detect("\n  {\"words\": []}").expect_err("unknown JSON");
        assert_eq!((e.line, e.column), (2, 3));
    }
}
