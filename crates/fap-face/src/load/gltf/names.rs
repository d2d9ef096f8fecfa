//! What a morph target's name (or a VRM expression's bind) says it is: an ARKit shape, an
//! Oculus viseme or a VRM expression.

use fap_format::rig::{ArkitShape, OculusViseme, VrmExpression};

/// A rig shape that drives morph targets: its place in one array of all the rigs' weights
/// (ARKit's 52, then the 15 Oculus visemes, then the 19 VRM expressions).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Shape {
    /// An ARKit blendshape.
    Arkit(ArkitShape),
    /// An Oculus viseme (`viseme_aa`).
    Oculus(OculusViseme),
    /// A VRM expression.
    Vrm(VrmExpression),
}

/// How many rig shapes there are in all.
pub const SHAPES: usize = ArkitShape::COUNT + OculusViseme::COUNT + VrmExpression::ALL.len();

impl Shape {
    /// The shape's place in the array of all weights.
    pub fn slot(self) -> usize {
        match self {
            Shape::Arkit(s) => s.index(),
            Shape::Oculus(v) => ArkitShape::COUNT + v.index(),
            Shape::Vrm(e) => ArkitShape::COUNT + OculusViseme::COUNT + e.index(),
        }
    }

    /// The name the rig gives it.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Arkit(s) => s.name(),
            Shape::Oculus(v) => v.target_name(),
            Shape::Vrm(e) => e.name(),
        }
    }

    /// The shape a morph target's name stands for: an ARKit name (any case, also after a
    /// `blendShape1.` prefix as Maya and Blender exports write it), an Oculus target name
    /// (`viseme_aa`), or a VRM 1.0 expression name (`happy`, `blinkLeft`).
    pub fn from_target_name(name: &str) -> Option<Shape> {
        let base = name.rsplit(['.', ':', '|']).next().unwrap_or(name).trim();
        if let Some(s) = ArkitShape::from_name(base) {
            return Some(Shape::Arkit(s));
        }
        if let Some(v) = OculusViseme::ALL
            .iter()
            .find(|v| v.target_name().eq_ignore_ascii_case(base))
        {
            return Some(Shape::Oculus(*v));
        }
        VrmExpression::ALL
            .iter()
            .find(|e| e.name().eq_ignore_ascii_case(base))
            .map(|e| Shape::Vrm(*e))
    }

    /// The VRM 1.0 expression of a VRM 0.x blend shape group's `presetName` (`a`, `joy`,
    /// `blink_l`...), or of a 1.0 name.
    pub fn from_vrm0_preset(preset: &str) -> Option<Shape> {
        let e = match preset.to_ascii_lowercase().as_str() {
            "a" => VrmExpression::Aa,
            "i" => VrmExpression::Ih,
            "u" => VrmExpression::Ou,
            "e" => VrmExpression::Ee,
            "o" => VrmExpression::Oh,
            "joy" => VrmExpression::Happy,
            "sorrow" => VrmExpression::Sad,
            "fun" => VrmExpression::Relaxed,
            "blink_l" => VrmExpression::BlinkLeft,
            "blink_r" => VrmExpression::BlinkRight,
            other => {
                return VrmExpression::ALL
                    .iter()
                    .find(|e| e.name().eq_ignore_ascii_case(other))
                    .map(|e| Shape::Vrm(*e));
            }
        };
        Some(Shape::Vrm(e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_the_three_rigs() {
        assert_eq!(
            Shape::from_target_name("jawOpen"),
            Some(Shape::Arkit(ArkitShape::JawOpen))
        );
        assert_eq!(
            Shape::from_target_name("blendShape1.JawOpen"),
            Some(Shape::Arkit(ArkitShape::JawOpen))
        );
        assert_eq!(
            Shape::from_target_name("viseme_aa"),
            Some(Shape::Oculus(OculusViseme::Aa))
        );
        assert_eq!(
            Shape::from_target_name("happy"),
            Some(Shape::Vrm(VrmExpression::Happy))
        );
        assert_eq!(Shape::from_target_name("Key 1"), None);
        assert_eq!(
            Shape::from_vrm0_preset("blink_l"),
            Some(Shape::Vrm(VrmExpression::BlinkLeft))
        );
        assert_eq!(
            Shape::from_vrm0_preset("sorrow"),
            Some(Shape::Vrm(VrmExpression::Sad))
        );
        // Every slot is distinct and inside the array.
        let mut slots: Vec<usize> = ArkitShape::ALL
            .iter()
            .map(|s| Shape::Arkit(*s).slot())
            .chain(OculusViseme::ALL.iter().map(|v| Shape::Oculus(*v).slot()))
            .chain(VrmExpression::ALL.iter().map(|e| Shape::Vrm(*e).slot()))
            .collect();
        slots.sort_unstable();
        slots.dedup();
        assert_eq!(slots.len(), SHAPES);
        assert!(slots.iter().all(|&s| s < SHAPES));
    }
}
