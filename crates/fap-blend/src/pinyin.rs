//! Tone-numbered pinyin syllables: parsing into initial, final and tone, and decomposition
//! into the visemes of the paper's Table 1.
//!
//! Spelling rules undone before mapping (paper, "Visemes"): `y`/`w` are not initials
//! (`yi` = i, `you` = iou, `wu` = u, `yu` = ü, ...); after `j`/`q`/`x`, `u` is ü; `iu` = iou,
//! `ui` = uei, `un` = uen. `ü` may be written `ü`, `v` or `u:`. Tone marks (`zhōng`) are
//! accepted as well as tone numbers (`zhong1`); no tone, or `5` or `0`, is the neutral tone.
//!
//! Finals that Table 1 does not list are two visemes, a short medial (30 % of the final)
//! and the main one: ia = i+a, ian = i+ai, iang = i+a, iao = i+ao, ie = i+ei, iou = i+ou,
//! io = i+o, iong = ü+u, ua = u+a, uai = u+ai, uan = u+ai, uang = u+a, uo = u+o, uei = u+ei,
//! uen = u+ei, ueng = u+e, üe = ü+ei, üan = ü+ai; in = i, ing = i, ong = u, ün = ü, ê = e.
//! An erhua `r` (`huar`) adds a short er viseme (20 % of the final). These choices are ours
//! (paper.md) and are the ones the tests pin down.

use std::fmt;

use crate::viseme::Viseme;

/// The 21 initials, longest spellings first for matching.
pub const INITIALS: [&str; 21] = [
    "zh", "ch", "sh", "b", "p", "m", "f", "d", "t", "n", "l", "g", "k", "h", "j", "q", "x", "r",
    "z", "c", "s",
];

/// The share of a two-viseme final taken by its medial.
pub const MEDIAL_SHARE: f32 = 0.3;

/// The share of the final taken by an erhua er.
pub const ERHUA_SHARE: f32 = 0.2;

/// A tone: 1 to 4, or 5 for the neutral tone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Tone(u8);

impl Tone {
    /// The neutral tone.
    pub const NEUTRAL: Tone = Tone(5);

    /// Tone 1 to 5 (5 neutral), or `None`.
    pub const fn new(n: u8) -> Option<Tone> {
        if n >= 1 && n <= 5 {
            Some(Tone(n))
        } else {
            None
        }
    }

    /// 1 to 5.
    pub const fn number(self) -> u8 {
        self.0
    }
}

/// A parsed syllable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Syllable {
    /// The initial (`zh`, `b`, ...), if any.
    pub initial: Option<&'static str>,
    /// The final in its underlying spelling (`iou` for `you`/`-iu`, `ü` for `yu`, ...).
    pub final_: &'static str,
    /// The tone.
    pub tone: Tone,
    /// Ends in an erhua `r`.
    pub erhua: bool,
    /// The spelling as written, lower case, with `v` and `u:` as `ü` and tone marks removed
    /// (`yi`, `lü`, `huar`).
    pub spelling: String,
}

/// The spelling and the tone number: `yi1`, `lü4`, `le5`.
impl fmt::Display for Syllable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.spelling, self.tone.0)
    }
}

/// Why a syllable could not be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PinyinError {
    /// Nothing to read.
    #[error("an empty syllable")]
    Empty,
    /// A character that is not part of pinyin.
    #[error("`{0}` is not a pinyin letter or tone number")]
    BadCharacter(char),
    /// The letters after the initial are not a Mandarin final.
    #[error("`{text}` is not a Mandarin syllable: `{rest}` is not a final{after}")]
    UnknownFinal {
        /// The syllable as given.
        text: String,
        /// What was left after the initial.
        rest: String,
        /// " after INITIAL", when there is one.
        after: String,
    },
}

