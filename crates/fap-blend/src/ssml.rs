//! The text front end: plain text or SSML with the paper's `<expression>` extension, read
//! into a [`Script`] of syllables, pauses and marks, each with the expression and speaking
//! rate in force.
//!
//! Elements read: `speak`, `p`, `s`, `break` (`time`, `strength`), `prosody` (`rate`),
//! `phoneme` (`ph` in tone-numbered pinyin replaces the content), `say-as`
//! (`interpret-as` = `digits`, `cardinal`, `number`, `telephone`, `characters`), `mark`,
//! `sub` (`alias` replaces the content), `expression` (`type` or the paper's literal
//! `<expression="joy">`, optional `intensity` 0..1), and `voice`, `emphasis`, `lang`,
//! `audio` (their content is read; they change nothing visible). Any other element is
//! read through with a warning. Malformed markup is an error with its line and column.

use fap_format::Pos;
use fap_format::tables::expressions::ExpressionId;

use crate::error::{TextError, TextWarning};
use crate::markup::{BARE_VALUE, Token, Tokenizer};
use crate::pinyin::{self as py, Syllable};
use crate::reading::{self, Lexicon};

/// Longest input accepted, in bytes.
pub const MAX_TEXT_BYTES: usize = 4 << 20;
/// Deepest element nesting accepted.
pub const MAX_DEPTH: usize = 64;
/// Longest `<break>` accepted, seconds.
pub const MAX_BREAK_S: f64 = 60.0;
/// Pause after a `<s>` sentence, seconds (unless one is already there).
pub const SENTENCE_PAUSE_S: f64 = 0.45;
/// Pause after a `<p>` paragraph, seconds.
pub const PARAGRAPH_PAUSE_S: f64 = 0.6;
/// Pause per Latin letter that is not read (see [`Unit::Pause`]), seconds.
pub const LATIN_LETTER_PAUSE_S: f64 = 0.08;
/// Longest pause one Latin word becomes, seconds.
pub const LATIN_WORD_PAUSE_MAX_S: f64 = 0.8;

/// The expression and speaking rate in force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// The expression (neutral by default).
    pub expression: ExpressionId,
    /// Intensity 0..1 (default 1).
    pub intensity: f64,
    /// Speaking rate multiplier (1 = the duration model's normal rate; 2 = twice as fast).
    pub rate: f64,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            expression: ExpressionId::Neutral,
            intensity: 1.0,
            rate: 1.0,
        }
    }
}

/// Why a pause is there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PauseKind {
    /// A punctuation mark.
    Punctuation,
    /// A `<break>`.
    Break,
    /// The end of `<s>` or `<p>`.
    Boundary,
    /// Latin letters, which are not read: the mouth rests for their length.
    Unread,
}

/// One unit of a script.
#[derive(Clone, Debug, PartialEq)]
pub enum Unit {
    /// A syllable to say.
    Syllable {
        /// The syllable.
        syllable: Syllable,
        /// The character (or pinyin) it was read from, as written.
        text: String,
        /// Where.
        pos: Pos,
        /// Expression and rate.
        style: Style,
    },
    /// A pause of a given length.
    Pause {
        /// Length, seconds (before the rate is applied).
        seconds: f64,
        /// Why.
        kind: PauseKind,
        /// Where.
        pos: Pos,
        /// Expression and rate.
        style: Style,
    },
    /// An SSML `<mark name>`.
    Mark {
        /// Its name.
        name: String,
        /// Where.
        pos: Pos,
    },
}

impl Unit {
    /// Where the unit comes from.
    pub fn pos(&self) -> Pos {
        match self {
            Unit::Syllable { pos, .. } | Unit::Pause { pos, .. } | Unit::Mark { pos, .. } => *pos,
        }
    }
}

/// How to read text.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct TextOptions {
    /// Text is tone-numbered pinyin (`ni3 hao3`), not hanzi.
    pub pinyin: bool,
}

impl TextOptions {
    /// Options for tone-numbered pinyin text (`true`) or hanzi (`false`).
    pub fn pinyin(pinyin: bool) -> TextOptions {
        TextOptions { pinyin }
    }
}

/// A read text: its units and what was read with a fallback.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Script {
    /// Syllables, pauses and marks in order.
    pub units: Vec<Unit>,
    /// Fallbacks taken (Latin letters, unknown characters, unknown elements).
    pub warnings: Vec<TextWarning>,
}

