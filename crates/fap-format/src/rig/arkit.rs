//! Apple's 52 ARKit blendshapes, with the head and eye rotations of Live Link Face, and
//! their mapping to and from FAPs.

use std::sync::OnceLock;

use super::recipe::{RecipeError, Recipes};
use crate::fap::{FapMask, Frame};
use crate::tables::faps::FapId;

macro_rules! shapes {
    ($($variant:ident => $name:literal,)*) => {
        /// One of ARKit's 52 blendshapes (`ARFaceAnchor.BlendShapeLocation`), in the column
        /// order of Live Link Face's CSV. "Left" is the face's own left, as in FAP names.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[allow(missing_docs)]
        pub enum ArkitShape {
            $($variant,)*
        }

        impl ArkitShape {
            /// All 52, in Live Link Face's column order.
            pub const ALL: [ArkitShape; 52] = [$(ArkitShape::$variant,)*];

            /// Apple's name, as three.js, glTF avatars and ARKit spell it (`jawOpen`).
            pub const fn name(self) -> &'static str {
                match self {
                    $(ArkitShape::$variant => $name,)*
                }
            }

            /// Live Link Face's column name (`JawOpen`).
            pub const fn live_link_name(self) -> &'static str {
                match self {
                    $(ArkitShape::$variant => stringify!($variant),)*
                }
            }
        }
    };
}

shapes! {
    EyeBlinkLeft => "eyeBlinkLeft",
    EyeLookDownLeft => "eyeLookDownLeft",
    EyeLookInLeft => "eyeLookInLeft",
    EyeLookOutLeft => "eyeLookOutLeft",
    EyeLookUpLeft => "eyeLookUpLeft",
    EyeSquintLeft => "eyeSquintLeft",
    EyeWideLeft => "eyeWideLeft",
    EyeBlinkRight => "eyeBlinkRight",
    EyeLookDownRight => "eyeLookDownRight",
    EyeLookInRight => "eyeLookInRight",
    EyeLookOutRight => "eyeLookOutRight",
    EyeLookUpRight => "eyeLookUpRight",
    EyeSquintRight => "eyeSquintRight",
    EyeWideRight => "eyeWideRight",
    JawForward => "jawForward",
    JawRight => "jawRight",
    JawLeft => "jawLeft",
    JawOpen => "jawOpen",
    MouthClose => "mouthClose",
    MouthFunnel => "mouthFunnel",
    MouthPucker => "mouthPucker",
    MouthRight => "mouthRight",
    MouthLeft => "mouthLeft",
    MouthSmileLeft => "mouthSmileLeft",
    MouthSmileRight => "mouthSmileRight",
    MouthFrownLeft => "mouthFrownLeft",
    MouthFrownRight => "mouthFrownRight",
    MouthDimpleLeft => "mouthDimpleLeft",
    MouthDimpleRight => "mouthDimpleRight",
    MouthStretchLeft => "mouthStretchLeft",
    MouthStretchRight => "mouthStretchRight",
    MouthRollLower => "mouthRollLower",
    MouthRollUpper => "mouthRollUpper",
    MouthShrugLower => "mouthShrugLower",
    MouthShrugUpper => "mouthShrugUpper",
    MouthPressLeft => "mouthPressLeft",
    MouthPressRight => "mouthPressRight",
    MouthLowerDownLeft => "mouthLowerDownLeft",
    MouthLowerDownRight => "mouthLowerDownRight",
    MouthUpperUpLeft => "mouthUpperUpLeft",
    MouthUpperUpRight => "mouthUpperUpRight",
    BrowDownLeft => "browDownLeft",
    BrowDownRight => "browDownRight",
    BrowInnerUp => "browInnerUp",
    BrowOuterUpLeft => "browOuterUpLeft",
    BrowOuterUpRight => "browOuterUpRight",
    CheekPuff => "cheekPuff",
    CheekSquintLeft => "cheekSquintLeft",
    CheekSquintRight => "cheekSquintRight",
    NoseSneerLeft => "noseSneerLeft",
    NoseSneerRight => "noseSneerRight",
    TongueOut => "tongueOut",
}