/// The underlying spellings of all finals, with the visemes they are made of as
/// `(viseme, share of the final)`.
#[rustfmt::skip]
const FINALS: [(&str, &[(Viseme, f32)]); 38] = {
    use Viseme::{A, Ai, Ao, E, Ei, Er, I, O, Ou, U, V};
    const M: f32 = MEDIAL_SHARE;
    const R: f32 = 1.0 - MEDIAL_SHARE;
    [
        ("a", &[(A, 1.0)]),
        ("ang", &[(A, 1.0)]),
        ("ai", &[(Ai, 1.0)]),
        ("an", &[(Ai, 1.0)]),
        ("ao", &[(Ao, 1.0)]),
        ("o", &[(O, 1.0)]),
        ("ou", &[(Ou, 1.0)]),
        ("e", &[(E, 1.0)]),
        ("ê", &[(E, 1.0)]),
        ("eng", &[(E, 1.0)]),
        ("ei", &[(Ei, 1.0)]),
        ("en", &[(Ei, 1.0)]),
        ("er", &[(Er, 1.0)]),
        ("i", &[(I, 1.0)]),
        ("u", &[(U, 1.0)]),
        ("ü", &[(V, 1.0)]),
        ("ia", &[(I, M), (A, R)]),
        ("ian", &[(I, M), (Ai, R)]),
        ("iang", &[(I, M), (A, R)]),
        ("iao", &[(I, M), (Ao, R)]),
        ("ie", &[(I, M), (Ei, R)]),
        ("iou", &[(I, M), (Ou, R)]),
        ("io", &[(I, M), (O, R)]),
        ("in", &[(I, 1.0)]),
        ("ing", &[(I, 1.0)]),
        ("iong", &[(V, M), (U, R)]),
        ("ua", &[(U, M), (A, R)]),
        ("uai", &[(U, M), (Ai, R)]),
        ("uan", &[(U, M), (Ai, R)]),
        ("uang", &[(U, M), (A, R)]),
        ("uo", &[(U, M), (O, R)]),
        ("uei", &[(U, M), (Ei, R)]),
        ("uen", &[(U, M), (Ei, R)]),
        ("ueng", &[(U, M), (E, R)]),
        ("ong", &[(U, 1.0)]),
        ("üe", &[(V, M), (Ei, R)]),
        ("üan", &[(V, M), (Ai, R)]),
        ("ün", &[(V, 1.0)]),
    ]
};

fn final_entry(spelling: &str) -> Option<(&'static str, &'static [(Viseme, f32)])> {
    FINALS
        .iter()
        .find(|(s, _)| *s == spelling)
        .map(|(s, v)| (*s, *v))
}

/// Every final, in its underlying spelling.
pub fn finals() -> impl Iterator<Item = &'static str> {
    FINALS.iter().map(|(s, _)| *s)
}

/// Splits a vowel with a tone mark into the plain vowel and its tone.
fn tone_mark(c: char) -> Option<(char, u8)> {
    #[rustfmt::skip]
    const MARKS: [(char, char, u8); 24] = [
        ('ā', 'a', 1), ('á', 'a', 2), ('ǎ', 'a', 3), ('à', 'a', 4),
        ('ē', 'e', 1), ('é', 'e', 2), ('ě', 'e', 3), ('è', 'e', 4),
        ('ī', 'i', 1), ('í', 'i', 2), ('ǐ', 'i', 3), ('ì', 'i', 4),
        ('ō', 'o', 1), ('ó', 'o', 2), ('ǒ', 'o', 3), ('ò', 'o', 4),
        ('ū', 'u', 1), ('ú', 'u', 2), ('ǔ', 'u', 3), ('ù', 'u', 4),
        ('ǖ', 'ü', 1), ('ǘ', 'ü', 2), ('ǚ', 'ü', 3), ('ǜ', 'ü', 4),
    ];
    MARKS
        .iter()
        .find(|(m, _, _)| *m == c)
        .map(|(_, v, t)| (*v, *t))
}

/// The y/w spellings of finals without an initial.
#[rustfmt::skip]
const YW: [(&str, &str); 23] = [
    ("yi", "i"), ("ya", "ia"), ("ye", "ie"), ("yao", "iao"), ("you", "iou"), ("yan", "ian"), ("yin", "in"),
    ("yang", "iang"), ("ying", "ing"), ("yong", "iong"), ("yo", "io"), ("wu", "u"), ("wa", "ua"), ("wo", "uo"),
    ("wai", "uai"), ("wei", "uei"), ("wan", "uan"), ("wen", "uen"), ("wang", "uang"), ("weng", "ueng"),
    ("yu", "ü"), ("yue", "üe"), ("yuan", "üan"),
];