impl Script {
    /// The style of each syllable, in order.
    pub fn syllable_styles(&self) -> impl Iterator<Item = Style> + '_ {
        self.units.iter().filter_map(|u| match u {
            Unit::Syllable { style, .. } => Some(*style),
            _ => None,
        })
    }

    /// The syllables only.
    pub fn syllables(&self) -> impl Iterator<Item = &Syllable> {
        self.units.iter().filter_map(|u| match u {
            Unit::Syllable { syllable, .. } => Some(syllable),
            _ => None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SayAs {
    Auto,
    Digits,
    Cardinal,
}

/// Reads plain text or SSML.
///
/// # Errors
/// Malformed markup, an unknown expression, a bad attribute value, bad pinyin, or input over
/// the limits; the error names the line and column.
pub fn parse(text: &str, opts: TextOptions) -> Result<Script, TextError> {
    parse_with(text, opts, Lexicon::builtin())
}

/// [`parse`] with a given lexicon.
///
/// # Errors
/// As [`parse`].
pub fn parse_with(text: &str, opts: TextOptions, lexicon: &Lexicon) -> Result<Script, TextError> {
    let mut reader = FragmentReader::with_lexicon(opts, lexicon);
    let script = reader.read(text)?;
    reader.finish()?;
    Ok(script)
}

/// An element left open at the end of a fragment.
#[derive(Clone, Debug)]
struct Open {
    name: String,
    pos: Pos,
    style: Style,
    say_as: SayAs,
    /// Content replaced (phoneme, sub): text inside is not read.
    replaced: bool,
}

/// Reads a text in fragments as it arrives (a dialog system's sentences, one at a time).
///
/// Each [`FragmentReader::read`] returns the units of one fragment. Elements may stay open
/// from one fragment to the next (`<expression type="joy">` in one, its text in the
/// following ones, `</expression>` in a later one), positions count lines and bytes from
/// the start of the first fragment, and a punctuation pause that starts a fragment merges
/// with one that ended the previous fragment, as it would in the whole text. So the
/// fragments' units, concatenated, are the units of [`parse`] on the fragments
/// concatenated (when each fragment ends at a line end).
#[derive(Clone, Debug)]
pub struct FragmentReader<'l> {
    opts: TextOptions,
    lexicon: &'l Lexicon,
    stack: Vec<Open>,
    /// Lines and bytes read before the next fragment.
    lines: u32,
    offset: u64,
    /// The mergeable pause that ended the last fragment: seconds, style.
    trailing_pause: Option<(f64, Style)>,
}

impl FragmentReader<'static> {
    /// A reader with the built-in lexicon.
    pub fn new(opts: TextOptions) -> FragmentReader<'static> {
        FragmentReader::with_lexicon(opts, Lexicon::builtin())
    }
}