impl ArkitShape {
    /// The number of shapes.
    pub const COUNT: usize = 52;

    /// The shape's place in [`ArkitShape::ALL`] and in [`ArkitFrame::weights`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The shape named `name`, in Apple's spelling or Live Link Face's, ignoring case
    /// (`jawOpen`, `JawOpen`, `jawopen`).
    pub fn from_name(name: &str) -> Option<ArkitShape> {
        ArkitShape::ALL
            .into_iter()
            .find(|s| s.name().eq_ignore_ascii_case(name))
    }
}

/// A rotation as Live Link Face writes it: yaw, pitch and roll, each as a fraction of a
/// quarter turn (1 is 90°), with the signs of the matching FAPs (yaw to the face's left,
/// pitch down, roll to the face's right).
pub type Rotation = [f32; 3];

/// How many radians a rotation value of 1 stands for.
pub const ROTATION_UNIT_RAD: f32 = std::f32::consts::FRAC_PI_2;

/// One frame of an ARKit rig: the 52 weights in [0, 1], the head's rotation and each eye's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArkitFrame {
    /// The weights, by [`ArkitShape::index`].
    pub weights: [f32; ArkitShape::COUNT],
    /// The head (FAPs 49, 48 and 50).
    pub head: Rotation,
    /// The left eye (FAPs 23 and 25; no roll).
    pub left_eye: Rotation,
    /// The right eye (FAPs 24 and 26; no roll).
    pub right_eye: Rotation,
}

impl Default for ArkitFrame {
    fn default() -> Self {
        ArkitFrame {
            weights: [0.0; ArkitShape::COUNT],
            head: [0.0; 3],
            left_eye: [0.0; 3],
            right_eye: [0.0; 3],
        }
    }
}

impl ArkitFrame {
    /// The weight of `shape`.
    pub fn weight(&self, shape: ArkitShape) -> f32 {
        self.weights[shape.index()]
    }

    /// Sets the weight of `shape`.
    pub fn set_weight(&mut self, shape: ArkitShape, weight: f32) {
        self.weights[shape.index()] = weight;
    }
}

/// The rotation FAPs of the head and eyes: `(fap, rotation, component)`.
const ROTATIONS: [(u8, Part, usize); 7] = [
    (49, Part::Head, 0),
    (48, Part::Head, 1),
    (50, Part::Head, 2),
    (23, Part::LeftEye, 0),
    (25, Part::LeftEye, 1),
    (24, Part::RightEye, 0),
    (26, Part::RightEye, 1),
];

#[derive(Clone, Copy)]
enum Part {
    Head,
    LeftEye,
    RightEye,
}

impl Part {
    fn of(self, frame: &mut ArkitFrame) -> &mut Rotation {
        match self {
            Part::Head => &mut frame.head,
            Part::LeftEye => &mut frame.left_eye,
            Part::RightEye => &mut frame.right_eye,
        }
    }
}

/// FAP angle units (1e-5 rad) per rotation value of 1.
fn au_per_unit() -> f32 {
    ROTATION_UNIT_RAD / crate::tables::fapu::ANGLE_UNIT_RAD
}

/// The mapping between FAPs and ARKit weights: `data/rig/arkit.tsv`, a recipe of FAP values
/// for each shape (written up in `docs/rigs.md`).
#[derive(Debug)]
pub struct ArkitMap {
    recipes: Recipes,
    /// The FAPs a recipe or a rotation moves: what [`ArkitMap::to_fap`] writes.
    expressible: FapMask,
}

/// The table the crate ships.
pub const ARKIT_TABLE: &str = include_str!("../../data/rig/arkit.tsv");

