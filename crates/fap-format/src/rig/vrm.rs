//! VRM 1.0 expression weights.

use super::arkit::{ArkitFrame, ArkitShape};
use super::visemes::{OculusViseme, VisemeTable, VrmVowel};
use crate::tables::expressions::ExpressionId;

/// The intensity of each of the six MPEG-4 expressions in a frame, indexed by
/// `ExpressionId::value() - 1` (joy, sadness, anger, fear, disgust, surprise), each in
/// [0, 1]. fap-blend gives them from a stream's expression layer.
pub type Emotions = [f32; 6];

macro_rules! expressions {
    ($($variant:ident => $name:literal, $what:literal;)*) => {
        /// A VRM 1.0 expression: the presets, then `fear` and `disgust`, which VRM has no
        /// preset for and which are written as custom expressions of those names.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum VrmExpression {
            $(#[doc = $what] $variant,)*
        }

        impl VrmExpression {
            /// All of them, presets first.
            pub const ALL: [VrmExpression; 19] = [$(VrmExpression::$variant,)*];

            /// The expression's name in a VRM file.
            pub const fn name(self) -> &'static str {
                match self {
                    $(VrmExpression::$variant => $name,)*
                }
            }
        }
    };
}

expressions! {
    Aa => "aa", "The vowel a.";
    Ih => "ih", "The vowel i.";
    Ou => "ou", "The vowel u.";
    Ee => "ee", "The vowel e.";
    Oh => "oh", "The vowel o.";
    Happy => "happy", "Joy.";
    Angry => "angry", "Anger.";
    Sad => "sad", "Sadness.";
    Relaxed => "relaxed", "Relaxed (no MPEG-4 expression: always 0 from a FAP stream).";
    Surprised => "surprised", "Surprise.";
    Blink => "blink", "Both eyes closed (the part both share).";
    BlinkLeft => "blinkLeft", "The left eye closed beyond `blink`.";
    BlinkRight => "blinkRight", "The right eye closed beyond `blink`.";
    LookUp => "lookUp", "The eyes turned up.";
    LookDown => "lookDown", "The eyes turned down.";
    LookLeft => "lookLeft", "The eyes turned to the face's left.";
    LookRight => "lookRight", "The eyes turned to the face's right.";
    Fear => "fear", "Fear (a custom expression).";
    Disgust => "disgust", "Disgust (a custom expression).";
}

impl VrmExpression {
    /// The place in [`VrmExpression::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// True for `fear` and `disgust`, which are custom expressions in VRM.
    pub const fn is_custom(self) -> bool {
        matches!(self, VrmExpression::Fear | VrmExpression::Disgust)
    }
}

/// One frame of VRM 1.0 expression weights, each in [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VrmFrame {
    /// The weights, by [`VrmExpression::index`].
    pub weights: [f32; 19],
}

impl VrmFrame {
    /// The VRM weights of a frame: the vowels from its Oculus weights (each Oculus viseme
    /// counts for the VRM vowel of its rows in `data/rig/visemes.tsv`), the emotions as
    /// given, blinks and gaze from its ARKit weights (`blink` is the closure both eyes
    /// share, `blinkLeft`/`blinkRight` the rest of each).
    pub fn new(
        oculus: &[f32; OculusViseme::COUNT],
        rig: &ArkitFrame,
        emotions: &Emotions,
    ) -> VrmFrame {
        let mut w = [0.0f32; 19];
        let table = VisemeTable::standard();
        for v in OculusViseme::ALL {
            let vowel = table
                .rows()
                .iter()
                .find(|r| r.oculus == *v)
                .and_then(|r| r.vrm);
            if let Some(vowel) = vowel {
                let slot = match vowel {
                    VrmVowel::Aa => VrmExpression::Aa,
                    VrmVowel::Ih => VrmExpression::Ih,
                    VrmVowel::Ou => VrmExpression::Ou,
                    VrmVowel::Ee => VrmExpression::Ee,
                    VrmVowel::Oh => VrmExpression::Oh,
                };
                w[slot.index()] += oculus[v.index()];
            }
        }
        let e = |id: ExpressionId| emotions[usize::from(id.value()) - 1].clamp(0.0, 1.0);
        w[VrmExpression::Happy.index()] = e(ExpressionId::Joy);
        w[VrmExpression::Sad.index()] = e(ExpressionId::Sadness);
        w[VrmExpression::Angry.index()] = e(ExpressionId::Anger);
        w[VrmExpression::Fear.index()] = e(ExpressionId::Fear);
        w[VrmExpression::Disgust.index()] = e(ExpressionId::Disgust);
        w[VrmExpression::Surprised.index()] = e(ExpressionId::Surprise);
        let (l, r) = (
            rig.weight(ArkitShape::EyeBlinkLeft),
            rig.weight(ArkitShape::EyeBlinkRight),
        );
        let both = l.min(r);
        w[VrmExpression::Blink.index()] = both;
        w[VrmExpression::BlinkLeft.index()] = l - both;
        w[VrmExpression::BlinkRight.index()] = r - both;
        let mean = |a: ArkitShape, b: ArkitShape| (rig.weight(a) + rig.weight(b)) / 2.0;
        w[VrmExpression::LookUp.index()] =
            mean(ArkitShape::EyeLookUpLeft, ArkitShape::EyeLookUpRight);
        w[VrmExpression::LookDown.index()] =
            mean(ArkitShape::EyeLookDownLeft, ArkitShape::EyeLookDownRight);
        w[VrmExpression::LookLeft.index()] =
            mean(ArkitShape::EyeLookOutLeft, ArkitShape::EyeLookInRight);
        w[VrmExpression::LookRight.index()] =
            mean(ArkitShape::EyeLookInLeft, ArkitShape::EyeLookOutRight);
        for x in &mut w {
            *x = x.clamp(0.0, 1.0);
        }
        VrmFrame { weights: w }
    }

    /// The weight of `e`.
    pub fn weight(&self, e: VrmExpression) -> f32 {
        self.weights[e.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vowels_emotions_and_blinks() {
        let mut oculus = [0.0; OculusViseme::COUNT];
        oculus[OculusViseme::Aa.index()] = 0.7;
        oculus[OculusViseme::Rr.index()] = 0.3;
        let mut rig = ArkitFrame::default();
        rig.set_weight(ArkitShape::EyeBlinkLeft, 1.0);
        rig.set_weight(ArkitShape::EyeBlinkRight, 0.4);
        let mut emotions = [0.0; 6];
        emotions[0] = 0.8;
        emotions[5] = 2.0;
        let v = VrmFrame::new(&oculus, &rig, &emotions);
        assert!((v.weight(VrmExpression::Aa) - 0.7).abs() < 1e-6);
        assert!(
            (v.weight(VrmExpression::Ee) - 0.3).abs() < 1e-6,
            "er counts as ee"
        );
        assert!((v.weight(VrmExpression::Happy) - 0.8).abs() < 1e-6);
        assert_eq!(v.weight(VrmExpression::Surprised), 1.0, "clamped");
        assert!((v.weight(VrmExpression::Blink) - 0.4).abs() < 1e-6);
        assert!((v.weight(VrmExpression::BlinkLeft) - 0.6).abs() < 1e-6);
        assert_eq!(v.weight(VrmExpression::BlinkRight), 0.0);
        assert_eq!(v.weight(VrmExpression::Relaxed), 0.0);
        assert!(VrmExpression::Fear.is_custom() && !VrmExpression::Happy.is_custom());
    }
}