impl<'l> FragmentReader<'l> {
    /// A reader with a given lexicon.
    pub fn with_lexicon(opts: TextOptions, lexicon: &'l Lexicon) -> FragmentReader<'l> {
        FragmentReader {
            opts,
            lexicon,
            stack: Vec::new(),
            lines: 0,
            offset: 0,
            trailing_pause: None,
        }
    }

    /// The style in force after what was read (inside the elements still open).
    pub fn style(&self) -> Style {
        self.stack.last().map_or(Style::default(), |o| o.style)
    }

    /// The elements still open, outermost first.
    pub fn open_elements(&self) -> impl Iterator<Item = &str> {
        self.stack.iter().map(|o| o.name.as_str())
    }

    /// Reads one fragment. On an error the reader is left as it was before the fragment,
    /// except that its lines are counted, so that later positions stay right.
    ///
    /// # Errors
    /// As [`parse`], with positions from the start of the first fragment.
    pub fn read(&mut self, fragment: &str) -> Result<Script, TextError> {
        let (line_base, offset_base) = (self.lines, self.offset);
        let shift = |p: Pos| {
            Pos::new(
                p.line.saturating_add(line_base),
                p.column,
                p.offset + offset_base,
            )
        };
        let saved = self.stack.clone();
        let result = self.read_inner(fragment, &shift);
        let lines = u32::try_from(fragment.matches('\n').count()).unwrap_or(u32::MAX);
        self.lines = self.lines.saturating_add(lines);
        self.offset += fragment.len() as u64;
        match result {
            Ok(mut script) => {
                for u in &mut script.units {
                    let (Unit::Syllable { pos, .. }
                    | Unit::Pause { pos, .. }
                    | Unit::Mark { pos, .. }) = u;
                    *pos = shift(*pos);
                }
                for w in &mut script.warnings {
                    w.pos = shift(w.pos);
                }
                match script.units.last() {
                    Some(Unit::Pause {
                        seconds,
                        kind: PauseKind::Punctuation | PauseKind::Boundary,
                        style,
                        ..
                    }) => self.trailing_pause = Some((*seconds, *style)),
                    Some(_) => self.trailing_pause = None,
                    None => {}
                }
                Ok(script)
            }
            Err(e) => {
                self.stack = saved;
                Err(TextError::new(shift(e.pos), e.message))
            }
        }
    }

    /// Ends the text.
    ///
    /// # Errors
    /// An element is still open (the error is at its start tag).
    pub fn finish(&self) -> Result<(), TextError> {
        match self.stack.last() {
            Some(open) => Err(TextError::new(
                open.pos,
                format!("`<{}>` is never closed", open.name),
            )),
            None => Ok(()),
        }
    }

    fn read_inner(
        &mut self,
        fragment: &str,
        shift: &dyn Fn(Pos) -> Pos,
    ) -> Result<Script, TextError> {
        if fragment.len() > MAX_TEXT_BYTES {
            return Err(TextError::new(
                Pos::new(1, 1, 0),
                format!(
                    "the text is {} bytes; at most {MAX_TEXT_BYTES} are read",
                    fragment.len()
                ),
            ));
        }
        let fragment = if self.offset == 0 {
            fragment.strip_prefix('\u{feff}').unwrap_or(fragment)
        } else {
            fragment
        };
        if let Some((pos, c)) = fap_format::pos::find_binary(fragment) {
            return Err(TextError::new(pos, fap_format::pos::binary_message(c)));
        }
        let mut b = Builder {
            script: Script::default(),
            opts: self.opts,
            lexicon: self.lexicon,
        };
        if let Some((seconds, style)) = self.trailing_pause {
            // Stands for the pause that ended the previous fragment, so that one starting
            // this fragment merges with it; removed below.
            b.script.units.push(Unit::Pause {
                seconds,
                kind: PauseKind::Punctuation,
                pos: Pos::default(),
                style,
            });
        }
        let stack = &mut self.stack;
        let top = |stack: &[Open]| {
            stack
                .last()
                .map_or((Style::default(), SayAs::Auto, false), |o| {
                    (o.style, o.say_as, o.replaced)
                })
        };
        for token in Tokenizer::new(fragment) {
            let token = token?;
            match token {
                Token::Text { text, pos } => {
                    let (style, say_as, replaced) = top(stack);
                    if replaced {
                        continue;
                    }
                    b.text(&text, pos, style, say_as)?;
                }
                Token::End { name, pos } => match stack.pop() {
                    Some(open) if open.name == name => {
                        let (style, _, _) = top(stack);
                        match name {
                            "s" => b.pause(SENTENCE_PAUSE_S, PauseKind::Boundary, pos, style, true),
                            "p" => {
                                b.pause(PARAGRAPH_PAUSE_S, PauseKind::Boundary, pos, style, true)
                            }
                            _ => {}
                        }
                    }
                    Some(open) => {
                        return Err(TextError::new(
                            pos,
                            format!(
                                "expected `</{}>` (opened at {}), found `</{name}>`",
                                open.name, open.pos
                            ),
                        ));
                    }
                    None => {
                        return Err(TextError::new(
                            pos,
                            format!("`</{name}>` closes an element that was never opened"),
                        ));
                    }
                },
                Token::Start {
                    name,
                    attrs,
                    empty,
                    pos,
                } => {
                    let (mut style, mut say_as, replaced) = top(stack);
                    let attr = |key: &str| attrs.iter().find(|(k, _)| *k == key).map(|(_, v)| v);
                    if stack.len() >= MAX_DEPTH {
                        return Err(TextError::new(
                            pos,
                            format!("elements nest deeper than {MAX_DEPTH} levels"),
                        ));
                    }
                    if attrs.first().is_some_and(|(k, _)| *k == BARE_VALUE) && name != "expression"
                    {
                        return Err(TextError::new(
                            pos,
                            format!("`<{name}=...>` is only accepted for `<expression=\"joy\">`"),
                        ));
                    }
                    let mut now_replaced = replaced;
                    match name {
                        "speak" | "p" | "s" | "voice" | "emphasis" | "lang" | "audio" => {}
                        "expression" => {
                            let kind = attr("type").or_else(|| attr(BARE_VALUE)).ok_or_else(|| {
                                TextError::new(
                                    pos,
                                    "`<expression>` needs a type: `<expression type=\"joy\">`",
                                )
                            })?;
                            let id = ExpressionId::from_name(kind).ok_or_else(|| {
                                TextError::new(
                                    pos,
                                    format!(
                                        "unknown expression `{kind}`; expected neutral, joy, sadness (sad), anger, fear, disgust or surprise"
                                    ),
                                )
                            })?;
                            style.expression = id;
                            style.intensity = match attr("intensity") {
                                None => 1.0,
                                Some(v) => match v.trim().parse::<f64>() {
                                    Ok(x) if (0.0..=1.0).contains(&x) => x,
                                    _ => {
                                        return Err(TextError::new(
                                            pos,
                                            format!(
                                                "intensity `{v}` is not a number from 0 to 1"
                                            ),
                                        ));
                                    }
                                },
                            };
                        }
                        "break" => {
                            let seconds = match (attr("time"), attr("strength")) {
                                (Some(t), _) => parse_time(t).ok_or_else(|| {
                                    TextError::new(
                                        pos,
                                        format!(
                                            "break time `{t}` is not a duration such as `300ms` or `1.5s` (at most {MAX_BREAK_S} s)"
                                        ),
                                    )
                                })?,
                                (None, Some(s)) => strength(s).ok_or_else(|| {
                                    TextError::new(
                                        pos,
                                        format!(
                                            "break strength `{s}` is not none, x-weak, weak, medium, strong or x-strong"
                                        ),
                                    )
                                })?,
                                (None, None) => 0.35,
                            };
                            if !replaced {
                                b.pause(seconds, PauseKind::Break, pos, style, false);
                            }
                        }
                        "prosody" => {
                            if let Some(r) = attr("rate") {
                                let k = parse_rate(r).ok_or_else(|| {
                                    TextError::new(
                                        pos,
                                        format!(
                                            "prosody rate `{r}` is not x-slow, slow, medium, fast, x-fast, a percentage (20%..500%) or a factor (0.2..5)"
                                        ),
                                    )
                                })?;
                                style.rate *= k;
                            }
                        }
                        "phoneme" => {
                            let ph = attr("ph").filter(|p| !p.trim().is_empty()).ok_or_else(|| {
                                TextError::new(
                                    pos,
                                    "`<phoneme>` needs `ph=\"ni3 hao3\"` (the reading that replaces its text; an empty one would say nothing)",
                                )
                            })?;
                            if let Some(a) = attr("alphabet")
                                && !matches!(a.as_str(), "x-pinyin" | "pinyin")
                            {
                                return Err(TextError::new(
                                    pos,
                                    format!(
                                        "phoneme alphabet `{a}` is not read; use alphabet=\"x-pinyin\""
                                    ),
                                ));
                            }
                            if !replaced {
                                b.pinyin_text(ph, pos, style, true)?;
                            }
                            now_replaced = true;
                        }
                        "sub" => {
                            let alias = attr("alias").ok_or_else(|| {
                                TextError::new(pos, "`<sub>` needs an `alias`")
                            })?;
                            if !replaced {
                                b.text(alias, pos, style, say_as)?;
                            }
                            now_replaced = true;
                        }
                        "say-as" => {
                            let how = attr("interpret-as").map_or("", String::as_str);
                            say_as = match how {
                                "digits" | "telephone" | "characters" | "spell-out" => SayAs::Digits,
                                "cardinal" | "number" => SayAs::Cardinal,
                                other => {
                                    b.warn(
                                        pos,
                                        "say-as",
                                        format!("say-as `{other}` is not interpreted; the text is read as written"),
                                    );
                                    SayAs::Auto
                                }
                            };
                        }
                        "mark" => {
                            let mark = attr("name").ok_or_else(|| {
                                TextError::new(pos, "`<mark>` needs a `name`")
                            })?;
                            b.script.units.push(Unit::Mark {
                                name: mark.clone(),
                                pos,
                            });
                        }
                        other => b.warn(
                            pos,
                            "unknown-element",
                            format!("`<{other}>` is not an SSML element this reader knows; its content is read"),
                        ),
                    }
                    if !empty {
                        stack.push(Open {
                            name: name.to_owned(),
                            pos: shift(pos),
                            style,
                            say_as,
                            replaced: now_replaced,
                        });
                    }
                }
            }
        }
        if let Some((before, style)) = self.trailing_pause {
            let first = b.script.units.remove(0);
            if let Unit::Pause {
                seconds: merged, ..
            } = first
                && merged > before
            {
                // The fragment's own pause was longer: the excess is this fragment's.
                b.script.units.insert(
                    0,
                    Unit::Pause {
                        seconds: merged - before,
                        kind: PauseKind::Punctuation,
                        pos: Pos::new(1, 1, 0),
                        style,
                    },
                );
            }
        }
        Ok(b.script)
    }
}

/// `300ms`, `1.5s`, `2` (seconds).
fn parse_time(t: &str) -> Option<f64> {
    let t = t.trim();
    let (num, scale) = if let Some(ms) = t.strip_suffix("ms") {
        (ms, 0.001)
    } else if let Some(s) = t.strip_suffix('s') {
        (s, 1.0)
    } else {
        (t, 1.0)
    };
    let v: f64 = num.trim().parse().ok()?;
    let s = v * scale;
    (s.is_finite() && (0.0..=MAX_BREAK_S).contains(&s)).then_some(s)
}

fn strength(s: &str) -> Option<f64> {
    Some(match s.trim() {
        "none" => 0.0,
        "x-weak" => 0.1,
        "weak" => 0.2,
        "medium" => 0.35,
        "strong" => 0.6,
        "x-strong" => 1.0,
        _ => return None,
    })
}

fn parse_rate(r: &str) -> Option<f64> {
    let r = r.trim();
    let k = match r {
        "x-slow" => 0.6,
        "slow" => 0.8,
        "medium" | "default" => 1.0,
        "fast" => 1.25,
        "x-fast" => 1.5,
        _ => {
            if let Some(p) = r.strip_suffix('%') {
                p.trim().parse::<f64>().ok()? / 100.0
            } else {
                r.parse::<f64>().ok()?
            }
        }
    };
    (k.is_finite() && (0.2..=5.0).contains(&k)).then_some(k)
}

struct Builder<'l> {
    script: Script,
    opts: TextOptions,
    lexicon: &'l Lexicon,
}