impl ArkitMap {
    /// The shipped mapping, parsed once.
    pub fn standard() -> &'static ArkitMap {
        static MAP: OnceLock<ArkitMap> = OnceLock::new();
        MAP.get_or_init(|| {
            // The shipped table is checked by the tests; it cannot fail to load.
            ArkitMap::from_table(ARKIT_TABLE).unwrap_or_else(|e| panic!("data/rig/arkit.tsv: {e}"))
        })
    }

    /// A mapping from a table in the shape of `data/rig/arkit.tsv`.
    ///
    /// # Errors
    /// The table is malformed, names a shape ARKit does not have, or leaves one out.
    pub fn from_table(text: &str) -> Result<ArkitMap, RecipeError> {
        let names: Vec<&str> = ArkitShape::ALL.iter().map(|s| s.name()).collect();
        let recipes = Recipes::parse(text, &names)?;
        let mut expressible = FapMask::EMPTY;
        for f in FapId::low_level() {
            if recipes.touches(f) || ROTATIONS.iter().any(|r| r.0 == f.number()) {
                expressible.insert(f);
            }
        }
        Ok(ArkitMap {
            recipes,
            expressible,
        })
    }

    /// The rig weights of a FAP frame. FAPs the frame does not hold count as 0, except that
    /// an absent inner- or outer-lip FAP takes its present counterpart's value (the
    /// standard's rule). Head and eye rotations go to [`ArkitFrame::head`] and the eyes;
    /// the eye rotations also give the `eyeLook*` weights.
    pub fn to_arkit(&self, frame: &Frame) -> ArkitFrame {
        self.to_arkit_with(frame, &mut self.recipes.hints())
    }

    /// A reader of consecutive frames: the same weights as [`ArkitMap::to_arkit`], found
    /// faster where each frame is like the one before.
    pub fn reader(&self) -> ArkitReader<'_> {
        ArkitReader {
            map: self,
            hints: self.recipes.hints(),
        }
    }

    fn to_arkit_with(&self, frame: &Frame, hints: &mut [u16]) -> ArkitFrame {
        let mut values = [0.0f32; FapId::COUNT];
        for (fap, v) in frame.low_level() {
            values[fap.index()] = v;
        }
        for &(inner, outer) in &crate::tables::groups::INNER_OUTER_PAIRS {
            let (i, o) = (usize::from(inner) - 1, usize::from(outer) - 1);
            let (has_i, has_o) = (present(frame, inner), present(frame, outer));
            if has_i && !has_o {
                values[o] = values[i];
            } else if has_o && !has_i {
                values[i] = values[o];
            }
        }
        let mut out = ArkitFrame::default();
        let unit = au_per_unit();
        for (fap, part, k) in ROTATIONS {
            let v = values[usize::from(fap) - 1];
            part.of(&mut out)[k] = v / unit;
        }
        self.recipes
            .solve_with(&mut values, &mut out.weights, hints);
        out
    }

    /// The FAP frame (numbered `number`) that a rig frame stands for: every shape's recipe
    /// times its weight, the head's rotation on FAPs 48-50, and the eyes' on 23-26 (from
    /// the eye rotations when any is non-zero, else from the `eyeLook*` weights). The frame
    /// holds every FAP that a recipe or rotation can move, at 0 where nothing moves it.
    pub fn to_fap(&self, rig: &ArkitFrame, number: u32) -> Frame {
        let mut values = [0.0f32; FapId::COUNT];
        self.recipes.compose(&rig.weights, &mut values);
        let eyes_given = rig.left_eye.iter().chain(&rig.right_eye).any(|v| *v != 0.0);
        let unit = au_per_unit();
        let mut rotation = |fap: u8, v: f32| values[usize::from(fap) - 1] = v * unit;
        rotation(49, rig.head[0]);
        rotation(48, rig.head[1]);
        rotation(50, rig.head[2]);
        if eyes_given {
            rotation(23, rig.left_eye[0]);
            rotation(25, rig.left_eye[1]);
            rotation(24, rig.right_eye[0]);
            rotation(26, rig.right_eye[1]);
        }
        let mut frame = Frame::new(number);
        for fap in self.expressible() {
            frame.put(fap, values[fap.index()] + 0.0);
        }
        frame
    }

    /// The FAPs this mapping can move: those of every recipe, and the rotations.
    pub fn expressible(&self) -> impl Iterator<Item = FapId> + '_ {
        self.expressible.iter()
    }

    /// The FAPs this mapping reads a weight from (a primary FAP of some shape), and the
    /// rotations: what a FAP -> ARKit -> FAP round trip can keep.
    pub fn readable(&self) -> impl Iterator<Item = FapId> + '_ {
        let rotations: Vec<u8> = ROTATIONS.iter().map(|r| r.0).collect();
        FapId::low_level()
            .filter(move |f| self.recipes.reads(*f) || rotations.contains(&f.number()))
    }

    /// The recipe of `shape`: the FAP values a weight of 1 stands for.
    pub fn recipe(&self, shape: ArkitShape) -> Vec<(FapId, f32)> {
        self.recipes.recipe(shape.index())
    }
}