/// Parses one syllable: `zhong1`, `lv4`, `lü4`, `nu:3`, `hao`, `huar2`, `zhōng`.
///
/// # Errors
/// An empty text, a character that is not pinyin, or letters that are not a syllable.
pub fn parse(text: &str) -> Result<Syllable, PinyinError> {
    let mut letters = String::new();
    let mut tone: Option<u8> = None;
    let lower = text.trim().to_lowercase();
    let mut chars = lower.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            'a'..='z' | 'ü' | 'ê' => {
                if c == 'u' && chars.peek() == Some(&':') {
                    chars.next();
                    letters.push('ü');
                } else if c == 'v' {
                    letters.push('ü');
                } else {
                    letters.push(c);
                }
            }
            '0'..='5' if chars.peek().is_none() => {
                tone = Some(if c == '0' { 5 } else { c as u8 - b'0' })
            }
            c => match tone_mark(c) {
                Some((v, t)) => {
                    letters.push(v);
                    tone = Some(t);
                }
                None => return Err(PinyinError::BadCharacter(c)),
            },
        }
    }
    if letters.is_empty() {
        return Err(PinyinError::Empty);
    }
    let tone = Tone::new(tone.unwrap_or(5)).unwrap_or(Tone::NEUTRAL);
    let (mut body, mut erhua) = (letters.as_str(), false);
    if body.len() > 2 && body.ends_with('r') && body != "er" {
        body = &body[..body.len() - 1];
        erhua = true;
    }
    let initial = INITIALS
        .iter()
        .copied()
        .find(|i| body.starts_with(i) && body.len() > i.len());
    let rest = &body[initial.map_or(0, str::len)..];
    let underlying: String = match initial {
        None => YW
            .iter()
            .find(|(spelled, _)| *spelled == rest)
            .map_or_else(|| rest.to_owned(), |(_, u)| (*u).to_owned()),
        Some("j" | "q" | "x") => {
            let r = rest.replacen('u', "ü", usize::from(rest.starts_with('u')));
            match r.as_str() {
                "iu" => "iou".to_owned(),
                "ün" => "ün".to_owned(),
                _ => r,
            }
        }
        Some(_) => match rest {
            "iu" => "iou".to_owned(),
            "ui" => "uei".to_owned(),
            "un" => "uen".to_owned(),
            other => other.to_owned(),
        },
    };
    match final_entry(&underlying) {
        // w and y are spellings, never initials: a leftover w/y means a bad syllable.
        Some((final_, _))
            if !(initial.is_none() && (rest.starts_with('w') || rest.starts_with('y')))
                || YW.iter().any(|(s, _)| *s == rest) =>
        {
            Ok(Syllable {
                initial,
                final_,
                tone,
                erhua,
                spelling: letters.clone(),
            })
        }
        _ => Err(PinyinError::UnknownFinal {
            text: text.trim().to_owned(),
            rest: rest.to_owned(),
            after: initial.map_or_else(String::new, |i| format!(" after {i}")),
        }),
    }
}

/// The viseme of an initial.
pub fn initial_viseme(initial: &str) -> Option<Viseme> {
    Viseme::ALL
        .into_iter()
        .filter(|v| v.is_initial())
        .find(|v| v.members().contains(&initial))
}

/// A syllable as visemes: the initial's (if any) and the final's parts with their shares
/// of the final's duration (summing to 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Decomposition {
    /// The initial's viseme.
    pub initial: Option<Viseme>,
    /// The final's visemes and their shares of its duration.
    pub final_parts: Vec<(Viseme, f32)>,
}