/// Characters of a text with their positions.
fn positioned(text: &str, start: Pos) -> Vec<(char, Pos)> {
    let mut p = start;
    text.chars()
        .map(|c| {
            let here = p;
            p = crate::markup::step(p, c);
            (c, here)
        })
        .collect()
}

impl Builder<'_> {
    fn warn(&mut self, pos: Pos, code: &'static str, message: String) {
        self.script
            .warnings
            .push(TextWarning { pos, code, message });
    }

    /// Adds a pause; consecutive pauses of `merge` kind become the longest of them.
    fn pause(&mut self, seconds: f64, kind: PauseKind, pos: Pos, style: Style, merge: bool) {
        if merge
            && let Some(Unit::Pause {
                seconds: last,
                kind: PauseKind::Punctuation | PauseKind::Boundary,
                ..
            }) = self.script.units.last_mut()
        {
            *last = last.max(seconds);
            return;
        }
        self.script.units.push(Unit::Pause {
            seconds,
            kind,
            pos,
            style,
        });
    }

    fn syllable(&mut self, syllable: Syllable, text: String, pos: Pos, style: Style) {
        self.script.units.push(Unit::Syllable {
            syllable,
            text,
            pos,
            style,
        });
    }

    /// Whitespace- or punctuation-separated tone-numbered pinyin.
    fn pinyin_text(
        &mut self,
        text: &str,
        pos: Pos,
        style: Style,
        in_attribute: bool,
    ) -> Result<(), TextError> {
        let chars = positioned(text, pos);
        let mut i = 0;
        while i < chars.len() {
            let (c, p) = chars[i];
            if c.is_alphabetic() && !reading::is_hanzi(c) {
                let start = i;
                while i < chars.len()
                    && (chars[i].0.is_alphanumeric() || chars[i].0 == ':')
                    && !reading::is_hanzi(chars[i].0)
                {
                    i += 1;
                    if chars[i - 1].0.is_ascii_digit() {
                        break;
                    }
                }
                let word: String = chars[start..i].iter().map(|(c, _)| c).collect();
                let at = if in_attribute { pos } else { p };
                let s = py::parse(&word).map_err(|e| {
                    TextError::new(at, format!("`{word}` is not a pinyin syllable: {e}"))
                })?;
                self.syllable(s, word, at, style);
                continue;
            }
            if let Some(sec) = reading::punctuation_pause(c) {
                self.pause(sec, PauseKind::Punctuation, p, style, true);
            } else if !(c.is_whitespace() || reading::is_invisible(c) || reading::is_silent_mark(c))
            {
                let at = if in_attribute { pos } else { p };
                return Err(TextError::new(
                    at,
                    format!("expected tone-numbered pinyin such as `ni3 hao3`, found `{c}`"),
                ));
            }
            i += 1;
        }
        Ok(())
    }

    fn text(&mut self, text: &str, pos: Pos, style: Style, say_as: SayAs) -> Result<(), TextError> {
        if self.opts.pinyin {
            return self.pinyin_text(text, pos, style, false);
        }
        let chars = positioned(text, pos);
        let mut i = 0;
        while i < chars.len() {
            let (c, p) = chars[i];
            if reading::is_hanzi(c) {
                let start = i;
                while i < chars.len() && reading::is_hanzi(chars[i].0) {
                    i += 1;
                }
                let run: Vec<char> = chars[start..i].iter().map(|(c, _)| *c).collect();
                let readings = self.lexicon.read(&run);
                for (k, r) in readings.into_iter().enumerate() {
                    let (ch, cp) = chars[start + k];
                    match r {
                        Some(s) => self.syllable(s, ch.to_string(), cp, style),
                        None => self.warn(
                            cp,
                            "unknown-char",
                            format!("`{ch}` has no known reading; it is skipped"),
                        ),
                    }
                }
                continue;
            }
            if reading::digit_value(c).is_some() {
                i = self.number(&chars, i, style, say_as);
                continue;
            }
            if c.is_alphabetic() {
                let start = i;
                while i < chars.len()
                    && chars[i].0.is_alphabetic()
                    && !reading::is_hanzi(chars[i].0)
                {
                    i += 1;
                }
                let word: String = chars[start..i].iter().map(|(c, _)| c).collect();
                let n = i - start;
                let sec = (n as f64 * LATIN_LETTER_PAUSE_S).min(LATIN_WORD_PAUSE_MAX_S);
                self.warn(
                    p,
                    "latin",
                    format!(
                        "`{word}` is not Chinese and is not read; the mouth rests for {sec:.2} s (use <phoneme> or <sub> to give a reading)"
                    ),
                );
                self.pause(sec, PauseKind::Unread, p, style, false);
                continue;
            }
            if let Some(sec) = reading::punctuation_pause(c) {
                self.pause(sec, PauseKind::Punctuation, p, style, true);
            } else if !(c.is_whitespace()
                || reading::is_invisible(c)
                || reading::is_silent_mark(c)
                || c.is_control())
            {
                self.warn(
                    p,
                    "unknown-char",
                    format!("`{c}` (U+{:04X}) is not read; it is skipped", c as u32),
                );
            }
            i += 1;
        }
        Ok(())
    }

    /// Reads the number starting at `chars[i]`; returns the index after it.
    fn number(
        &mut self,
        chars: &[(char, Pos)],
        mut i: usize,
        style: Style,
        say_as: SayAs,
    ) -> usize {
        let start = i;
        let mut int = Vec::new();
        while let Some(d) = chars.get(i).and_then(|(c, _)| reading::digit_value(*c)) {
            int.push(d);
            i += 1;
        }
        let mut frac = Vec::new();
        if matches!(chars.get(i), Some(('.' | '．', _)))
            && chars
                .get(i + 1)
                .is_some_and(|(c, _)| reading::digit_value(*c).is_some())
            && say_as != SayAs::Digits
        {
            i += 1;
            while let Some(d) = chars.get(i).and_then(|(c, _)| reading::digit_value(*c)) {
                frac.push(d);
                i += 1;
            }
        }
        let mut hanzi = match say_as {
            SayAs::Digits => reading::digits_as_hanzi(&int),
            SayAs::Cardinal => reading::cardinal_as_hanzi(&int),
            // Up to 9 digits read as a number; longer runs (phone numbers) digit by digit.
            SayAs::Auto if int.len() <= 9 => reading::cardinal_as_hanzi(&int),
            SayAs::Auto => reading::digits_as_hanzi(&int),
        };
        if !frac.is_empty() {
            hanzi.push('点');
            hanzi.push_str(&reading::digits_as_hanzi(&frac));
        }
        let run: Vec<char> = hanzi.chars().collect();
        let pos = chars[start].1;
        let written: String = chars[start..i].iter().map(|(c, _)| c).collect();
        for (r, ch) in self.lexicon.read(&run).into_iter().zip(run) {
            if let Some(s) = r {
                self.syllable(s, format!("{written}:{ch}"), pos, style);
            }
        }
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn syllables(s: &Script) -> String {
        s.syllables()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn expressions(s: &Script) -> Vec<u8> {
        s.syllable_styles()
            .map(|st| st.expression.value())
            .collect()
    }

    #[test]
    fn the_papers_example_in_both_forms() {
        let lit = parse(
            "好久没有见到的老朋友又碰上了,真是<expression=\"joy\"> 太高兴了.</expression>",
            TextOptions::default(),
        )
        .expect("literal form");
        let wf = parse(
            "<speak>好久没有见到的老朋友又碰上了,真是<expression type=\"joy\" intensity=\"0.8\"> 太高兴了.</expression></speak>",
            TextOptions::default(),
        )
        .expect("well-formed");
        assert_eq!(syllables(&lit), syllables(&wf));
        assert!(syllables(&lit).ends_with("zhen1 shi4 tai4 gao1 xing4 le5"));
        let e = expressions(&lit);
        assert_eq!(&e[e.len() - 4..], &[1, 1, 1, 1]);
        assert_eq!(e[..e.len() - 4].iter().filter(|&&x| x != 0).count(), 0);
        let last_style = wf.units.iter().rev().find_map(|u| match u {
            Unit::Syllable { style, .. } => Some(*style),
            _ => None,
        });
        assert_eq!(last_style.map(|s| s.intensity), Some(0.8));
        assert!(lit.warnings.is_empty(), "{:?}", lit.warnings);
    }

    #[test]
    fn numbers_breaks_phonemes_and_rates() {
        let s = parse("2, 8", TextOptions::default()).expect("digits");
        assert_eq!(syllables(&s), "er4 ba1");
        let s = parse(
            "<say-as interpret-as=\"digits\">28</say-as>",
            TextOptions::default(),
        )
        .expect("digits");
        assert_eq!(syllables(&s), "er4 ba1");
        let s = parse("28", TextOptions::default()).expect("cardinal");
        assert_eq!(syllables(&s), "er4 shi2 ba1");
        let s = parse("3.5", TextOptions::default()).expect("decimal");
        assert_eq!(syllables(&s), "san1 dian3 wu3");
        let s = parse(
            "你<break time=\"300ms\"/><phoneme alphabet=\"x-pinyin\" ph=\"hao3\">好</phoneme>",
            TextOptions::default(),
        )
        .expect("break");
        assert_eq!(syllables(&s), "ni3 hao3");
        assert!(
            matches!(s.units[1], Unit::Pause { seconds, kind: PauseKind::Break, .. } if (seconds - 0.3).abs() < 1e-12)
        );
        let s = parse("<prosody rate=\"50%\">你</prosody>", TextOptions::default()).expect("rate");
        assert!(matches!(&s.units[0], Unit::Syllable { style, .. } if style.rate == 0.5));
        let s = parse(
            "<sub alias=\"世界卫生组织\">世卫</sub>",
            TextOptions::default(),
        )
        .expect("sub");
        assert_eq!(s.syllables().count(), 6);
    }

    #[test]
    fn pinyin_input() {
        let s = parse("er4 ba2, ni3hao3", TextOptions { pinyin: true }).expect("pinyin");
        assert_eq!(syllables(&s), "er4 ba2 ni3 hao3");
        let e = parse("ni3 hqo3", TextOptions { pinyin: true }).expect_err("bad");
        assert_eq!((e.pos.line, e.pos.column), (1, 5));
    }

    /// Found by the `ssml_parse` fuzz target: a second byte-order mark (or any zero-width
    /// character) made pinyin input an error and hanzi input a warning.
    #[test]
    fn invisible_characters_are_read_as_nothing() {
        for pinyin in [false, true] {
            let text = if pinyin {
                "\u{feff}\u{feff}ni3\u{200b}hao3"
            } else {
                "\u{feff}\u{feff}你\u{200b}好"
            };
            let s = parse(text, TextOptions { pinyin }).expect("reads");
            assert_eq!(syllables(&s), "ni3 hao3");
            assert!(s.warnings.is_empty(), "{:?}", s.warnings);
        }
    }

    #[test]
    fn fallbacks_warn() {
        let s = parse("你好 TTS ☺", TextOptions::default()).expect("reads");
        let codes: Vec<&str> = s.warnings.iter().map(|w| w.code).collect();
        assert_eq!(codes, ["latin", "unknown-char"]);
        assert_eq!(s.warnings[0].pos.column, 4);
        assert!(matches!(
            s.units[2],
            Unit::Pause {
                kind: PauseKind::Unread,
                ..
            }
        ));
        let s = parse("<foo>你</foo>", TextOptions::default()).expect("reads");
        assert_eq!(s.warnings[0].code, "unknown-element");
        assert_eq!(syllables(&s), "ni3");
    }

    #[test]
    fn malformed_markup_is_an_error_at_its_place() {
        let cases = [
            ("<speak>\n<expression type=\"joy\">好\n</speak>", (3, 1)),
            ("好<expression=\"glee\">好</expression>", (1, 2)),
            ("<expression>好</expression>", (1, 1)),
            (
                "<expression type=\"joy\" intensity=\"2\">好</expression>",
                (1, 1),
            ),
            ("<break time=\"soon\"/>", (1, 1)),
            ("<p>好", (1, 1)),
            ("好</p>", (1, 2)),
            ("<prosody rate=\"ludicrous\">好</prosody>", (1, 1)),
            ("<phoneme ph=\"hao9\">好</phoneme>", (1, 1)),
            ("<s=\"x\">好</s>", (1, 1)),
        ];
        for (src, (line, col)) in cases {
            let e = parse(src, TextOptions::default()).expect_err(src);
            assert_eq!((e.pos.line, e.pos.column), (line, col), "{src}: {e}");
        }
        let deep = "<s>".repeat(MAX_DEPTH + 1);
        assert!(parse(&deep, TextOptions::default()).is_err());
    }

    #[test]
    fn sentences_and_punctuation_pause() {
        let s = parse("<s>你好。</s><s>好！！</s>", TextOptions::default()).expect("reads");
        let pauses: Vec<f64> = s
            .units
            .iter()
            .filter_map(|u| match u {
                Unit::Pause { seconds, .. } => Some(*seconds),
                _ => None,
            })
            .collect();
        assert_eq!(pauses, [0.45, 0.45]);
    }

    /// Reads `text` one line at a time (each line with its line end).
    fn by_lines(text: &str) -> Result<Script, TextError> {
        let mut r = FragmentReader::new(TextOptions::default());
        let mut all = Script::default();
        for line in text.split_inclusive('\n') {
            let s = r.read(line)?;
            all.units.extend(s.units);
            all.warnings.extend(s.warnings);
        }
        r.finish()?;
        Ok(all)
    }

    #[test]
    fn fragments_read_as_the_whole_text() {
        let text = "<speak>\n你好。\n<expression type=\"joy\" intensity=\"0.5\">\n今天天气很好，\n\
                    <break time=\"300ms\"/>我们去公园ABC。\n</expression>\n\
                    <s>再见</s>！<mark name=\"m\"/>\n。好的\n</speak>\n";
        let whole = parse(text, TextOptions::default()).expect("whole");
        let parts = by_lines(text).expect("by lines");
        assert_eq!(parts, whole);
        assert!(
            whole
                .syllable_styles()
                .any(|s| s.expression == ExpressionId::Joy)
        );
    }

    #[test]
    fn a_pause_starting_a_fragment_merges_with_the_one_before() {
        // `。` ends line 1 and `！` starts line 2: the whole text has one pause, the longest.
        for text in ["你好。\n！好\n", "你好，\n。好\n", "<s>你好</s>\n。好\n"] {
            let whole = parse(text, TextOptions::default()).expect("whole");
            let mut r = FragmentReader::new(TextOptions::default());
            let pauses: f64 = text
                .split_inclusive('\n')
                .flat_map(|l| r.read(l).expect("line").units)
                .filter_map(|u| match u {
                    Unit::Pause { seconds, .. } => Some(seconds),
                    _ => None,
                })
                .sum();
            let expected: f64 = whole
                .units
                .iter()
                .filter_map(|u| match u {
                    Unit::Pause { seconds, .. } => Some(*seconds),
                    _ => None,
                })
                .sum();
            assert!(
                (pauses - expected).abs() < 1e-12,
                "{text:?}: {pauses} vs {expected}"
            );
        }
    }

    #[test]
    fn fragment_errors_are_placed_in_the_whole_input() {
        let mut r = FragmentReader::new(TextOptions::default());
        r.read("<expression type=\"joy\">\n").expect("open");
        r.read("你好\n").expect("text");
        assert_eq!(r.style().expression, ExpressionId::Joy);
        assert_eq!(r.open_elements().collect::<Vec<_>>(), ["expression"]);
        let e = r.read("好 <break time=\"x\"/>\n").expect_err("bad break");
        assert_eq!((e.pos.line, e.pos.column), (3, 3), "{e}");
        // The failed fragment changed nothing but the line count.
        let e = r.read("</s>\n").expect_err("mismatch");
        assert!(e.message.contains("opened at 1:1"), "{e}");
        assert_eq!(e.pos.line, 4);
        let e = r.finish().expect_err("still open");
        assert_eq!((e.pos.line, e.pos.column), (1, 1));
        r.read("</expression>\n").expect("close");
        r.finish().expect("closed");
        assert_eq!(r.style(), Style::default());
    }
}
