//! The blending model: targets and dominance parameters for the 28 segment kinds (19
//! non-silence visemes, left and right silence, the neutral face, 6 expressions), plus
//! blink and head-motion settings. The default is `data/model.toml`, embedded.
//!
//! A category's targets are its `targets`, or are composed from FACS action units: the
//! file's `[au.N]` tables give each AU's FAP values at full intensity, a category's
//! `aus = { N = intensity }` scales and combines them ([`combine_aus`]), and its own
//! `targets` override single FAPs. The face layer (the neutral face and the expressions)
//! is then completed: every expression defines every FAP of the neutral face and of the
//! other expressions, at 0 where it leaves one alone ([`Model::parse`] says why).

use std::collections::BTreeMap;
use std::sync::LazyLock;

use fap_format::FapId;
use fap_format::tables::expressions::ExpressionId;
use serde::Deserialize;

use crate::dominance::{Dominance, FapTarget};
use crate::viseme::Viseme;

/// The model file shipped with the crate.
pub const DEFAULT_MODEL: &str = include_str!("../data/model.toml");

/// The largest model file accepted, bytes.
pub const MAX_MODEL_BYTES: usize = 1 << 20;

/// A model that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct ModelError {
    /// Line of the problem, when known (1-based).
    pub line: Option<u32>,
    /// Column, when known (1-based).
    pub column: Option<u32>,
    /// What is wrong.
    pub message: String,
    /// The dotted key path of the value at fault (`viseme.o.theta_minus`), placed by
    /// [`Model::parse`].
    path: String,
}

impl ModelError {
    fn plain(message: impl Into<String>) -> ModelError {
        ModelError {
            line: None,
            column: None,
            message: message.into(),
            path: String::new(),
        }
    }

    /// An error about the value at the dotted key `path`.
    fn at(path: impl Into<String>, message: impl Into<String>) -> ModelError {
        ModelError {
            path: path.into(),
            ..ModelError::plain(message)
        }
    }
}

/// The line and column (1-based) of byte `offset` of `text`.
fn line_column(text: &str, offset: usize) -> (u32, u32) {
    let p = fap_format::pos::position_of(text, offset);
    (p.line, p.column)
}

