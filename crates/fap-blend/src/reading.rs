//! Reading Chinese text aloud, as far as the mouth is concerned: hanzi to tone-numbered
//! pinyin (whole words first, from the project's lexicon; single characters from the
//! `pinyin` crate's pinyin-data), numbers as Chinese numerals, punctuation as pauses.

use std::collections::HashMap;
use std::sync::OnceLock;

use pinyin::ToPinyin;

use crate::error::TextError;
use crate::pinyin::{self as py, Syllable};

/// The lexicon shipped with the crate (`data/lexicon.txt`).
pub const BUILTIN_LEXICON: &str = include_str!("../data/lexicon.txt");

/// Longest lexicon entry, in characters.
pub const MAX_WORD_CHARS: usize = 6;

/// Words and their readings, one syllable per character.
#[derive(Clone, Debug, Default)]
pub struct Lexicon {
    entries: HashMap<String, Vec<Syllable>>,
    longest: usize,
}

impl Lexicon {
    /// The built-in lexicon, parsed once.
    pub fn builtin() -> &'static Lexicon {
        static LEX: OnceLock<Lexicon> = OnceLock::new();
        LEX.get_or_init(|| {
            // The built-in file is tested to parse; an error here would be a build defect,
            // and an empty lexicon (first readings only) is the safe fallback.
            Lexicon::parse(BUILTIN_LEXICON).unwrap_or_default()
        })
    }

    /// Parses a lexicon (the format of `data/lexicon.txt`).
    ///
    /// # Errors
    /// A line whose syllable count differs from its character count, a word longer than
    /// [`MAX_WORD_CHARS`], or a syllable that is not pinyin.
    pub fn parse(text: &str) -> Result<Lexicon, TextError> {
        let mut lex = Lexicon::default();
        for (n, line) in text.lines().enumerate() {
            let pos = |col: usize, off: usize| {
                fap_format::Pos::new(n as u32 + 1, col as u32 + 1, off as u64)
            };
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            let mut fields = t.split_whitespace();
            let word = fields.next().unwrap_or_default();
            let chars = word.chars().count();
            if chars > MAX_WORD_CHARS {
                return Err(TextError::new(
                    pos(0, 0),
                    format!("`{word}` is longer than {MAX_WORD_CHARS} characters"),
                ));
            }
            let mut readings = Vec::new();
            for f in fields {
                let col = line.find(f).unwrap_or(0);
                let s = py::parse(f).map_err(|e| {
                    TextError::new(pos(line[..col].chars().count(), col), e.to_string())
                })?;
                readings.push(s);
            }
            if readings.len() != chars {
                return Err(TextError::new(
                    pos(0, 0),
                    format!(
                        "`{word}` has {chars} characters but {} syllables",
                        readings.len()
                    ),
                ));
            }
            lex.longest = lex.longest.max(chars);
            lex.entries.insert(word.to_owned(), readings);
        }
        Ok(lex)
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether it has no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The entries, in no particular order.
    pub fn entries(&self) -> impl Iterator<Item = (&str, &[Syllable])> {
        self.entries.iter().map(|(w, r)| (w.as_str(), r.as_slice()))
    }

    /// Reads a run of hanzi: one reading per character, `None` for a character with no
    /// known reading. Longest lexicon match first, then the character's first reading.
    pub fn read(&self, run: &[char]) -> Vec<Option<Syllable>> {
        let mut out = Vec::with_capacity(run.len());
        let mut i = 0;
        let mut key = String::new();
        while i < run.len() {
            let mut matched = None;
            for len in (1..=self.longest.min(run.len() - i)).rev() {
                key.clear();
                key.extend(&run[i..i + len]);
                if let Some(r) = self.entries.get(&key) {
                    matched = Some(r);
                    break;
                }
            }
            match matched {
                Some(r) => {
                    out.extend(r.iter().cloned().map(Some));
                    i += r.len();
                }
                None => {
                    out.push(char_reading(run[i]));
                    i += 1;
                }
            }
        }
        out
    }
}

/// The first (most common) reading of one character, from pinyin-data.
pub fn char_reading(c: char) -> Option<Syllable> {
    let p = c.to_pinyin()?;
    py::parse(p.with_tone_num_end()).ok()
}

/// Every reading pinyin-data lists for a character (its heteronyms), tone-numbered.
pub fn char_readings(c: char) -> Vec<String> {
    use pinyin::ToPinyinMulti;
    c.to_pinyin_multi()
        .map(|m| {
            m.into_iter()
                .map(|p| {
                    let s = p.with_tone_num_end();
                    if s.ends_with(|c: char| c.is_ascii_digit()) {
                        s.to_owned()
                    } else {
                        format!("{s}5")
                    }
                })
                .collect()
        })
        .unwrap_or_default()
}

