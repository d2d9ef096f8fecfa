//! The expressions of FAP 2 (`expression_select`).
//!
//! ISO/IEC 14496-2 (Visual), Annex C, the expression table: value 0 is neutral and 1 to 6 are
//! the six primary expressions. `xface_alias` is the keyframe Xface 1.0 morphs to.

/// One row of the expression table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExpressionInfo {
    /// The `expression_select` value, 0 to 6.
    pub value: u8,
    /// The name (`joy`, `sadness`, ...; `neutral` for 0).
    pub name: &'static str,
    /// How the face looks (our paraphrase of the standard's description).
    pub description: &'static str,
    /// The keyframe alias Xface 1.0 morphs to for this value.
    pub xface_alias: &'static str,
}

/// The largest `expression_select` value.
pub const MAX_EXPRESSION: u8 = 6;

/// The largest `expression_intensity` value.
pub const MAX_EXPRESSION_INTENSITY: u8 = 63;

const fn e(
    value: u8,
    name: &'static str,
    description: &'static str,
    xface_alias: &'static str,
) -> ExpressionInfo {
    ExpressionInfo {
        value,
        name,
        description,
        xface_alias,
    }
}

/// The expression table, indexed by `expression_select`. ISO/IEC 14496-2 Annex C.
#[rustfmt::skip]
pub static EXPRESSIONS: [ExpressionInfo; 7] = [
    e(0, "neutral", "relaxed face, lips in contact, eyelids tangent to the iris", "Rest"),
    e(1, "joy", "brows relaxed; mouth open, corners pulled back toward the ears", "SmileClosed"),
    e(2, "sadness", "inner brows bent upward; eyes slightly closed; mouth relaxed", "Sad"),
    e(3, "anger", "inner brows pulled down and together; eyes wide; lips pressed together or opened to show the teeth", "Anger"),
    e(4, "fear", "brows raised and pulled together, inner brows bent up; eyes tense and alert", "Fear"),
    e(5, "disgust", "brows and lids relaxed; upper lip raised and curled, often asymmetrically", "Disgust"),
    e(6, "surprise", "brows raised; upper lids wide open, lower lids relaxed; jaw opened", "Surprise"),
];

/// An `expression_select` value: the neutral face or one of the six primary expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
#[repr(u8)]
pub enum ExpressionId {
    /// 0, the neutral face.
    #[default]
    Neutral = 0,
    /// 1, joy.
    Joy = 1,
    /// 2, sadness.
    Sadness = 2,
    /// 3, anger.
    Anger = 3,
    /// 4, fear.
    Fear = 4,
    /// 5, disgust.
    Disgust = 5,
    /// 6, surprise.
    Surprise = 6,
}

impl ExpressionId {
    /// All seven, in `expression_select` order (neutral first).
    pub const ALL: [ExpressionId; 7] = [
        ExpressionId::Neutral,
        ExpressionId::Joy,
        ExpressionId::Sadness,
        ExpressionId::Anger,
        ExpressionId::Fear,
        ExpressionId::Disgust,
        ExpressionId::Surprise,
    ];

    /// The expression with this `expression_select` value, or `None` past 6.
    pub const fn from_value(value: u8) -> Option<ExpressionId> {
        if (value as usize) < Self::ALL.len() {
            Some(Self::ALL[value as usize])
        } else {
            None
        }
    }

    /// The `expression_select` value, 0 to 6.
    pub const fn value(self) -> u8 {
        self as u8
    }

    /// This expression's row of the table.
    pub fn info(self) -> &'static ExpressionInfo {
        &EXPRESSIONS[usize::from(self.value())]
    }

    /// Its name: `neutral`, `joy`, ... `surprise`.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Looks an expression up by name, as [`expression_by_name`] does.
    pub fn from_name(name: &str) -> Option<ExpressionId> {
        expression_by_name(name).and_then(|e| ExpressionId::from_value(e.value))
    }
}

/// Looks an expression up by its `expression_select` value.
pub fn expression(value: u8) -> Option<&'static ExpressionInfo> {
    EXPRESSIONS.get(usize::from(value))
}

/// Looks an expression up by name; `sad` is accepted for `sadness`. Case-insensitive.
pub fn expression_by_name(name: &str) -> Option<&'static ExpressionInfo> {
    let name = name.trim();
    if name.eq_ignore_ascii_case("sad") {
        return expression(2);
    }
    EXPRESSIONS
        .iter()
        .find(|e| e.name.eq_ignore_ascii_case(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_expressions_plus_neutral() {
        assert_eq!(EXPRESSIONS.len(), 1 + 6);
        for (i, row) in EXPRESSIONS.iter().enumerate() {
            assert_eq!(usize::from(row.value), i);
        }
        assert_eq!(expression_by_name("Sad").map(|e| e.value), Some(2));
        assert_eq!(expression_by_name("surprise").map(|e| e.value), Some(6));
        assert_eq!(expression_by_name("boredom"), None);
        assert_eq!(expression(MAX_EXPRESSION + 1), None);
    }

    #[test]
    fn typed_ids_are_the_table_rows() {
        for (k, id) in ExpressionId::ALL.into_iter().enumerate() {
            assert_eq!(usize::from(id.value()), k);
            assert_eq!(ExpressionId::from_value(id.value()), Some(id));
            assert_eq!(ExpressionId::from_name(id.name()), Some(id));
        }
        assert_eq!(ExpressionId::from_value(MAX_EXPRESSION + 1), None);
        assert_eq!(ExpressionId::from_name("sad"), Some(ExpressionId::Sadness));
        assert_eq!(ExpressionId::default(), ExpressionId::Neutral);
    }
}
