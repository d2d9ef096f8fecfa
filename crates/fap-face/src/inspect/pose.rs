//! Every measure of [`crate::inspect`] taken on one pose at a time: an [`Inspector`] deforms
//! a face for a frame, as [`crate::render::Scene::pose`] does, and reports folds and stretch
//! on its skin, lids and lips and what [`Contacts`] measures ([`PoseReport`]); [`Worst`]
//! keeps the worst pose of each check over a list of poses (a grid of expressions and
//! visemes, say).
//!
//! The triangles are judged in three [`Part`]s, found once from the face at rest. Only
//! meshes that are not an eyeball, teeth or a tongue (by name, as [`Contacts`] finds those)
//! are judged. Of their triangles:
//!
//! - a **lid** triangle has a vertex among [`Contacts::lids`] (every vertex of a mesh named
//!   `lid`, and the skin's vertices around the eyeballs that carry the eyelid points);
//! - else a **lip** triangle has a vertex in the lip region: within the box around the lip
//!   points ([`Contacts::lips`], the outer and inner lip contours) at rest, grown by
//!   [`LIP_MARGIN`] mouth widths on every side (so the lips' red and their inner side,
//!   into the mouth);
//! - every other triangle is **skin** (a face's hair, brows or mouth cavity when they are
//!   meshes of their own, too).

use fap_format::fap::{Frame, fill};

use super::contacts::{ContactReport, Contacts, inner_part};
use super::{SurfaceReport, surface};
use crate::deform::{DeformOptions, Deformer};
use crate::face::Face;

/// How far beyond the lip points' box, in mouth widths (MW0), vertices count as lip.
pub const LIP_MARGIN: f32 = 0.1;

/// A part of the face whose triangles are judged apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// Triangles that are neither lid nor lip.
    Skin = 0,
    /// Triangles with a lid vertex.
    Lids = 1,
    /// Triangles with a lip vertex (and no lid vertex).
    Lips = 2,
}

impl Part {
    /// The three, in index order.
    pub const ALL: [Part; 3] = [Part::Skin, Part::Lids, Part::Lips];

    /// Its index in per-part arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// `skin`, `lids` or `lips`.
    pub fn name(self) -> &'static str {
        match self {
            Part::Skin => "skin",
            Part::Lids => "lids",
            Part::Lips => "lips",
        }
    }
}

/// What one pose does to a face.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseReport {
    /// Folds and stretch of each part's triangles, by [`Part::index`].
    pub surface: [SurfaceReport; 3],
    /// Lids against the eyeballs, brows against the lids, lips against the teeth.
    pub contacts: ContactReport,
}

impl PoseReport {
    /// Folded triangles of `part`.
    pub fn folded(&self, part: Part) -> usize {
        self.surface[part.index()].folded
    }

    /// The largest stretch of any judged triangle (1 unchanged).
    pub fn max_stretch(&self) -> f32 {
        self.surface
            .iter()
            .map(|s| s.max_stretch)
            .fold(0.0, f32::max)
    }

    /// The smaller of the two brows' gaps to their upper lids, a fraction of the rest gap
    /// (`None` when the face has neither brow).
    pub fn brow_gap(&self) -> Option<f32> {
        self.contacts
            .brow_gap
            .into_iter()
            .flatten()
            .reduce(f32::min)
    }
}

/// A face ready to be measured pose by pose.
#[derive(Clone, Debug)]
pub struct Inspector {
    deformer: Deformer,
    contacts: Contacts,
    rest: Vec<Vec<[f32; 3]>>,
    /// Each mesh's triangles of each part, by [`Part::index`].
    triangles: Vec<[Vec<[u32; 3]>; 3]>,
    filled: Frame,
    posed: Vec<Vec<[f32; 3]>>,
}