/// Where the dotted key `path` is written in `text`: its value, or the deepest part of the
/// path that is there (the table a missing key belongs in).
fn locate(text: &str, path: &str) -> Option<(u32, u32)> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(text).ok()?;
    let mut table = root.get_ref();
    let mut found: Option<usize> = None;
    for part in path.split('.') {
        let (key, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        // A table opened by a `[header]` has the header's span; a value its own.
        found = Some(if value.span().start < value.span().end {
            value.span().start
        } else {
            key.span().start
        });
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ => break,
        }
    }
    found.map(|at| line_column(text, at))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RateFile {
    alpha: Option<f64>,
    theta_minus: Option<f64>,
    theta_plus: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CategoryFile {
    alpha: f64,
    theta_minus: f64,
    theta_plus: f64,
    #[serde(default)]
    targets: BTreeMap<String, f64>,
    #[serde(default)]
    aus: BTreeMap<String, f64>,
    #[serde(default)]
    rates: BTreeMap<String, RateFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AuFile {
    targets: BTreeMap<String, f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BlinkFile {
    close_s: f64,
    hold_s: f64,
    open_s: f64,
    interval_min_s: f64,
    interval_max_s: f64,
    upper: f64,
    lower: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct HeadFile {
    pitch: f64,
    yaw: f64,
    roll: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    version: u32,
    #[serde(default = "default_fill_alpha")]
    fill_alpha: f64,
    #[serde(default)]
    au: BTreeMap<String, AuFile>,
    left_silence: CategoryFile,
    right_silence: CategoryFile,
    neutral: CategoryFile,
    viseme: BTreeMap<String, CategoryFile>,
    expression: BTreeMap<String, CategoryFile>,
    blink: BlinkFile,
    head: HeadFile,
}

/// The targets of one segment kind: FAP, target, dominance.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Category {
    /// Per-FAP targets in FAP order.
    pub targets: Vec<FapTarget>,
}

impl Category {
    /// The targets scaled by `k` (expression intensity).
    pub fn scaled(&self, k: f64) -> Vec<FapTarget> {
        self.targets
            .iter()
            .map(|t| FapTarget {
                target: t.target * k,
                ..*t
            })
            .collect()
    }
}

/// The shortest interval between blink starts a model may give, seconds (and no shorter
/// than one blink, close + hold + open: [`Model::parse`] refuses less). A person blinks
/// every few seconds; this floor keeps the blink schedule finite for a blink of length 0.
pub const MIN_BLINK_INTERVAL_S: f64 = 0.1;

/// Blink settings (see `data/model.toml`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blink {
    /// Closing time, s.
    pub close_s: f64,
    /// Time held closed, s.
    pub hold_s: f64,
    /// Opening time, s.
    pub open_s: f64,
    /// Shortest interval between blink starts, s: at least one blink (close + hold + open)
    /// and [`MIN_BLINK_INTERVAL_S`] ([`Model::parse`] refuses less; the generator takes a
    /// shorter one as that floor).
    pub interval_min_s: f64,
    /// Longest interval, s.
    pub interval_max_s: f64,
    /// FAP 19/20 at full closure (IRISD).
    pub upper: f64,
    /// FAP 21/22 at full closure (IRISD).
    pub lower: f64,
}

impl Blink {
    /// What a blink at `closure` (0 open, 1 fully closed) adds to the lid FAPs after
    /// blending: [`Blink::upper`] × `closure` to FAP 19 and 20 (the upper lids) and
    /// [`Blink::lower`] × `closure` to FAP 21 and 22 (the lower lids). The generator's blinks
    /// and [`crate::pose::Pose`] add these.
    pub fn additions(&self, closure: f64) -> [(FapId, f64); 4] {
        [
            (FapId::CLOSE_T_L_EYELID, self.upper * closure),
            (FapId::CLOSE_T_R_EYELID, self.upper * closure),
            (FapId::CLOSE_B_L_EYELID, self.lower * closure),
            (FapId::CLOSE_B_R_EYELID, self.lower * closure),
        ]
    }
}

/// Head-motion amplitudes, AU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Head {
    /// FAP 48.
    pub pitch: f64,
    /// FAP 49.
    pub yaw: f64,
    /// FAP 50.
    pub roll: f64,
}

/// A complete model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The 19 non-silence visemes, in [`Viseme::ALL`] order (silence excluded).
    pub visemes: Vec<(Viseme, Category)>,
    /// Leading silence.
    pub left_silence: Category,
    /// Trailing silence, and pauses inside an utterance.
    pub right_silence: Category,
    /// The neutral face.
    pub neutral: Category,
    /// The six expressions, indexed by `expression_select` − 1.
    pub expressions: [Category; 6],
    /// Blinks.
    pub blink: Blink,
    /// Head motion.
    pub head: Head,
}

const EXPRESSION_NAMES: [&str; 6] = ["joy", "sadness", "anger", "fear", "disgust", "surprise"];

fn default_fill_alpha() -> f64 {
    0.2
}

/// Action units: FACS number to its FAP values at full intensity.
type AuTable = BTreeMap<u8, BTreeMap<FapId, f64>>;

/// Action units scaled by their intensities and combined per FAP by Greta's rule (the
/// largest contribution when all push one way, the smallest when all pull the other, their
/// sum when they disagree), rounded to whole FAP units. `aus` are (AU, intensity) pairs
/// whose AUs are all in `table`.
pub fn combine_aus(table: &AuTable, aus: &[(u8, f64)]) -> BTreeMap<FapId, f64> {
    let mut parts: BTreeMap<FapId, Vec<f64>> = BTreeMap::new();
    for &(au, k) in aus {
        for (&fap, &v) in table.get(&au).into_iter().flatten() {
            if v * k != 0.0 {
                parts.entry(fap).or_default().push(v * k);
            }
        }
    }
    parts
        .into_iter()
        .map(|(fap, vs)| {
            let up = vs
                .iter()
                .copied()
                .filter(|v| *v > 0.0)
                .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
            let down = vs
                .iter()
                .copied()
                .filter(|v| *v < 0.0)
                .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
            (fap, (up.unwrap_or(0.0) + down.unwrap_or(0.0)).round())
        })
        .collect()
}