/// Reads consecutive frames into ARKit weights ([`ArkitMap::reader`]).
#[derive(Debug)]
pub struct ArkitReader<'a> {
    map: &'a ArkitMap,
    hints: Vec<u16>,
}

impl ArkitReader<'_> {
    /// The rig weights of a frame, as [`ArkitMap::to_arkit`] gives them.
    pub fn read(&mut self, frame: &Frame) -> ArkitFrame {
        self.map.to_arkit_with(frame, &mut self.hints)
    }
}

fn present(frame: &Frame, n: u8) -> bool {
    FapId::new(n).is_some_and(|f| frame.contains(f))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(values: &[(u8, f32)]) -> Frame {
        let mut f = Frame::new(0);
        for &(n, v) in values {
            f.set(FapId::new(n).expect("a FAP"), v).expect("low level");
        }
        f
    }

    #[test]
    fn names_are_apples_and_live_links() {
        assert_eq!(ArkitShape::JawOpen.name(), "jawOpen");
        assert_eq!(ArkitShape::JawOpen.live_link_name(), "JawOpen");
        assert_eq!(
            ArkitShape::from_name("MOUTHSMILELEFT"),
            Some(ArkitShape::MouthSmileLeft)
        );
        assert_eq!(ArkitShape::from_name("jawOpne"), None);
        for (i, s) in ArkitShape::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
            let mut chars = s.name().chars();
            let first = chars.next().expect("a name").to_ascii_uppercase();
            assert_eq!(format!("{first}{}", chars.as_str()), s.live_link_name());
        }
    }

    #[test]
    fn every_shape_has_a_recipe_and_left_mirrors_right() {
        let map = ArkitMap::standard();
        for s in ArkitShape::ALL {
            assert!(!map.recipe(s).is_empty(), "{}", s.name());
        }
        let mirror = |n: u8| {
            crate::tables::groups::LEFT_RIGHT_PAIRS
                .iter()
                .find_map(|&(l, r)| (l == n).then_some(r).or((r == n).then_some(l)))
                .unwrap_or(n)
        };
        for s in ArkitShape::ALL {
            let Some(base) = s.name().strip_suffix("Left") else {
                continue;
            };
            let right = ArkitShape::from_name(&format!("{base}Right")).expect("a pair");
            let mut mirrored: Vec<(u8, f32)> = map
                .recipe(s)
                .iter()
                .map(|(f, v)| (mirror(f.number()), *v))
                .collect();
            let mut theirs: Vec<(u8, f32)> = map
                .recipe(right)
                .iter()
                .map(|(f, v)| (f.number(), *v))
                .collect();
            if matches!(s, ArkitShape::JawLeft | ArkitShape::MouthLeft) {
                continue;
            }
            if matches!(s, ArkitShape::EyeLookInLeft | ArkitShape::EyeLookOutLeft) {
                // Yaw is positive to the face's left for both eyes.
                for m in &mut mirrored {
                    m.1 = -m.1;
                }
            }
            mirrored.sort_by_key(|m| m.0);
            theirs.sort_by_key(|m| m.0);
            assert_eq!(mirrored, theirs, "{}", s.name());
        }
    }

    #[test]
    fn a_jaw_of_1024_mns_is_jaw_open_1() {
        let map = ArkitMap::standard();
        let rig = map.to_arkit(&frame(&[(3, 512.0)]));
        assert!((rig.weight(ArkitShape::JawOpen) - 0.5).abs() < 1e-6);
        assert_eq!(rig.weights.iter().filter(|w| **w > 0.0).count(), 1);
    }

    #[test]
    fn a_blink_is_a_blink_and_a_squint_a_squint() {
        let map = ArkitMap::standard();
        let blink = map.to_arkit(&frame(&[(19, 1150.0), (21, 120.0)]));
        assert!((blink.weight(ArkitShape::EyeBlinkLeft) - 1.0).abs() < 1e-4);
        assert!(blink.weight(ArkitShape::EyeSquintLeft) < 1e-4);
        assert_eq!(blink.weight(ArkitShape::EyeBlinkRight), 0.0);
        let squint = map.to_arkit(&frame(&[(20, 65.0), (22, 325.0)]));
        assert!((squint.weight(ArkitShape::EyeSquintRight) - 0.5).abs() < 1e-4);
        assert!(squint.weight(ArkitShape::EyeBlinkRight) < 1e-4);
    }

    #[test]
    fn sadness_brows_decompose_into_inner_up_and_down() {
        // AU1 + AU4 summed, as a linear blend would give them.
        let map = ArkitMap::standard();
        let au1 = [
            (31, 370.0),
            (32, 370.0),
            (33, 250.0),
            (34, 250.0),
            (35, 50.0),
            (36, 50.0),
        ];
        let au4 = [
            (31, -195.0),
            (32, -195.0),
            (33, -195.0),
            (34, -195.0),
            (37, 150.0),
            (38, 150.0),
        ];
        let mut values: Vec<(u8, f32)> = Vec::new();
        for n in 31..=38u8 {
            let v: f32 = au1
                .iter()
                .chain(&au4)
                .filter(|p| p.0 == n)
                .map(|p| p.1)
                .sum();
            values.push((n, v));
        }
        let rig = map.to_arkit(&frame(&values));
        assert!((rig.weight(ArkitShape::BrowInnerUp) - 1.0).abs() < 1e-3);
        assert!((rig.weight(ArkitShape::BrowDownLeft) - 1.0).abs() < 1e-3);
        assert!((rig.weight(ArkitShape::BrowDownRight) - 1.0).abs() < 1e-3);
        assert!(rig.weight(ArkitShape::BrowOuterUpLeft) < 1e-3);
    }

    #[test]
    fn rotations_go_to_the_head_and_eyes_and_back() {
        let map = ArkitMap::standard();
        let quarter = au_per_unit();
        let f = frame(&[
            (48, 0.1 * quarter),
            (49, -0.2 * quarter),
            (23, 0.25 * quarter),
        ]);
        let rig = map.to_arkit(&f);
        assert!((rig.head[0] + 0.2).abs() < 1e-6 && (rig.head[1] - 0.1).abs() < 1e-6);
        assert!((rig.left_eye[0] - 0.25).abs() < 1e-6);
        assert!(rig.weight(ArkitShape::EyeLookOutLeft) > 0.0);
        let back = map.to_fap(&rig, 7);
        assert_eq!(back.number, 7);
        let get = |n| back.get(FapId::new(n).expect("a FAP")).expect("present");
        assert!((get(48) - f.value_or_zero(FapId::new(48).expect("48"))).abs() < 1.0);
        assert!((get(23) - 0.25 * quarter).abs() < 1.0);
    }

    #[test]
    fn the_outer_lip_stands_in_for_a_missing_inner_lip() {
        let map = ArkitMap::standard();
        let rig = map.to_arkit(&frame(&[(59, 300.0), (60, 300.0)]));
        assert!((rig.weight(ArkitShape::MouthSmileLeft) - 1.0).abs() < 1e-4);
    }
}