/// Whether `c` is a Chinese character with a reading.
pub fn is_hanzi(c: char) -> bool {
    c == '〇' || c.to_pinyin().is_some()
}

/// An ASCII or full-width digit's value.
pub fn digit_value(c: char) -> Option<u32> {
    match c {
        '0'..='9' => Some(c as u32 - '0' as u32),
        '０'..='９' => Some(c as u32 - '０' as u32),
        _ => None,
    }
}

const DIGITS: [char; 10] = ['零', '一', '二', '三', '四', '五', '六', '七', '八', '九'];

/// A digit string read digit by digit (`28` -> 二八).
pub fn digits_as_hanzi(digits: &[u32]) -> String {
    digits.iter().map(|&d| DIGITS[(d % 10) as usize]).collect()
}

/// Digits read as a cardinal number (`28` -> 二十八, `1005` -> 一千零五). Runs of more
/// than 12 digits, or with a leading zero, are read digit by digit.
pub fn cardinal_as_hanzi(digits: &[u32]) -> String {
    if digits.is_empty() || digits.len() > 12 || (digits.len() > 1 && digits[0] == 0) {
        return digits_as_hanzi(digits);
    }
    let value = digits.iter().fold(0u64, |n, &d| n * 10 + u64::from(d));
    if value == 0 {
        return "零".to_owned();
    }
    // Groups of four digits, most significant first, with their unit.
    let groups = [
        (value / 100_000_000, "亿"),
        (value / 10_000 % 10_000, "万"),
        (value % 10_000, ""),
    ];
    let mut out = String::new();
    let mut zero_pending = false;
    for (g, unit) in groups {
        if g == 0 {
            if !out.is_empty() {
                zero_pending = true;
            }
            continue;
        }
        if !out.is_empty() && (g < 1000 || zero_pending) {
            out.push('零');
        }
        zero_pending = false;
        out.push_str(&group_as_hanzi(g, out.is_empty()));
        out.push_str(unit);
    }
    out
}

/// 1..=9999 as hanzi; `leading` allows 十五 for 15 (instead of 一十五).
fn group_as_hanzi(g: u64, leading: bool) -> String {
    let parts = [(g / 1000, '千'), (g / 100 % 10, '百'), (g / 10 % 10, '十')];
    let mut out = String::new();
    let mut zero = false;
    for (d, unit) in parts {
        if d == 0 {
            if !out.is_empty() {
                zero = true;
            }
            continue;
        }
        if zero {
            out.push('零');
            zero = false;
        }
        if !(unit == '十' && d == 1 && leading && out.is_empty()) {
            out.push(DIGITS[d as usize]);
        }
        out.push(unit);
    }
    let ones = g % 10;
    if ones != 0 {
        if zero {
            out.push('零');
        }
        out.push(DIGITS[ones as usize]);
    }
    out
}

/// How long a punctuation mark pauses, in seconds; `None` for marks that do not pause
/// (quotes, brackets, dashes between words) and for characters that are not punctuation.
///
/// | marks | pause |
/// |---|---|
/// | `，` `,` `、` | 0.20 s |
/// | `；` `;` `：` `:` | 0.30 s |
/// | `。` `.` `！` `!` `？` `?` | 0.45 s |
/// | `…` (each) `—`  | 0.25 s |
pub fn punctuation_pause(c: char) -> Option<f64> {
    match c {
        '，' | ',' | '、' | '﹐' | '､' => Some(0.20),
        '；' | ';' | '：' | ':' | '﹔' | '﹕' => Some(0.30),
        '。' | '.' | '！' | '!' | '？' | '?' | '｡' | '．' => Some(0.45),
        '…' | '—' | '⋯' => Some(0.25),
        _ => None,
    }
}

/// Invisible format characters (zero-width spaces and joiners, the word joiner, a soft
/// hyphen, a byte-order mark inside the text): read as nothing, like white space.
pub fn is_invisible(c: char) -> bool {
    matches!(
        c,
        '\u{feff}' | '\u{200b}'..='\u{200d}' | '\u{2060}' | '\u{00ad}'
    )
}