/// FAP `key` of table `table` (`targets`, `rates`) of category `name`.
fn fap_key(name: &str, table: &str, key: &str) -> Result<FapId, ModelError> {
    key.parse::<u8>()
        .ok()
        .and_then(FapId::new)
        .filter(|f| f.number() >= 3)
        .ok_or_else(|| {
            ModelError::at(
                format!("{name}.{table}.{key}"),
                format!("{name}: `{key}` is not a low-level FAP number (3 to 68)"),
            )
        })
}

fn fap_value(name: &str, key: &str, v: f64) -> Result<f64, ModelError> {
    if v.is_finite() && v.abs() <= 100_000.0 {
        Ok(v)
    } else {
        Err(ModelError::at(
            format!("{name}.targets.{key}"),
            format!("{name}: target {key} = {v} is not a finite FAP value"),
        ))
    }
}

/// The `[au.N]` tables.
fn au_table(file: &BTreeMap<String, AuFile>) -> Result<AuTable, ModelError> {
    let mut out = AuTable::new();
    for (key, au) in file {
        let name = format!("au.{key}");
        let n =
            key.parse::<u8>().ok().filter(|n| *n >= 1).ok_or_else(|| {
                ModelError::at(&name, format!("{name}: `{key}` is not an AU number"))
            })?;
        let mut faps = BTreeMap::new();
        for (f, &v) in &au.targets {
            faps.insert(fap_key(&name, "targets", f)?, fap_value(&name, f, v)?);
        }
        out.insert(n, faps);
    }
    Ok(out)
}

fn category(name: &str, c: &CategoryFile, aus: &AuTable) -> Result<Category, ModelError> {
    // `what` is the key's path inside the category (`theta_minus`, `rates.16.alpha`).
    let rate = |what: &str, v: f64, min: f64| -> Result<f64, ModelError> {
        if v.is_finite() && v >= min && v <= 1e6 {
            Ok(v)
        } else {
            Err(ModelError::at(
                format!("{name}.{what}"),
                format!("{name}: {what} = {v} is out of range (a finite number >= {min})"),
            ))
        }
    };
    let base = Dominance {
        alpha: rate("alpha", c.alpha, 0.0)?,
        theta_minus: rate("theta_minus", c.theta_minus, 0.01)?,
        theta_plus: rate("theta_plus", c.theta_plus, 0.01)?,
    };
    let mut used = Vec::with_capacity(c.aus.len());
    for (key, &k) in &c.aus {
        let au = key
            .parse::<u8>()
            .ok()
            .filter(|n| aus.contains_key(n))
            .ok_or_else(|| {
                ModelError::at(
                    format!("{name}.aus.{key}"),
                    format!("{name}: aus.{key} names no [au.{key}] table"),
                )
            })?;
        if !(k.is_finite() && (0.0..=2.0).contains(&k)) {
            return Err(ModelError::at(
                format!("{name}.aus.{key}"),
                format!("{name}: aus.{key} = {k} is not an intensity from 0 to 2"),
            ));
        }
        used.push((au, k));
    }
    let mut values = combine_aus(aus, &used);
    for (key, &v) in &c.targets {
        values.insert(fap_key(name, "targets", key)?, fap_value(name, key, v)?);
    }
    let mut rates: BTreeMap<FapId, (&str, &RateFile)> = BTreeMap::new();
    for (key, r) in &c.rates {
        let f = fap_key(name, "rates", key)?;
        if !values.contains_key(&f) {
            return Err(ModelError::at(
                format!("{name}.rates.{key}"),
                format!("{name}: rates.{key} is given for a FAP without a target"),
            ));
        }
        rates.insert(f, (key.as_str(), r));
    }
    let mut targets = Vec::with_capacity(values.len());
    for (f, target) in values {
        let mut d = base;
        if let Some((key, r)) = rates.get(&f) {
            if let Some(a) = r.alpha {
                d.alpha = rate(&format!("rates.{key}.alpha"), a, 0.0)?;
            }
            if let Some(t) = r.theta_minus {
                d.theta_minus = rate(&format!("rates.{key}.theta_minus"), t, 0.01)?;
            }
            if let Some(t) = r.theta_plus {
                d.theta_plus = rate(&format!("rates.{key}.theta_plus"), t, 0.01)?;
            }
        }
        targets.push(FapTarget {
            fap: f,
            target,
            dominance: d,
        });
    }
    Ok(Category { targets })
}

