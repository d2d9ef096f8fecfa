//! The morph targets of an avatar: each one the displacement this crate's own deformation
//! gives a shape's FAP frame, mesh by mesh.

use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::fap::fill;
use fap_format::rig::{ArkitFrame, ArkitMap, ArkitShape, OculusViseme, VisemeTable, mouth_frame};
use fap_format::tables::faps::MotionKind;
use glam::Vec3;

use crate::deform::Deformer;
use crate::face::Face;
use crate::mesh::vertex_normals_into;

/// The FAP value (in the FAP's own unit) that a weight of 1 of a FAP target stands for:
/// 1024 units, one whole FAPU distance (the mouth-nose separation for FAP 3, the mouth
/// width for FAP 6...). A frame's weight of that target is its value / 1024.
pub const FAP_VALUE_PER_WEIGHT: f32 = 1024.0;

/// The paper viseme whose mouth `viseme_TH` gets: Mandarin has no interdental viseme, and
/// the tongue-tip `d` is the nearest mouth.
pub const TH_STAND_IN: &str = "d";

/// A displacement smaller than this share of the face's bounding diagonal (in every
/// coordinate) is left out of a target: such a vertex does not move.
pub const NEGLIGIBLE_SHARE: f32 = 1e-6;

/// A change of a unit normal smaller than this (in every coordinate) is left out of a
/// target's normals.
pub const NEGLIGIBLE_NORMAL: f32 = 1e-4;

/// Which morph targets an avatar has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MorphSet {
    /// The 52 ARKit shapes and the 15 Oculus visemes. Default.
    #[default]
    Rig,
    /// Those, then one target per translational FAP (and, with Xface's weights, per
    /// rotation FAP whose influences also translate): what a bake animates.
    Faps,
}

/// What a morph target stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetKind {
    /// An ARKit blendshape at weight 1 (its recipe in `data/rig/arkit.tsv`).
    Arkit(ArkitShape),
    /// An Oculus viseme: the mouth of its first row in `data/rig/visemes.tsv`.
    Oculus(OculusViseme),
    /// One FAP at [`FAP_VALUE_PER_WEIGHT`], its translations only.
    Fap(FapId),
}

/// A morph target: its name and what it stands for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Target {
    /// The name players show: the ARKit name as Apple spells it (`jawOpen`), the Oculus
    /// target name (`viseme_aa`), or `fap_<number>_<name>` (`fap_3_open_jaw`).
    pub name: String,
    /// What it stands for.
    pub kind: TargetKind,
}

/// The vertices a target moves on one mesh, `(vertex, displacement)`, by vertex.
pub(super) type Moves = Vec<(u32, [f32; 3])>;

/// The targets of a face, and what each does to every mesh.
#[derive(Clone, Debug)]
pub(super) struct Targets {
    /// The targets, in their glTF order.
    pub list: Vec<Target>,
    /// `moves[target][mesh]`.
    pub moves: Vec<Vec<Moves>>,
    /// `normals[target][mesh]`: how the unit vertex normals change (the renderer's
    /// normals of the target's pose minus the rest's).
    pub normals: Vec<Vec<Moves>>,
    /// For each target, the model units one weight stands for (FAP targets; 0 otherwise).
    pub per_weight: Vec<f32>,
}

/// The frame an ARKit shape's weight of 1 stands for.
fn arkit_frame(shape: ArkitShape) -> Frame {
    let mut rig = ArkitFrame::default();
    rig.set_weight(shape, 1.0);
    ArkitMap::standard().to_fap(&rig, 0)
}

/// The frame of an Oculus viseme's mouth.
fn oculus_frame(v: OculusViseme) -> Frame {
    let table = VisemeTable::standard();
    let row = table.first_of(v).or_else(|| table.by_label(TH_STAND_IN));
    mouth_frame(&row.map_or([0.0; 6], |r| r.prototype), 0)
}

/// Computes every target of `morphs` on `face`, deformed by `deformer`; `fill` applies the
/// standard's fill to the rig shapes' frames first, as the renderer does.
pub(super) fn compute(face: &Face, deformer: &Deformer, morphs: MorphSet, fill: bool) -> Targets {
    let eps = face.bounds().map_or(0.0, |(lo, hi)| {
        Vec3::from(hi).distance(Vec3::from(lo)) * NEGLIGIBLE_SHARE
    });
    let mut posed = Vec::new();
    let mut turned = Vec::new();
    let mut displace = |frame: &Frame, translations_only: bool| -> (Vec<Moves>, Vec<Moves>) {
        face.meshes
            .iter()
            .enumerate()
            .map(|(k, mesh)| {
                let rest = mesh.positions();
                if translations_only {
                    deformer.translate(frame, k, rest, &mut posed);
                } else {
                    deformer.apply(frame, k, rest, &mut posed);
                }
                let moves: Moves = posed
                    .iter()
                    .zip(rest)
                    .enumerate()
                    .filter_map(|(v, (p, r))| {
                        let d = [p[0] - r[0], p[1] - r[1], p[2] - r[2]];
                        let moved =
                            d.iter().any(|c| c.abs() > eps) && d.iter().all(|c| c.is_finite());
                        moved.then_some((v as u32, d))
                    })
                    .collect();
                if moves.is_empty() {
                    return (moves, Vec::new());
                }
                vertex_normals_into(&posed, mesh.triangles(), &mut turned);
                let normals: Moves = turned
                    .iter()
                    .zip(mesh.normals())
                    .enumerate()
                    .filter_map(|(v, (n, r))| {
                        let d = [n[0] - r[0], n[1] - r[1], n[2] - r[2]];
                        d.iter()
                            .any(|c| c.abs() > NEGLIGIBLE_NORMAL)
                            .then_some((v as u32, d))
                    })
                    .collect();
                (moves, normals)
            })
            .unzip()
    };
    let mut out = Targets {
        list: Vec::new(),
        moves: Vec::new(),
        normals: Vec::new(),
        per_weight: Vec::new(),
    };
    let mut rig_target = |out: &mut Targets, name: &str, kind, mut frame: Frame| {
        if fill {
            fill::standard(&mut frame);
        }
        let (moves, normals) = displace(&frame, false);
        out.moves.push(moves);
        out.normals.push(normals);
        out.list.push(Target {
            name: name.to_owned(),
            kind,
        });
        out.per_weight.push(0.0);
    };
    for shape in ArkitShape::ALL {
        rig_target(
            &mut out,
            shape.name(),
            TargetKind::Arkit(shape),
            arkit_frame(shape),
        );
    }
    for &v in OculusViseme::ALL {
        rig_target(
            &mut out,
            v.target_name(),
            TargetKind::Oculus(v),
            oculus_frame(v),
        );
    }
    if morphs == MorphSet::Faps {
        for fap in FapId::low_level() {
            let mut frame = Frame::new(0);
            // A low-level FAP: `set` cannot fail.
            let _ = frame.set(fap, FAP_VALUE_PER_WEIGHT);
            let (moves, normals) = displace(&frame, true);
            let rotation = fap.info().motion == MotionKind::Rotation;
            if rotation && moves.iter().all(Vec::is_empty) {
                continue;
            }
            out.moves.push(moves);
            out.normals.push(normals);
            out.list.push(Target {
                name: format!("fap_{}_{}", fap.number(), fap.name()),
                kind: TargetKind::Fap(fap),
            });
            out.per_weight.push(deformer.motion(&frame, fap));
        }
    }
    out
}