/// Marks that are read as nothing at all: quotes, brackets, and similar.
pub fn is_silent_mark(c: char) -> bool {
    matches!(
        c,
        '"' | '\''
            | '“'
            | '”'
            | '‘'
            | '’'
            | '「'
            | '」'
            | '『'
            | '』'
            | '（'
            | '）'
            | '('
            | ')'
            | '《'
            | '》'
            | '〈'
            | '〉'
            | '【'
            | '】'
            | '['
            | ']'
            | '·'
            | '-'
            | '~'
            | '～'
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> String {
        let chars: Vec<char> = s.chars().collect();
        Lexicon::builtin()
            .read(&chars)
            .into_iter()
            .map(|r| r.map_or_else(|| "?".to_owned(), |s| s.to_string()))
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn the_polyphone_probes_read_right() {
        // S1 and S3 of dependencies.md, clause by clause.
        assert_eq!(
            read("好久没有见到的老朋友又碰上了"),
            "hao3 jiu3 mei2 you3 jian4 dao4 de5 lao3 peng2 you5 you4 peng4 shang4 le5"
        );
        assert_eq!(read("真是太高兴了"), "zhen1 shi4 tai4 gao1 xing4 le5");
        assert_eq!(read("他长大了"), "ta1 zhang3 da4 le5");
        assert_eq!(read("头发很长"), "tou2 fa4 hen3 chang2");
        assert_eq!(read("银行在前面"), "yin2 hang2 zai4 qian2 mian4");
        assert_eq!(read("我们行走"), "wo3 men5 xing2 zou3");
        assert_eq!(read("这很重要"), "zhe4 hen3 zhong4 yao4");
        assert_eq!(read("重新开始"), "chong2 xin1 kai1 shi3");
        assert_eq!(read("我了解了"), "wo3 liao3 jie3 le5");
        assert_eq!(read("天哪"), "tian1 na5");
        assert_eq!(read("差点没跳出来"), "cha4 dian3 mei2 tiao4 chu1 lai5");
        assert_eq!(read("一股厌恶之情"), "yi1 gu3 yan4 wu4 zhi1 qing2");
    }

    #[test]
    fn every_lexicon_reading_is_a_reading_of_its_character() {
        let lex = Lexicon::parse(BUILTIN_LEXICON).expect("the built-in lexicon parses");
        assert!(lex.len() > 100);
        for (word, readings) in lex.entries() {
            for (c, r) in word.chars().zip(readings) {
                let known = char_readings(c);
                let r = r.to_string();
                // pinyin-data writes ü as v in tone-number style; a neutral tone is valid
                // for any character (it is a reduction, not a different reading).
                let plain = r.trim_end_matches(|c: char| c.is_ascii_digit()).to_owned();
                assert!(
                    known.iter().any(|k| *k == r
                        || (r.ends_with('5')
                            && k.trim_end_matches(|c: char| c.is_ascii_digit()) == plain)),
                    "{word}: {r} is not among the readings of {c}: {known:?}"
                );
            }
        }
    }

    #[test]
    fn lexicon_errors_have_positions() {
        let e = Lexicon::parse("# c\n高兴 gao1\n").expect_err("count");
        assert_eq!(e.pos.line, 2);
        let e = Lexicon::parse("高兴 gao1 xqng4\n").expect_err("pinyin");
        assert_eq!((e.pos.line, e.pos.column), (1, 9));
    }

    #[test]
    fn numbers() {
        let d = |s: &str| -> Vec<u32> { s.chars().filter_map(digit_value).collect() };
        assert_eq!(digits_as_hanzi(&d("28")), "二八");
        assert_eq!(cardinal_as_hanzi(&d("28")), "二十八");
        assert_eq!(cardinal_as_hanzi(&d("15")), "十五");
        assert_eq!(cardinal_as_hanzi(&d("115")), "一百一十五");
        assert_eq!(cardinal_as_hanzi(&d("1005")), "一千零五");
        assert_eq!(cardinal_as_hanzi(&d("1050")), "一千零五十");
        assert_eq!(cardinal_as_hanzi(&d("20008")), "二万零八");
        assert_eq!(cardinal_as_hanzi(&d("100000")), "十万");
        assert_eq!(cardinal_as_hanzi(&d("120000")), "十二万");
        assert_eq!(cardinal_as_hanzi(&d("300000001")), "三亿零一");
        assert_eq!(cardinal_as_hanzi(&d("0")), "零");
        assert_eq!(cardinal_as_hanzi(&d("007")), "零零七");
        assert_eq!(cardinal_as_hanzi(&d("１２")), "十二");
        assert_eq!(read(&cardinal_as_hanzi(&d("28"))), "er4 shi2 ba1");
    }

    #[test]
    fn punctuation_classes() {
        assert_eq!(punctuation_pause('，'), Some(0.2));
        assert_eq!(punctuation_pause('!'), Some(0.45));
        assert_eq!(punctuation_pause('“'), None);
        assert!(is_silent_mark('“'));
        assert!(is_invisible('\u{feff}') && is_invisible('\u{200b}') && !is_invisible(' '));
        assert!(is_hanzi('好') && !is_hanzi('a') && !is_hanzi('。'));
    }
}
