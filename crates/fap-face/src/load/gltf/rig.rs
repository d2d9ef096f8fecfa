//! [`MorphRig`]: FAP frames into the morph-target weights, head and eye turns of a glTF
//! head.

use std::sync::Arc;

use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::rig::{
    ArkitMap, ArkitReader, ArkitShape, Emotions, OculusViseme, VisemeTable, VrmExpression, VrmFrame,
};
use fap_format::tables::fapu::ANGLE_UNIT_RAD;
use glam::{Mat3, Mat4, Vec3};

use super::Head;
use super::names::{SHAPES, Shape};
use crate::deform::{turn, yaw_pitch_roll};

/// Reads the six MPEG-4 expressions' intensities from a frame (for VRM's `happy`, `sad`...
/// expressions), as `fap_blend::emotion::ExpressionReader` does.
pub type EmotionReader = Arc<dyn Fn(&Frame) -> Emotions + Send + Sync>;

/// Which rig drives the head's mouth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// ARKit blendshapes (the head has `jawOpen`).
    Arkit,
    /// Oculus visemes.
    Oculus,
    /// VRM expressions.
    Vrm,
}

impl Family {
    /// The rig's name as users know it.
    pub fn name(self) -> &'static str {
        match self {
            Family::Arkit => "ARKit blendshapes",
            Family::Oculus => "Oculus visemes",
            Family::Vrm => "VRM expressions",
        }
    }
}

/// A morph target as the rig plays it.
#[derive(Clone, Debug)]
struct Played {
    /// `(slot, weight)`: the rig weights that move it.
    slots: Vec<(usize, f32)>,
    indices: Vec<u32>,
    deltas: Vec<[f32; 3]>,
}

/// Turns FAP frames into a glTF head's poses.
///
/// Each frame is read through `fap_format::rig`: FAP -> ARKit weights
/// ([`ArkitMap::reader`]), the Oculus weights ([`VisemeTable::oculus_weights`]) and VRM's
/// ([`VrmFrame::new`]). Which of them move the head's targets:
/// - ARKit-named targets always;
/// - Oculus visemes only when the head has no `jawOpen` (heads with both, as Ready Player
///   Me's, would open the mouth twice);
/// - VRM expressions only when the head has no ARKit target, and VRM's vowels only when it
///   has no Oculus viseme either.
///
/// A target moves by its displacements times the sum of its drivers' weights. The eyes
/// (meshes under eye nodes) turn by FAPs 23-26 about their pivots; when they do, the
/// `eyeLook*` and VRM `look*` targets are left still, so that the gaze is not doubled.
/// Then everything turns by the head's FAPs 48-50 about the head's pivot, in the
/// standard's directions (yaw to the face's left, pitch down, roll to its right).
pub struct MorphRig {
    meshes: Vec<Vec<Played>>,
    eye_of_mesh: Vec<Option<usize>>,
    eye_pivots: [[f32; 3]; 2],
    head_pivot: [f32; 3],
    driven: [bool; SHAPES],
    present: [bool; SHAPES],
    family: Family,
    uses_visemes: bool,
    uses_vrm: bool,
    reader: ArkitReader<'static>,
    emotions: Option<EmotionReader>,
    weights: [f32; SHAPES],
    head_turn: Option<Mat3>,
    eye_turns: [Option<Mat3>; 2],
}

impl Clone for MorphRig {
    fn clone(&self) -> Self {
        MorphRig {
            meshes: self.meshes.clone(),
            eye_of_mesh: self.eye_of_mesh.clone(),
            eye_pivots: self.eye_pivots,
            head_pivot: self.head_pivot,
            driven: self.driven,
            present: self.present,
            family: self.family,
            uses_visemes: self.uses_visemes,
            uses_vrm: self.uses_vrm,
            // The reader's hints only make reading faster: a fresh one gives the same
            // weights.
            reader: ArkitMap::standard().reader(),
            emotions: self.emotions.clone(),
            weights: self.weights,
            head_turn: self.head_turn,
            eye_turns: self.eye_turns,
        }
    }
}

impl std::fmt::Debug for MorphRig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MorphRig")
            .field("family", &self.family)
            .field("meshes", &self.meshes.len())
            .field("head_pivot", &self.head_pivot)
            .finish_non_exhaustive()
    }
}

fn slot_of(s: ArkitShape) -> usize {
    Shape::Arkit(s).slot()
}

const EYE_LOOKS: [ArkitShape; 8] = [
    ArkitShape::EyeLookDownLeft,
    ArkitShape::EyeLookInLeft,
    ArkitShape::EyeLookOutLeft,
    ArkitShape::EyeLookUpLeft,
    ArkitShape::EyeLookDownRight,
    ArkitShape::EyeLookInRight,
    ArkitShape::EyeLookOutRight,
    ArkitShape::EyeLookUpRight,
];