impl Model {
    /// The embedded default model (`data/model.toml`, `fap-gen --print-model`), parsed
    /// once and shared.
    ///
    /// # Panics
    /// Never in a released build: the embedded file is tested to parse
    /// (`the_default_model_has_28_categories`), and a model that did not would be a build defect,
    /// not something to fall back from silently.
    pub fn builtin() -> &'static Model {
        static BUILTIN: LazyLock<Model> = LazyLock::new(|| {
            Model::parse(DEFAULT_MODEL)
                .unwrap_or_else(|e| panic!("the embedded data/model.toml does not parse: {e}"))
        });
        &BUILTIN
    }

    /// A copy of [`Model::builtin`], to change or to move into a thread.
    pub fn default_model() -> Model {
        Model::builtin().clone()
    }

    /// Parses a model file (TOML, the shape of `data/model.toml`).
    ///
    /// # Errors
    /// Not TOML, an unknown or missing key, a viseme or expression missing or unknown, a
    /// FAP that is not low-level, a rate that is not positive and finite, blink times out of
    /// range or a blink interval shorter than one blink ([`MIN_BLINK_INTERVAL_S`]).
    pub fn parse(text: &str) -> Result<Model, ModelError> {
        Model::parse_unplaced(text).map_err(|mut e| {
            if e.line.is_none()
                && !e.path.is_empty()
                && let Some((line, column)) = locate(text, &e.path)
            {
                e.line = Some(line);
                e.column = Some(column);
            }
            e
        })
    }

    fn parse_unplaced(text: &str) -> Result<Model, ModelError> {
        if let Some((pos, c)) = fap_format::pos::find_binary(text) {
            return Err(ModelError {
                line: Some(pos.line),
                column: Some(pos.column),
                ..ModelError::plain(fap_format::pos::binary_message(c))
            });
        }
        if text.len() > MAX_MODEL_BYTES {
            return Err(ModelError::plain(format!(
                "the model is {} bytes; at most {MAX_MODEL_BYTES} are read",
                text.len()
            )));
        }
        let file: ModelFile = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| {
                    let (line, column) = line_column(text, s.start);
                    (Some(line), Some(column))
                })
                .unwrap_or((None, None));
            ModelError {
                line,
                column,
                ..ModelError::plain(e.message())
            }
        })?;
        if file.version != 1 {
            return Err(ModelError::at(
                "version",
                format!(
                    "model version {} is not supported (expected 1)",
                    file.version
                ),
            ));
        }
        let aus = au_table(&file.au)?;
        let mut visemes = Vec::new();
        for v in Viseme::ALL.iter().filter(|v| **v != Viseme::Sil) {
            let c = file.viseme.get(v.label()).ok_or_else(|| {
                ModelError::at("viseme", format!("viseme.{} is missing", v.label()))
            })?;
            visemes.push((*v, category(&format!("viseme.{}", v.label()), c, &aus)?));
        }
        if let Some(k) = file
            .viseme
            .keys()
            .find(|k| Viseme::from_label(k).is_none_or(|v| v == Viseme::Sil))
        {
            return Err(ModelError::at(
                format!("viseme.{k}"),
                format!("viseme.{k} is not one of the 19 non-silence visemes"),
            ));
        }
        if let Some(k) = file
            .expression
            .keys()
            .find(|k| !EXPRESSION_NAMES.contains(&k.as_str()))
        {
            return Err(ModelError::at(
                format!("expression.{k}"),
                format!(
                    "expression.{k} is not one of {}",
                    EXPRESSION_NAMES.join(", ")
                ),
            ));
        }
        let mut expressions: [Category; 6] = Default::default();
        for (k, name) in EXPRESSION_NAMES.iter().enumerate() {
            let c = file.expression.get(*name).ok_or_else(|| {
                ModelError::at("expression", format!("expression.{name} is missing"))
            })?;
            expressions[k] = category(&format!("expression.{name}"), c, &aus)?;
        }
        let left_silence = category("left_silence", &file.left_silence, &aus)?;
        let right_silence = category("right_silence", &file.right_silence, &aus)?;
        let mut neutral = category("neutral", &file.neutral, &aus)?;
        let fill_alpha = file.fill_alpha;
        if !(fill_alpha.is_finite() && (0.0..=1e6).contains(&fill_alpha)) {
            return Err(ModelError::at(
                "fill_alpha",
                format!("fill_alpha = {fill_alpha} is out of range (a finite number >= 0)"),
            ));
        }
        // The face layer: Eq. 3 normalises, so a FAP that only one nearby face segment
        // defined would take that segment's whole target however little of its dominance is
        // left (joy's cheeks would stay up through a following sadness). Each of these
        // categories gets every FAP of the others, at 0 with its own rates, or with
        // `fill_alpha` on a FAP the speech categories define too (so that in the paper mode
        // it pulls articulation little towards rest).
        let speech: Vec<FapId> = visemes
            .iter()
            .map(|(_, c)| c)
            .chain([&left_silence, &right_silence])
            .flat_map(|c| c.targets.iter().map(|t| t.fap))
            .collect();
        let face: Vec<FapId> = expressions
            .iter()
            .chain([&neutral])
            .flat_map(|c| c.targets.iter().map(|t| t.fap))
            .collect();
        let complete = |c: &mut Category, f: &CategoryFile| {
            for &fap in &face {
                if c.targets.iter().any(|t| t.fap == fap) {
                    continue;
                }
                let alpha = if speech.contains(&fap) {
                    fill_alpha
                } else {
                    f.alpha
                };
                c.targets.push(FapTarget {
                    fap,
                    target: 0.0,
                    dominance: Dominance {
                        alpha,
                        theta_minus: f.theta_minus,
                        theta_plus: f.theta_plus,
                    },
                });
            }
            c.targets.sort_by_key(|t| t.fap.number());
        };
        complete(&mut neutral, &file.neutral);
        for (k, name) in EXPRESSION_NAMES.iter().enumerate() {
            if let Some(f) = file.expression.get(*name) {
                complete(&mut expressions[k], f);
            }
        }
        let b = &file.blink;
        let times = [
            b.close_s,
            b.hold_s,
            b.open_s,
            b.interval_min_s,
            b.interval_max_s,
        ];
        if times
            .iter()
            .any(|t| !t.is_finite() || *t < 0.0 || *t > 60.0)
            || b.interval_min_s <= 0.0
            || b.interval_max_s < b.interval_min_s
            || !(b.upper.is_finite() && b.lower.is_finite())
        {
            return Err(ModelError::at(
                "blink",
                "blink: times must be 0..60 s with 0 < interval_min_s <= interval_max_s",
            ));
        }
        let blink_s = b.close_s + b.hold_s + b.open_s;
        if b.interval_min_s < blink_s.max(MIN_BLINK_INTERVAL_S) {
            return Err(ModelError::at(
                "blink.interval_min_s",
                format!(
                    "blink.interval_min_s: {:?} s is shorter than one blink (close_s + hold_s + open_s = {blink_s:?} s) or {MIN_BLINK_INTERVAL_S:?} s; blinks must not overlap",
                    b.interval_min_s
                ),
            ));
        }
        let h = &file.head;
        if ![h.pitch, h.yaw, h.roll]
            .iter()
            .all(|v| v.is_finite() && v.abs() < 1e6)
        {
            return Err(ModelError::at("head", "head: amplitudes must be finite"));
        }
        Ok(Model {
            visemes,
            left_silence,
            right_silence,
            neutral,
            expressions,
            blink: Blink {
                close_s: b.close_s,
                hold_s: b.hold_s,
                open_s: b.open_s,
                interval_min_s: b.interval_min_s,
                interval_max_s: b.interval_max_s,
                upper: b.upper,
                lower: b.lower,
            },
            head: Head {
                pitch: h.pitch,
                yaw: h.yaw,
                roll: h.roll,
            },
        })
    }

    /// The category of a viseme (`Sil` gives the right silence).
    pub fn viseme(&self, v: Viseme) -> &Category {
        if v == Viseme::Sil {
            return &self.right_silence;
        }
        self.visemes
            .iter()
            .find(|(w, _)| *w == v)
            .map_or(&self.right_silence, |(_, c)| c)
    }

    /// The category of an expression (or of the neutral face).
    pub fn expression(&self, id: ExpressionId) -> &Category {
        match id.value().checked_sub(1) {
            Some(k) => &self.expressions[usize::from(k)],
            None => &self.neutral,
        }
    }

    /// All 28 categories with their labels.
    pub fn categories(&self) -> impl Iterator<Item = (String, &Category)> {
        self.visemes
            .iter()
            .map(|(v, c)| (format!("viseme.{}", v.label()), c))
            .chain([
                ("left_silence".to_owned(), &self.left_silence),
                ("right_silence".to_owned(), &self.right_silence),
                ("neutral".to_owned(), &self.neutral),
            ])
            .chain(
                EXPRESSION_NAMES
                    .iter()
                    .zip(&self.expressions)
                    .map(|(n, c)| (format!("expression.{n}"), c)),
            )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(n: u8) -> FapId {
        FapId::new(n).expect("fap")
    }

    fn target(c: &Category, n: u8) -> Option<f64> {
        c.targets.iter().find(|t| t.fap == f(n)).map(|t| t.target)
    }

    #[test]
    fn the_default_model_has_28_categories() {
        let m = Model::parse(DEFAULT_MODEL).expect("the embedded model parses");
        assert_eq!(m.categories().count(), 28);
        assert!(m.categories().all(|(_, c)| !c.targets.is_empty()));
    }

    #[test]
    fn the_default_model_keeps_its_conventions() {
        let m = Model::default_model();
        let gap = |c: &Category| {
            target(c, 3).unwrap_or(0.0) - target(c, 4).unwrap_or(0.0) - target(c, 5).unwrap_or(0.0)
        };
        // b/p/m close the lips; every vowel opens them; a is the widest.
        assert!(gap(m.viseme(Viseme::B)) < 0.0);
        for v in [
            Viseme::A,
            Viseme::Ai,
            Viseme::Ao,
            Viseme::O,
            Viseme::E,
            Viseme::I,
            Viseme::U,
        ] {
            assert!(gap(m.viseme(v)) > 100.0, "{v:?}");
        }
        assert!(
            m.visemes
                .iter()
                .all(|(_, c)| gap(c) <= gap(m.viseme(Viseme::A)))
        );
        // Rounded vowels round (negative stretch) and protrude; i spreads.
        for v in [Viseme::O, Viseme::U, Viseme::V] {
            let c = m.viseme(v);
            assert!(
                target(c, 6) < Some(0.0) && target(c, 16) > Some(100.0),
                "{v:?}"
            );
        }
        assert!(target(m.viseme(Viseme::I), 6) > Some(100.0));
        // The standard's descriptions: joy raises the corners; sadness the inner brows;
        // anger lowers them; surprise raises the brows, widens the lids, drops the jaw.
        assert!(target(&m.expressions[0], 12) > Some(100.0));
        assert!(target(&m.expressions[1], 31) > Some(100.0));
        assert!(target(&m.expressions[2], 31) < Some(-100.0));
        let s = &m.expressions[5];
        assert!(
            target(s, 33) > Some(200.0) && target(s, 19) < Some(-100.0) && target(s, 3) > Some(0.0)
        );
        // The neutral face defines 0 for what it defines.
        assert!(m.neutral.targets.iter().all(|t| t.target == 0.0));
    }

    #[test]
    fn action_units_combine_by_gretas_rule() {
        let table: AuTable = [
            (1, [(f(31), 370.0), (f(33), 250.0)].into_iter().collect()),
            (2, [(f(31), 90.0), (f(33), 290.0)].into_iter().collect()),
            (4, [(f(31), -195.0), (f(37), 150.0)].into_iter().collect()),
        ]
        .into_iter()
        .collect();
        let got = combine_aus(&table, &[(1, 1.0), (2, 0.8), (4, 0.6)]);
        // 31: largest push 370, largest pull -117, they disagree: 253. 33: max(250, 232).
        assert_eq!(got.get(&f(31)), Some(&253.0));
        assert_eq!(got.get(&f(33)), Some(&250.0));
        assert_eq!(got.get(&f(37)), Some(&90.0));
        assert!(
            combine_aus(&table, &[(1, 0.0)]).is_empty(),
            "intensity 0 adds nothing"
        );
    }

    #[test]
    fn the_face_layer_is_completed() {
        let m = Model::default_model();
        // Joy's AUs leave the brows alone; fear's do not: joy defines them at 0, at its own
        // alpha, and the jaw (which the visemes define too) at fill_alpha.
        let joy = &m.expressions[0];
        let at = |c: &Category, n: u8| c.targets.iter().find(|t| t.fap == f(n)).copied();
        let brow = at(joy, 31).expect("completed");
        assert_eq!((brow.target, brow.dominance.alpha), (0.0, 1.0));
        let jaw = at(joy, 3).expect("completed");
        assert_eq!((jaw.target, jaw.dominance.alpha), (0.0, 0.2));
        let faps = |c: &Category| c.targets.iter().map(|t| t.fap).collect::<Vec<_>>();
        for c in &m.expressions {
            assert_eq!(
                faps(c),
                faps(&m.neutral),
                "every face category defines the same FAPs"
            );
        }
        // Explicit targets override an AU's value.
        let text = DEFAULT_MODEL.replace(
            "aus = { 6 = 1.0, 12 = 1.0 }",
            "aus = { 6 = 1.0, 12 = 1.0 }\ntargets = { 12 = 111 }",
        );
        let m = Model::parse(&text).expect("parses");
        assert_eq!(at(&m.expressions[0], 12).map(|t| t.target), Some(111.0));
    }

    #[test]
    fn bad_models_are_refused_with_reasons() {
        let e = Model::parse(
            &DEFAULT_MODEL.replace("aus = { 6 = 1.0, 12 = 1.0 }", "aus = { 6 = 1.0, 99 = 1.0 }"),
        )
        .expect_err("unknown AU");
        assert!(e.message.contains("expression.joy: aus.99"), "{e}");
        let e = Model::parse(
            &DEFAULT_MODEL.replace("aus = { 6 = 1.0, 12 = 1.0 }", "aus = { 6 = -1.0 }"),
        )
        .expect_err("bad intensity");
        assert!(e.message.contains("not an intensity"), "{e}");
        let e = Model::parse("version = 1\nfoo = [").expect_err("not toml");
        assert_eq!(e.line, Some(2));
        let e = Model::parse(&DEFAULT_MODEL.replace("[viseme.ou]", "[viseme.oo]"))
            .expect_err("unknown viseme");
        assert!(e.message.contains("viseme.ou is missing"), "{e}");
        let e = Model::parse(&DEFAULT_MODEL.replacen("theta_minus = 24.0", "theta_minus = -1", 1))
            .expect_err("bad rate");
        assert!(e.message.contains("viseme.b: theta_minus"), "{e}");
        // Every refusal is placed: the value's line and column.
        let at = |needle: &str| {
            let k = DEFAULT_MODEL.find(needle).expect("in the model");
            let line = DEFAULT_MODEL[..k].matches('\n').count() as u32 + 1;
            let column = DEFAULT_MODEL[..k]
                .rsplit('\n')
                .next()
                .map_or(0, |l| l.chars().count());
            (Some(line), Some(column as u32 + 1))
        };
        let rate = DEFAULT_MODEL.find("theta_minus = 24.0").expect("a rate") + 14;
        assert_eq!(
            (e.line, e.column),
            at(&DEFAULT_MODEL[rate..rate + 4]),
            "{e}"
        );
        let e = Model::parse(&DEFAULT_MODEL.replacen(
            "aus = { 6 = 1.0, 12 = 1.0 }",
            "aus = { 6 = 1.0, 12 = 7.0 }",
            1,
        ))
        .expect_err("bad intensity");
        let (line, _) = at("aus = { 6 = 1.0, 12 = 1.0 }");
        assert_eq!(e.line, line, "{e}");
        let e = Model::parse(&DEFAULT_MODEL.replace("[viseme.ou]", "[viseme.oo]"))
            .expect_err("unknown viseme");
        assert!(e.line.is_some(), "{e:?}");
        let e = Model::parse("version = 1\nx = \"\u{0}\"\n").expect_err("binary");
        assert_eq!((e.line, e.column), (Some(2), Some(6)));
        let e = Model::parse(&DEFAULT_MODEL.replacen("3 = 170, 4 = -20", "1 = 170, 4 = -20", 1))
            .expect_err("high-level FAP");
        assert!(e.message.contains("not a low-level FAP"), "{e}");
    }

    #[test]
    fn a_blink_interval_shorter_than_a_blink_is_refused_at_its_place() {
        let tiny = DEFAULT_MODEL
            .replacen("interval_min_s = 2.0", "interval_min_s = 1e-300", 1)
            .replacen("interval_max_s = 5.0", "interval_max_s = 1e-300", 1);
        let e = Model::parse(&tiny).expect_err("an interval of 1e-300 s");
        assert!(
            e.message
                .starts_with("blink.interval_min_s: 1e-300 s is shorter than one blink"),
            "{e}"
        );
        assert!(e.message.contains("0.28"), "{e}");
        let k = tiny.find("interval_min_s = 1e-300").expect("edited") + 17;
        let line = tiny[..k].matches('\n').count() as u32 + 1;
        assert_eq!((e.line, e.column), (Some(line), Some(18)), "{e:?}");
        // Shorter than close + hold + open (0.28 s), though above the floor.
        let short = DEFAULT_MODEL.replacen("interval_min_s = 2.0", "interval_min_s = 0.2", 1);
        let e = Model::parse(&short).expect_err("overlapping blinks");
        assert!(e.message.contains("shorter than one blink"), "{e}");
        // A blink of length 0 still needs the floor.
        let zero = DEFAULT_MODEL
            .replacen("close_s = 0.08", "close_s = 0", 1)
            .replacen("hold_s = 0.04", "hold_s = 0", 1)
            .replacen("open_s = 0.16", "open_s = 0", 1)
            .replacen("interval_min_s = 2.0", "interval_min_s = 0.05", 1);
        let e = Model::parse(&zero).expect_err("below the floor");
        assert!(e.message.contains("or 0.1 s"), "{e}");
        // Exactly one blink is allowed: blinks back to back.
        let exact = DEFAULT_MODEL.replacen("interval_min_s = 2.0", "interval_min_s = 0.28", 1);
        assert!(Model::parse(&exact).is_ok());
    }
}