impl Inspector {
    /// Finds the parts of `face` (see the module's docs) and its deformer with `opts`.
    pub fn new(face: &Face, opts: DeformOptions) -> Inspector {
        let contacts = Contacts::new(face);
        let rest: Vec<Vec<[f32; 3]>> = face.meshes.iter().map(|m| m.positions().to_vec()).collect();
        let mut lid: Vec<Vec<bool>> = rest.iter().map(|r| vec![false; r.len()]).collect();
        for (m, v) in contacts.lids() {
            lid[m][v as usize] = true;
        }
        let lip_points: Vec<[f32; 3]> = contacts
            .lips()
            .iter()
            .map(|&(m, v)| rest[m][v as usize])
            .collect();
        let margin = LIP_MARGIN * face.fapu.mw0;
        let lip_box = lip_points
            .iter()
            .fold(None, |b: Option<([f32; 3], [f32; 3])>, p| {
                let (lo, hi) = b.unwrap_or((*p, *p));
                Some((
                    std::array::from_fn(|i| lo[i].min(p[i])),
                    std::array::from_fn(|i| hi[i].max(p[i])),
                ))
            });
        let in_lips = |p: &[f32; 3]| {
            lip_box.is_some_and(|(lo, hi)| {
                (0..3).all(|i| p[i] >= lo[i] - margin && p[i] <= hi[i] + margin)
            })
        };
        let triangles = face
            .meshes
            .iter()
            .enumerate()
            .map(|(m, mesh)| {
                let mut parts: [Vec<[u32; 3]>; 3] = Default::default();
                if inner_part(mesh.name()) {
                    return parts;
                }
                let lip: Vec<bool> = rest[m].iter().map(in_lips).collect();
                for t in mesh.triangles() {
                    let any = |set: &[bool]| t.iter().any(|&v| set.get(v as usize) == Some(&true));
                    let part = if any(&lid[m]) {
                        Part::Lids
                    } else if any(&lip) {
                        Part::Lips
                    } else {
                        Part::Skin
                    };
                    parts[part.index()].push(*t);
                }
                parts
            })
            .collect();
        Inspector {
            deformer: Deformer::new(face, opts),
            contacts,
            posed: vec![Vec::new(); rest.len()],
            rest,
            triangles,
            filled: Frame::new(0),
        }
    }

    /// The face's contacts, as found.
    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    /// The number of triangles of `part` over every mesh.
    pub fn triangles(&self, part: Part) -> usize {
        self.triangles.iter().map(|t| t[part.index()].len()).sum()
    }

    /// Deforms the face for `frame`, filled by the standard's rules first as a
    /// [`crate::render::Scene`] does (a vertex whose deformed position is not finite is
    /// left at rest, as the scene draws it), and measures it against the rest pose.
    pub fn measure(&mut self, frame: &Frame) -> PoseReport {
        self.filled.clone_from(frame);
        fill::standard(&mut self.filled);
        for (m, (rest, out)) in self.rest.iter().zip(&mut self.posed).enumerate() {
            self.deformer.apply(&self.filled, m, rest, out);
            for (p, r) in out.iter_mut().zip(rest) {
                if !p.iter().all(|v| v.is_finite()) {
                    *p = *r;
                }
            }
        }
        let mut report = PoseReport {
            contacts: self.contacts.measure(&self.posed),
            ..PoseReport::default()
        };
        for ((rest, posed), parts) in self.rest.iter().zip(&self.posed).zip(&self.triangles) {
            for (total, triangles) in report.surface.iter_mut().zip(parts) {
                total.add(&surface(rest, posed, triangles));
            }
        }
        report
    }

    /// The positions of the last pose measured, one list per mesh (empty before the first).
    pub fn posed(&self) -> &[Vec<[f32; 3]>] {
        &self.posed
    }
}

/// The worst value of one check over poses, and the first pose that gave it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Extreme<T> {
    /// The worst value (the check's best before any pose worse than that is added).
    pub value: T,
    /// The pose's index in the order they were added; `None` while no pose was worse than
    /// the starting value.
    pub pose: Option<usize>,
}

impl<T: PartialOrd + Copy> Extreme<T> {
    /// Keeps `value` of pose `pose` when it is above the value held.
    fn most(&mut self, pose: usize, value: T) {
        if value > self.value {
            *self = Extreme {
                value,
                pose: Some(pose),
            };
        }
    }
}