const VRM_LOOKS: [VrmExpression; 4] = [
    VrmExpression::LookUp,
    VrmExpression::LookDown,
    VrmExpression::LookLeft,
    VrmExpression::LookRight,
];

const VRM_VOWELS: [VrmExpression; 5] = [
    VrmExpression::Aa,
    VrmExpression::Ih,
    VrmExpression::Ou,
    VrmExpression::Ee,
    VrmExpression::Oh,
];

impl MorphRig {
    /// The rig of a loaded head, taking the targets' displacements out of it (its
    /// `targets` keep their names and drivers).
    pub(crate) fn take(head: &mut Head) -> MorphRig {
        let mut present = [false; SHAPES];
        for t in head.targets.iter().flatten() {
            for (s, _) in &t.drivers {
                present[s.slot()] = true;
            }
        }
        let any = |r: std::ops::Range<usize>| present[r].iter().any(|p| *p);
        let arkit = 0..ArkitShape::COUNT;
        let oculus = ArkitShape::COUNT..ArkitShape::COUNT + OculusViseme::COUNT;
        let vrm = oculus.end..SHAPES;
        let has_arkit = any(arkit.clone());
        let has_jaw = present[slot_of(ArkitShape::JawOpen)];
        let has_oculus = any(oculus.clone());
        let mut driven = [false; SHAPES];
        for i in arkit {
            driven[i] = present[i];
        }
        for i in oculus {
            driven[i] = present[i] && !has_jaw;
        }
        for i in vrm {
            driven[i] = present[i] && !has_arkit;
        }
        if has_oculus {
            for v in VRM_VOWELS {
                driven[Shape::Vrm(v).slot()] = false;
            }
        }
        let eyes_turn = [!head.eyes[0].is_empty(), !head.eyes[1].is_empty()];
        if eyes_turn[0] || eyes_turn[1] {
            for s in EYE_LOOKS {
                driven[slot_of(s)] = false;
            }
            for e in VRM_LOOKS {
                driven[Shape::Vrm(e).slot()] = false;
            }
        }
        let family = if has_jaw || (has_arkit && !has_oculus) {
            Family::Arkit
        } else if has_oculus {
            Family::Oculus
        } else {
            Family::Vrm
        };
        let meshes = head
            .targets
            .iter_mut()
            .map(|targets| {
                targets
                    .iter_mut()
                    .filter_map(|t| {
                        let slots: Vec<(usize, f32)> = t
                            .drivers
                            .iter()
                            .map(|(s, w)| (s.slot(), *w))
                            .filter(|(s, _)| driven[*s])
                            .collect();
                        (!slots.is_empty() && !t.indices.is_empty()).then(|| Played {
                            slots,
                            indices: std::mem::take(&mut t.indices),
                            deltas: std::mem::take(&mut t.deltas),
                        })
                    })
                    .collect()
            })
            .collect();
        let mut eye_of_mesh = vec![None; head.meshes.len()];
        for (side, list) in head.eyes.iter().enumerate() {
            for &m in list {
                if let Some(e) = eye_of_mesh.get_mut(m) {
                    *e = Some(side);
                }
            }
        }
        let uses_visemes = driven[ArkitShape::COUNT..ArkitShape::COUNT + OculusViseme::COUNT]
            .iter()
            .any(|d| *d);
        let uses_vrm = driven[ArkitShape::COUNT + OculusViseme::COUNT..]
            .iter()
            .any(|d| *d);
        MorphRig {
            meshes,
            eye_of_mesh,
            eye_pivots: [
                head.eye_pivots[0].unwrap_or(head.head_pivot),
                head.eye_pivots[1].unwrap_or(head.head_pivot),
            ],
            head_pivot: head.head_pivot,
            driven,
            present,
            family,
            uses_visemes,
            uses_vrm,
            reader: ArkitMap::standard().reader(),
            emotions: None,
            weights: [0.0; SHAPES],
            head_turn: None,
            eye_turns: [None, None],
        }
    }

    /// The same rig reading VRM's emotion expressions with `reader` (without one they stay
    /// at 0).
    #[must_use]
    pub fn with_emotions(mut self, reader: EmotionReader) -> MorphRig {
        self.emotions = Some(reader);
        self
    }

    /// The rig that drives the mouth.
    pub fn family(&self) -> Family {
        self.family
    }