/// Decomposes a syllable into visemes.
pub fn decompose(s: &Syllable) -> Decomposition {
    let parts = final_entry(s.final_).map_or(&[][..], |(_, p)| p);
    let mut final_parts: Vec<(Viseme, f32)> = parts.to_vec();
    if s.erhua && s.final_ != "er" {
        for p in &mut final_parts {
            p.1 *= 1.0 - ERHUA_SHARE;
        }
        final_parts.push((Viseme::Er, ERHUA_SHARE));
    }
    Decomposition {
        initial: s.initial.and_then(initial_viseme),
        final_parts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Viseme::*;

    fn visemes(text: &str) -> Vec<Viseme> {
        let d = decompose(&parse(text).unwrap_or_else(|e| panic!("{text}: {e}")));
        d.initial
            .into_iter()
            .chain(d.final_parts.iter().map(|p| p.0))
            .collect()
    }

    #[test]
    fn every_initial() {
        let expect = [
            ("ba1", B),
            ("pa2", B),
            ("ma3", B),
            ("fa4", F),
            ("da1", D),
            ("ta1", D),
            ("na2", D),
            ("la1", L),
            ("ga1", G),
            ("ka3", G),
            ("ha1", G),
            ("ji1", J),
            ("qi1", J),
            ("xi1", J),
            ("zha1", Zh),
            ("cha2", Zh),
            ("sha1", Zh),
            ("ri4", Zh),
            ("za2", Z),
            ("ca1", Z),
            ("sa1", Z),
        ];
        assert_eq!(expect.len(), 21);
        for (text, v) in expect {
            assert_eq!(visemes(text)[0], v, "{text}");
        }
    }

    #[test]
    fn every_final() {
        // (spelled syllable, expected visemes)
        let cases: [(&str, &[Viseme]); 38] = [
            ("a", &[A]),
            ("bang", &[B, A]),
            ("ai", &[Ai]),
            ("ban", &[B, Ai]),
            ("ao", &[Ao]),
            ("bo", &[B, O]),
            ("ou", &[Ou]),
            ("e", &[E]),
            ("ê", &[E]),
            ("beng", &[B, E]),
            ("bei", &[B, Ei]),
            ("ben", &[B, Ei]),
            ("er", &[Er]),
            ("bi", &[B, I]),
            ("bu", &[B, U]),
            ("lü", &[L, V]),
            ("jia", &[J, I, A]),
            ("bian", &[B, I, Ai]),
            ("jiang", &[J, I, A]),
            ("biao", &[B, I, Ao]),
            ("bie", &[B, I, Ei]),
            ("jiu", &[J, I, Ou]),
            ("yo", &[I, O]),
            ("bin", &[B, I]),
            ("bing", &[B, I]),
            ("jiong", &[J, V, U]),
            ("gua", &[G, U, A]),
            ("guai", &[G, U, Ai]),
            ("guan", &[G, U, Ai]),
            ("guang", &[G, U, A]),
            ("guo", &[G, U, O]),
            ("gui", &[G, U, Ei]),
            ("gun", &[G, U, Ei]),
            ("weng", &[U, E]),
            ("gong", &[G, U]),
            ("jue", &[J, V, Ei]),
            ("xuan", &[J, V, Ai]),
            ("jun", &[J, V]),
        ];
        for (text, expected) in cases {
            assert_eq!(visemes(text), expected, "{text}");
        }
        assert_eq!(finals().count(), 38);
    }

    #[test]
    fn y_and_w_spellings_and_the_u_umlaut() {
        for (spelled, underlying) in YW {
            assert_eq!(
                parse(spelled).map(|s| s.final_),
                Ok(underlying),
                "{spelled}"
            );
        }
        for spelled in ["lv4", "lü4", "lu:4", "LÜ4"] {
            assert_eq!(parse(spelled).map(|s| s.final_), Ok("ü"), "{spelled}");
        }
        assert_eq!(parse("ju2").map(|s| s.final_), Ok("ü"));
        assert_eq!(parse("lu2").map(|s| s.final_), Ok("u"), "u stays u after l");
        assert_eq!(
            parse("zhi1").map(|s| visemes_of(&s)),
            Ok(vec![Zh, I]),
            "the apical -i is the i viseme"
        );
        assert_eq!(parse("si4").map(|s| visemes_of(&s)), Ok(vec![Z, I]));
    }

    fn visemes_of(s: &Syllable) -> Vec<Viseme> {
        let d = decompose(s);
        d.initial
            .into_iter()
            .chain(d.final_parts.iter().map(|p| p.0))
            .collect()
    }

    #[test]
    fn tones_numbers_and_marks() {
        assert_eq!(parse("zhong1").map(|s| s.tone.number()), Ok(1));
        assert_eq!(
            parse("zhōng").map(|s| (s.tone.number(), s.final_)),
            Ok((1, "ong"))
        );
        assert_eq!(parse("le").map(|s| s.tone), Ok(Tone::NEUTRAL));
        assert_eq!(parse("le5").map(|s| s.tone), Ok(Tone::NEUTRAL));
        assert_eq!(parse("hǎo").map(|s| s.to_string()), Ok("hao3".to_owned()));
        assert_eq!(parse("er4").map(|s| s.to_string()), Ok("er4".to_owned()));
        assert_eq!(
            parse("yi1").map(|s| s.to_string()),
            Ok("yi1".to_owned()),
            "the spelling, not the underlying final"
        );
        assert_eq!(parse("lv4").map(|s| s.to_string()), Ok("lü4".to_owned()));
    }

    #[test]
    fn medial_shares_and_erhua() {
        let d = decompose(&parse("jia1").expect("valid"));
        assert_eq!(d.final_parts, vec![(I, 0.3), (A, 0.7)]);
        let r = decompose(&parse("huar1").expect("valid"));
        assert_eq!(r.initial, Some(G));
        assert_eq!(
            r.final_parts.iter().map(|p| p.0).collect::<Vec<_>>(),
            [U, A, Er]
        );
        let total: f32 = r.final_parts.iter().map(|p| p.1).sum();
        assert!((total - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_syllables_are_errors() {
        assert_eq!(parse(""), Err(PinyinError::Empty));
        assert_eq!(parse("ba9"), Err(PinyinError::BadCharacter('9')));
        assert_eq!(parse("b1a"), Err(PinyinError::BadCharacter('1')));
        for bad in ["bx", "zhq", "w", "yx", "wuu", "ng2"] {
            assert!(
                matches!(parse(bad), Err(PinyinError::UnknownFinal { .. })),
                "{bad}: {:?}",
                parse(bad)
            );
        }
        let e = parse("zhq1").expect_err("bad");
        assert_eq!(
            e.to_string(),
            "`zhq1` is not a Mandarin syllable: `q` is not a final after zh"
        );
    }
}