/// The worst pose of each check over a list of poses. Counts and depths start at 0 and the
/// stretch at 1 (a check no pose makes worse keeps those, with no pose); the brow gap is
/// the smallest of any pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Worst {
    /// The most folded triangles of each part in one pose, by [`Part::index`].
    pub folded: [Extreme<usize>; 3],
    /// The largest stretch of any judged triangle.
    pub stretch: Extreme<f32>,
    /// The most lid vertices inside the eyeballs in one pose.
    pub lids_inside: Extreme<usize>,
    /// The deepest a lid vertex went into an eyeball, in its radii.
    pub lid_depth: Extreme<f32>,
    /// The smallest brow gap ([`PoseReport::brow_gap`]); `None` for a face without brows
    /// or before any pose.
    pub brow_gap: Option<Extreme<f32>>,
    /// The most lip points behind the teeth in one pose.
    pub lips_behind: Extreme<usize>,
    /// The furthest a lip point went behind the teeth, in mouth widths.
    pub lip_depth: Extreme<f32>,
}

impl Default for Worst {
    fn default() -> Worst {
        Worst {
            folded: Default::default(),
            stretch: Extreme {
                value: 1.0,
                pose: None,
            },
            lids_inside: Extreme::default(),
            lid_depth: Extreme::default(),
            brow_gap: None,
            lips_behind: Extreme::default(),
            lip_depth: Extreme::default(),
        }
    }
}

impl Worst {
    /// Takes pose number `pose`'s report into account.
    pub fn add(&mut self, pose: usize, report: &PoseReport) {
        for (worst, s) in self.folded.iter_mut().zip(&report.surface) {
            worst.most(pose, s.folded);
        }
        self.stretch.most(pose, report.max_stretch());
        let (lids, lips) = (&report.contacts.lids, &report.contacts.lips);
        self.lids_inside.most(pose, lids.inside);
        self.lid_depth.most(pose, lids.worst_depth);
        self.lips_behind.most(pose, lips.behind);
        self.lip_depth.most(pose, lips.worst_depth);
        if let Some(gap) = report.brow_gap() {
            match &mut self.brow_gap {
                Some(worst) if worst.value <= gap => {}
                held => {
                    *held = Some(Extreme {
                        value: gap,
                        pose: Some(pose),
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fap_format::FapId;

    #[test]
    fn the_builtin_faces_parts_are_found_and_its_rest_pose_is_clean() {
        let face = crate::builtin::face().expect("the built-in face");
        let mut inspector = Inspector::new(&face, DeformOptions::default());
        for part in Part::ALL {
            assert!(inspector.triangles(part) > 0, "{part:?}");
        }
        let r = inspector.measure(&Frame::new(0));
        for part in Part::ALL {
            assert_eq!(r.folded(part), 0, "{part:?}");
        }
        assert!((r.max_stretch() - 1.0).abs() < 1e-5, "{r:?}");
        assert_eq!(r.brow_gap(), Some(1.0));
        let mut worst = Worst::default();
        worst.add(0, &r);
        assert_eq!(worst.folded[0].pose, None);
        assert_eq!(worst.brow_gap.map(|g| g.pose), Some(Some(0)));
    }

    #[test]
    fn the_worst_pose_of_each_check_is_kept() {
        let face = crate::builtin::face().expect("the built-in face");
        let mut inspector = Inspector::new(&face, DeformOptions::default());
        let rest = inspector.measure(&Frame::new(0));
        let mut open = Frame::new(1);
        open.set(FapId::OPEN_JAW, 600.0).expect("low level");
        let open = inspector.measure(&open);
        assert!(open.max_stretch() > 1.01, "{open:?}");
        let mut worst = Worst::default();
        worst.add(0, &rest);
        worst.add(1, &open);
        worst.add(2, &rest);
        assert_eq!(worst.stretch.pose, Some(1));
        assert_eq!(worst.stretch.value, open.max_stretch());
    }
}