    /// The shapes of the driving rig the head has no target for: the ARKit shapes of an
    /// ARKit head, the Oculus visemes of a viseme head, the VRM expressions of a VRM head.
    pub fn missing(&self) -> Vec<Shape> {
        let all: Vec<Shape> = match self.family {
            Family::Arkit => ArkitShape::ALL.iter().map(|s| Shape::Arkit(*s)).collect(),
            Family::Oculus => OculusViseme::ALL
                .iter()
                .map(|v| Shape::Oculus(*v))
                .collect(),
            Family::Vrm => VrmExpression::ALL.iter().map(|e| Shape::Vrm(*e)).collect(),
        };
        all.into_iter()
            .filter(|s| !self.present[s.slot()])
            .collect()
    }

    /// The weight of a rig shape in the last frame read (0 for shapes that drive nothing).
    pub fn weight(&self, shape: Shape) -> f32 {
        self.weights[shape.slot()]
    }

    /// True if `shape` moves some target of the head (false for shapes the head lacks and
    /// for those another rig stands in for, as the `eyeLook*` shapes when the eyes turn).
    pub fn drives(&self, shape: Shape) -> bool {
        self.driven[shape.slot()]
    }

    /// The turns of the frame last [`MorphRig::read`] as world transforms: the head's
    /// about its pivot, and each eye's about its own (applied before the head's).
    pub(crate) fn turns(&self) -> (Mat4, [Mat4; 2]) {
        let about = |m: Option<Mat3>, pivot: [f32; 3]| {
            m.map_or(Mat4::IDENTITY, |m| {
                let p = Vec3::from(pivot);
                Mat4::from_translation(p) * Mat4::from_mat3(m) * Mat4::from_translation(-p)
            })
        };
        (
            about(self.head_turn, self.head_pivot),
            [0, 1].map(|k| about(self.eye_turns[k], self.eye_pivots[k])),
        )
    }

    /// Reads a frame: the rig weights and the turns that [`MorphRig::apply`] then uses for
    /// every mesh.
    pub fn read(&mut self, frame: &Frame) {
        let arkit = self.reader.read(frame);
        self.weights = [0.0; SHAPES];
        self.weights[..ArkitShape::COUNT].copy_from_slice(&arkit.weights);
        if self.uses_visemes || self.uses_vrm {
            let oculus = VisemeTable::standard().oculus_weights(frame);
            self.weights[ArkitShape::COUNT..ArkitShape::COUNT + OculusViseme::COUNT]
                .copy_from_slice(&oculus);
            if self.uses_vrm {
                let emotions = self.emotions.as_ref().map_or([0.0; 6], |r| r(frame));
                let vrm = VrmFrame::new(&oculus, &arkit, &emotions);
                self.weights[ArkitShape::COUNT + OculusViseme::COUNT..]
                    .copy_from_slice(&vrm.weights);
            }
        }
        for (w, d) in self.weights.iter_mut().zip(&self.driven) {
            if !*d || !w.is_finite() {
                *w = 0.0;
            }
        }
        // In radians, as the deformer takes them: 0 when not finite, within ±π.
        let angle = |f: FapId| {
            let v = frame.value_or_zero(f) * ANGLE_UNIT_RAD;
            if v.is_finite() {
                v.clamp(-std::f32::consts::PI, std::f32::consts::PI)
            } else {
                0.0
            }
        };
        let turn_of = |yaw: f32, pitch: f32, roll: f32| {
            (yaw != 0.0 || pitch != 0.0 || roll != 0.0).then(|| yaw_pitch_roll(yaw, pitch, roll))
        };
        let (yaw, pitch, roll) = crate::deform::head_angles(angle);
        self.head_turn = turn_of(yaw, pitch, roll);
        self.eye_turns = [0, 1].map(|k| {
            let (yaw, pitch) = crate::deform::eye_angles(angle, k);
            turn_of(yaw, pitch, 0.0)
        });
    }

    /// Poses mesh `mesh` for the frame last [`MorphRig::read`]: `rest` (its rest positions)
    /// moved by its targets, eyes and head, into `out` (resized to fit).
    pub fn apply(&self, mesh: usize, rest: &[[f32; 3]], out: &mut Vec<[f32; 3]>) {
        out.clear();
        out.extend_from_slice(rest);
        for t in self.meshes.get(mesh).map_or(&[][..], Vec::as_slice) {
            let w: f32 = t.slots.iter().map(|(s, k)| self.weights[*s] * k).sum();
            if w == 0.0 {
                continue;
            }
            for (&i, d) in t.indices.iter().zip(&t.deltas) {
                if let Some(p) = out.get_mut(i as usize) {
                    *p = (Vec3::from(*p) + w * Vec3::from(*d)).to_array();
                }
            }
        }
        if let Some(side) = self.eye_of_mesh.get(mesh).copied().flatten()
            && let Some(m) = self.eye_turns[side]
        {
            turn(out, self.eye_pivots[side], m);
        }
        if let Some(m) = self.head_turn {
            turn(out, self.head_pivot, m);
        }
    }
}
