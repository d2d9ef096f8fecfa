//! Measures of how a pose brings a face's parts into each other, for tests and reports: lids
//! that sink into the eyeball, brows that come down to the upper lids, and lips that go
//! behind the teeth.
//!
//! Each measure compares the posed face with its rest pose, so a face whose parts touch or
//! overlap a little at rest is judged only on what the pose adds. The parts are found on any
//! face from the names of its meshes and its feature points:
//!
//! - **eyeballs** are the meshes whose name contains `eyeball`, each fitted with a sphere
//!   ([`Sphere::fit`]); **teeth** are the meshes whose name contains `teeth` (both ignore
//!   case);
//! - **lids** are every vertex of a mesh whose name contains `lid`, and the vertices of the
//!   other meshes that carry an eyelid feature point (3.1–3.4, 3.9, 3.10, 3.13, 3.14) lying
//!   within [`LID_REGION`] eyeball radii of an eyeball's centre at rest (a face whose skin
//!   holds its lids, as Crystal TTVS's Song does);
//! - **brows** are feature points 4.1, 4.3, 4.5 (left) and 4.2, 4.4, 4.6 (right), each side
//!   against its upper lid, 3.1 or 3.2 (the inner contour), else 3.13 or 3.14;
//! - **lips** are feature points 8.1–8.8 (outer contour) and 2.2–2.9 (inner contour).
//!
//! A feature point is the control vertex of the first `.fdp` item naming it on a mesh that is
//! not an eyeball, teeth or a tongue. The face looks along +z with +y up, as MPEG-4 faces do.

use glam::Vec3;

use crate::Face;
use fap_format::FeaturePointId;

/// How far from an eyeball's centre, in its radii, vertices of a mesh that carries the
/// eyelid points count as lid.
pub const LID_REGION: f32 = 1.5;

/// A lid vertex counts as inside the eyeball when it is this much deeper (in eyeball radii)
/// than at rest.
pub const LID_TOLERANCE: f32 = 0.01;

/// Teeth vertices within this fraction of the mouth width of a lip point's x are the teeth in
/// front of which it must stay.
pub const LIP_BAND: f32 = 0.1;

/// A lip point counts as behind the teeth when it is this much (a fraction of the mouth
/// width) further behind their front than at rest.
pub const LIP_TOLERANCE: f32 = 0.01;

/// A sphere fitted to a mesh's vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// The centre of the sphere that best passes through the vertices (least squares; an
    /// eyeball mesh is often only its visible cap, whose mean lies in front of the centre).
    pub centre: [f32; 3],
    /// The mean distance of the vertices from the centre.
    pub radius: f32,
}

impl Sphere {
    /// Fits a sphere to `points` (least squares; points that fix no sphere, all on one
    /// plane, get their mean as centre): `None` when there are none or they are all at one
    /// place.
    pub fn fit(points: &[[f32; 3]]) -> Option<Sphere> {
        crate::sphere::fit(points).map(|(centre, radius)| Sphere { centre, radius })
    }

    /// How deep `p` is inside the sphere, in radii (negative outside).
    pub fn depth(&self, p: [f32; 3]) -> f32 {
        (self.radius - Vec3::from(p).distance(Vec3::from(self.centre))) / self.radius
    }
}

/// How far a pose pushes lid vertices into the eyeballs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LidReport {
    /// Lid vertices compared.
    pub vertices: usize,
    /// Lid vertices more than [`LID_TOLERANCE`] deeper inside their eyeball than at rest.
    pub inside: usize,
    /// The most by which a lid vertex is deeper inside than at rest, in eyeball radii (0 when
    /// none is).
    pub worst_depth: f32,
}

impl LidReport {
    /// Adds `other`'s counts to these (the larger of the depths).
    pub fn add(&mut self, other: &LidReport) {
        self.vertices += other.vertices;
        self.inside += other.inside;
        self.worst_depth = self.worst_depth.max(other.worst_depth);
    }
}

/// Compares lid vertices with an eyeball's sphere, at rest and posed (`lid_rest[k]` and
/// `lid_posed[k]` are one vertex; a vertex outside the eyeball at rest counts from its
/// surface). `None` when either eyeball has no sphere.
pub fn lid_penetration(
    eye_rest: &[[f32; 3]],
    eye_posed: &[[f32; 3]],
    lid_rest: &[[f32; 3]],
    lid_posed: &[[f32; 3]],
) -> Option<LidReport> {
    let (at_rest, posed) = (Sphere::fit(eye_rest)?, Sphere::fit(eye_posed)?);
    let mut report = LidReport::default();
    for (r, p) in lid_rest.iter().zip(lid_posed) {
        report.vertices += 1;
        let deeper = posed.depth(*p) - at_rest.depth(*r).max(0.0);
        if deeper > LID_TOLERANCE {
            report.inside += 1;
            report.worst_depth = report.worst_depth.max(deeper);
        }
    }
    Some(report)
}

/// The vertical gap between a brow's points (their mean height) and its upper lid's point,
/// posed, as a fraction of the same gap at rest: 1 is unchanged, 0 the brow down at the lid,
/// negative the brow below it. `None` when there are no brow points or the brow is not above
/// the lid at rest.
pub fn brow_gap(
    brow_rest: &[[f32; 3]],
    lid_rest: [f32; 3],
    brow_posed: &[[f32; 3]],
    lid_posed: [f32; 3],
) -> Option<f32> {
    let height = |points: &[[f32; 3]]| -> Option<f32> {
        (!points.is_empty()).then(|| points.iter().map(|p| p[1]).sum::<f32>() / points.len() as f32)
    };
    let at_rest = height(brow_rest)? - lid_rest[1];
    let posed = height(brow_posed)? - lid_posed[1];
    (at_rest > 1e-6).then_some(posed / at_rest)
}

/// How far a pose puts lip points behind the front of the teeth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LipReport {
    /// Lip points compared (those with teeth within the band of their x).
    pub points: usize,
    /// Lip points more than [`LIP_TOLERANCE`] further behind the teeth than at rest.
    pub behind: usize,
    /// The most by which a lip point is further behind than at rest, as a fraction of the
    /// mouth width (0 when none is).
    pub worst_depth: f32,
}

impl LipReport {
    /// Adds `other`'s counts to these (the larger of the depths).
    pub fn add(&mut self, other: &LipReport) {
        self.points += other.points;
        self.behind += other.behind;
        self.worst_depth = self.worst_depth.max(other.worst_depth);
    }
}

/// Compares lip points with the front of the teeth, at rest and posed: the front for a lip
/// point is the largest z of the teeth vertices within [`LIP_BAND`] × `mouth_width` of its x
/// (a lip point with no teeth there is left out). `lip_rest[k]` and `lip_posed[k]` are one
/// point, and likewise the teeth; a lip point in front of the teeth at rest counts from
/// their front.
pub fn lips_behind_teeth(
    lip_rest: &[[f32; 3]],
    lip_posed: &[[f32; 3]],
    teeth_rest: &[[f32; 3]],
    teeth_posed: &[[f32; 3]],
    mouth_width: f32,
) -> LipReport {
    let band = LIP_BAND * mouth_width;
    let front = |teeth: &[[f32; 3]], x: f32| -> Option<f32> {
        teeth
            .iter()
            .filter(|t| (t[0] - x).abs() <= band)
            .map(|t| t[2])
            .reduce(f32::max)
    };
    let mut report = LipReport::default();
    if mouth_width.is_nan() || mouth_width <= 0.0 {
        return report;
    }
    for (r, p) in lip_rest.iter().zip(lip_posed) {
        let (Some(front_rest), Some(front_posed)) =
            (front(teeth_rest, r[0]), front(teeth_posed, p[0]))
        else {
            continue;
        };
        report.points += 1;
        let further = ((front_posed - p[2]) - (front_rest - r[2]).max(0.0)) / mouth_width;
        if further > LIP_TOLERANCE {
            report.behind += 1;
            report.worst_depth = report.worst_depth.max(further);
        }
    }
    report
}

/// What a pose does to a face's contacts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactReport {
    /// The lids against the eyeballs, both eyes together.
    pub lids: LidReport,
    /// The left and the right brow's gap to the upper lid as a fraction of the rest gap
    /// ([`brow_gap`]); `None` for a side the face lacks. Adding keeps the smallest.
    pub brow_gap: [Option<f32>; 2],
    /// The lips against the teeth.
    pub lips: LipReport,
}

impl ContactReport {
    /// Adds `other` to this report: counts summed, the worst depths and the smallest brow
    /// gaps kept.
    pub fn add(&mut self, other: &ContactReport) {
        self.lids.add(&other.lids);
        self.lips.add(&other.lips);
        for (mine, theirs) in self.brow_gap.iter_mut().zip(other.brow_gap) {
            *mine = match (*mine, theirs) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
        }
    }
}

/// A vertex of a face: `(mesh, vertex)`.
type At = (usize, u32);

/// One eyeball and the lid vertices that lie around it.
#[derive(Clone, Debug)]
struct Eye {
    mesh: usize,
    lids: Vec<At>,
}

/// One brow's points and its upper lid's point.
#[derive(Clone, Debug)]
struct Brow {
    points: Vec<At>,
    lid: At,
}

/// The parts of one face whose contacts [`Contacts::measure`] measures, found once from the
/// face at rest (see the module's docs for how).
#[derive(Clone, Debug)]
pub struct Contacts {
    rest: Vec<Vec<[f32; 3]>>,
    eyes: Vec<Eye>,
    brows: [Option<Brow>; 2],
    lips: Vec<At>,
    teeth: Vec<usize>,
    mouth_width: f32,
}

fn named(name: &str, part: &str) -> bool {
    name.to_ascii_lowercase().contains(part)
}

/// A mesh that is not skin: feature points on it are not the skin's.
pub(crate) fn inner_part(name: &str) -> bool {
    named(name, "eyeball") || named(name, "teeth") || named(name, "tongue")
}

fn fp(group: u8, index: u8) -> Option<FeaturePointId> {
    FeaturePointId::new(group, index)
}

impl Contacts {
    /// Finds the eyeballs, lids, brows, lips and teeth of `face`.
    pub fn new(face: &Face) -> Contacts {
        let rest: Vec<Vec<[f32; 3]>> = face.meshes.iter().map(|m| m.positions().to_vec()).collect();
        let names: Vec<&str> = face.meshes.iter().map(|m| m.name()).collect();
        let point = |id: Option<FeaturePointId>| -> Option<At> {
            let id = id?;
            face.points
                .iter()
                .filter(|p| p.feature_point == Some(id))
                .find(|p| names.get(p.mesh).is_some_and(|n| !inner_part(n)))
                .filter(|p| (p.vertex as usize) < rest[p.mesh].len())
                .map(|p| (p.mesh, p.vertex))
        };

        let spheres: Vec<(usize, Sphere)> = names
            .iter()
            .enumerate()
            .filter(|(_, n)| named(n, "eyeball"))
            .filter_map(|(m, _)| Some((m, Sphere::fit(&rest[m])?)))
            .collect();
        let mut eyes: Vec<Eye> = spheres
            .iter()
            .map(|&(mesh, _)| Eye {
                mesh,
                lids: Vec::new(),
            })
            .collect();
        let lid_points = [
            (3, 1),
            (3, 2),
            (3, 3),
            (3, 4),
            (3, 9),
            (3, 10),
            (3, 13),
            (3, 14),
        ];
        let mut lid_carriers: Vec<usize> = lid_points
            .iter()
            .filter_map(|&(g, i)| point(fp(g, i)).map(|(m, _)| m))
            .collect();
        lid_carriers.sort_unstable();
        lid_carriers.dedup();
        for (m, name) in names.iter().enumerate() {
            let whole = named(name, "lid") && !inner_part(name);
            if !whole && !lid_carriers.contains(&m) {
                continue;
            }
            for (v, p) in rest[m].iter().enumerate() {
                let nearest = spheres
                    .iter()
                    .enumerate()
                    .map(|(k, (_, s))| (k, s.depth(*p)))
                    .max_by(|a, b| a.1.total_cmp(&b.1));
                let Some((k, depth)) = nearest else { break };
                // Depth 1 - LID_REGION is LID_REGION radii from the centre.
                if whole || depth >= 1.0 - LID_REGION {
                    eyes[k].lids.push((m, v as u32));
                }
            }
        }

        let brow = |points: [(u8, u8); 3], lids: [(u8, u8); 2]| -> Option<Brow> {
            let points: Vec<At> = points
                .iter()
                .filter_map(|&(g, i)| point(fp(g, i)))
                .collect();
            let lid = lids.iter().find_map(|&(g, i)| point(fp(g, i)))?;
            (!points.is_empty()).then_some(Brow { points, lid })
        };
        let brows = [
            brow([(4, 1), (4, 3), (4, 5)], [(3, 1), (3, 13)]),
            brow([(4, 2), (4, 4), (4, 6)], [(3, 2), (3, 14)]),
        ];

        let mut lips: Vec<At> = (1..=8)
            .map(|i| (8, i))
            .chain((2..=9).map(|i| (2, i)))
            .filter_map(|(g, i)| point(fp(g, i)))
            .collect();
        lips.sort_unstable();
        lips.dedup();
        let teeth = (0..names.len())
            .filter(|&m| named(names[m], "teeth"))
            .collect();
        Contacts {
            rest,
            eyes,
            brows,
            lips,
            teeth,
            mouth_width: face.fapu.mw0,
        }
    }

    /// The number of eyeballs found.
    pub fn eyeballs(&self) -> usize {
        self.eyes.len()
    }

    /// The number of lid vertices found around the eyeballs.
    pub fn lid_vertices(&self) -> usize {
        self.eyes.iter().map(|e| e.lids.len()).sum()
    }

    /// The number of lip points found.
    pub fn lip_points(&self) -> usize {
        self.lips.len()
    }

    /// The lid vertices found around the eyeballs, `(mesh, vertex)` each, eye by eye.
    pub fn lids(&self) -> impl Iterator<Item = (usize, u32)> + '_ {
        self.eyes.iter().flat_map(|e| e.lids.iter().copied())
    }

    /// The lip points found, `(mesh, vertex)` each.
    pub fn lips(&self) -> &[(usize, u32)] {
        &self.lips
    }

    /// The number of teeth meshes found.
    pub fn teeth_meshes(&self) -> usize {
        self.teeth.len()
    }

    /// Measures `posed` (every mesh's vertices, in the face's order, as
    /// [`crate::render::Scene::pose`] gives them) against the rest pose. Meshes or vertices
    /// missing from `posed` are measured at rest.
    pub fn measure(&self, posed: &[Vec<[f32; 3]>]) -> ContactReport {
        let at = |(m, v): At| -> [f32; 3] {
            posed
                .get(m)
                .and_then(|p| p.get(v as usize))
                .copied()
                .unwrap_or(self.rest[m][v as usize])
        };
        let rest_at = |(m, v): At| self.rest[m][v as usize];
        let mesh = |m: usize| -> Vec<[f32; 3]> {
            (0..self.rest[m].len() as u32).map(|v| at((m, v))).collect()
        };
        let mut report = ContactReport::default();
        for eye in &self.eyes {
            let lid_rest: Vec<[f32; 3]> = eye.lids.iter().map(|&a| rest_at(a)).collect();
            let lid_posed: Vec<[f32; 3]> = eye.lids.iter().map(|&a| at(a)).collect();
            if let Some(r) =
                lid_penetration(&self.rest[eye.mesh], &mesh(eye.mesh), &lid_rest, &lid_posed)
            {
                report.lids.add(&r);
            }
        }
        for (gap, brow) in report.brow_gap.iter_mut().zip(&self.brows) {
            let Some(brow) = brow else { continue };
            let rest: Vec<[f32; 3]> = brow.points.iter().map(|&a| rest_at(a)).collect();
            let posed: Vec<[f32; 3]> = brow.points.iter().map(|&a| at(a)).collect();
            *gap = brow_gap(&rest, rest_at(brow.lid), &posed, at(brow.lid));
        }
        let teeth_rest: Vec<[f32; 3]> = self
            .teeth
            .iter()
            .flat_map(|&m| self.rest[m].iter().copied())
            .collect();
        let teeth_posed: Vec<[f32; 3]> = self.teeth.iter().flat_map(|&m| mesh(m)).collect();
        let lip_rest: Vec<[f32; 3]> = self.lips.iter().map(|&a| rest_at(a)).collect();
        let lip_posed: Vec<[f32; 3]> = self.lips.iter().map(|&a| at(a)).collect();
        report.lips = lips_behind_teeth(
            &lip_rest,
            &lip_posed,
            &teeth_rest,
            &teeth_posed,
            self.mouth_width,
        );
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit sphere's 6 poles, centred at `c`.
    fn ball(c: [f32; 3]) -> Vec<[f32; 3]> {
        let mut out = Vec::new();
        for axis in 0..3 {
            for s in [-1.0, 1.0] {
                let mut p = c;
                p[axis] += s;
                out.push(p);
            }
        }
        out
    }

    #[test]
    fn a_sphere_is_fitted_through_the_points() {
        let s = Sphere::fit(&ball([1.0, 2.0, 3.0])).expect("a sphere");
        assert_eq!(s.centre, [1.0, 2.0, 3.0]);
        assert!((s.radius - 1.0).abs() < 1e-6);
        assert!((s.depth([1.0, 2.0, 3.0]) - 1.0).abs() < 1e-6);
        assert!((s.depth([1.0, 2.0, 5.0]) + 1.0).abs() < 1e-6);
        assert_eq!(Sphere::fit(&[]), None);
        assert_eq!(Sphere::fit(&[[1.0, 1.0, 1.0]; 3]), None);
    }

    #[test]
    fn a_lid_pushed_into_the_eyeball_is_counted_with_its_depth() {
        let eye = ball([0.0; 3]);
        // One vertex on the surface, one just outside, one inside at rest.
        let rest = [[0.0, 0.0, 1.0], [0.0, 1.2, 0.0], [0.5, 0.0, 0.0]];
        // Unmoved: nothing.
        let r = lid_penetration(&eye, &eye, &rest, &rest).expect("a sphere");
        assert_eq!((r.vertices, r.inside, r.worst_depth), (3, 0, 0.0));
        // The first pushed 0.3 radii in, the second to the surface, the third kept where it
        // was at rest (inside, but no deeper): one counted, 0.3 deep.
        let posed = [[0.0, 0.0, 0.7], [0.0, 1.0, 0.0], [0.5, 0.0, 0.0]];
        let r = lid_penetration(&eye, &eye, &rest, &posed).expect("a sphere");
        assert_eq!((r.vertices, r.inside), (3, 1));
        assert!((r.worst_depth - 0.3).abs() < 1e-5, "{r:?}");
        // The eyeball moving with the lid is no penetration.
        let moved_eye = ball([0.0, 0.0, -0.3]);
        let r = lid_penetration(&eye, &moved_eye, &rest[..1], &posed[..1]).expect("a sphere");
        assert_eq!(r.inside, 0, "{r:?}");
        assert_eq!(lid_penetration(&[], &eye, &rest, &posed), None);
    }

    #[test]
    fn the_brow_gap_is_a_fraction_of_the_rest_gap() {
        let brow = [[-1.0, 3.0, 0.0], [1.0, 5.0, 0.0]];
        let lid = [0.0, 2.0, 0.0];
        // Rest gap 2 (mean brow height 4).
        assert_eq!(brow_gap(&brow, lid, &brow, lid), Some(1.0));
        // The brow down by 1: half the gap.
        let down = [[-1.0, 2.0, 0.0], [1.0, 4.0, 0.0]];
        assert_eq!(brow_gap(&brow, lid, &down, lid), Some(0.5));
        // The lid up by 3 past the unmoved brow: crossed, -0.5.
        assert_eq!(brow_gap(&brow, lid, &brow, [0.0, 5.0, 0.0]), Some(-0.5));
        // No brow, or a brow under its lid at rest: no measure.
        assert_eq!(brow_gap(&[], lid, &[], lid), None);
        assert_eq!(brow_gap(&brow, [0.0, 6.0, 0.0], &brow, lid), None);
    }

    #[test]
    fn lips_pulled_behind_the_teeth_are_counted() {
        // A row of teeth across x in -2..2 with its front at z = 1, mouth width 10 (a band of
        // 1 either side of a lip point).
        let teeth: Vec<[f32; 3]> = (-2..=2).map(|x| [x as f32, 0.0, 1.0]).collect();
        // In front (z 2), just behind at rest (z 0.9), and off to the side with no teeth.
        let rest = [[0.0, 0.0, 2.0], [1.0, 0.0, 0.9], [6.0, 0.0, 0.0]];
        let r = lips_behind_teeth(&rest, &rest, &teeth, &teeth, 10.0);
        assert_eq!((r.points, r.behind, r.worst_depth), (2, 0, 0.0));
        // The first goes 0.5 behind the front (0.05 of the mouth width); the second stays
        // as far behind as at rest.
        let posed = [[0.0, 0.0, 0.5], [1.0, 0.0, 0.9], [6.0, 0.0, -5.0]];
        let r = lips_behind_teeth(&rest, &posed, &teeth, &teeth, 10.0);
        assert_eq!((r.points, r.behind), (2, 1));
        assert!((r.worst_depth - 0.05).abs() < 1e-5, "{r:?}");
        // Teeth going back with the lip: no contact lost.
        let back: Vec<[f32; 3]> = teeth.iter().map(|t| [t[0], t[1], t[2] - 1.6]).collect();
        assert_eq!(
            lips_behind_teeth(&rest, &posed, &teeth, &back, 10.0).behind,
            0
        );
    }

    #[test]
    fn brow_gaps_add_to_the_smallest_and_counts_to_their_sum() {
        let mut a = ContactReport {
            brow_gap: [Some(0.8), None],
            ..ContactReport::default()
        };
        let b = ContactReport {
            lids: LidReport {
                vertices: 4,
                inside: 1,
                worst_depth: 0.2,
            },
            brow_gap: [Some(0.3), Some(0.9)],
            lips: LipReport {
                points: 2,
                behind: 2,
                worst_depth: 0.1,
            },
        };
        a.add(&b);
        a.add(&b);
        assert_eq!(a.brow_gap, [Some(0.3), Some(0.9)]);
        assert_eq!((a.lids.inside, a.lids.worst_depth), (2, 0.2));
        assert_eq!((a.lips.points, a.lips.behind), (4, 4));
    }

    #[test]
    fn lids_of_the_builtin_face_pushed_back_into_its_eyeballs_are_counted() {
        // That the parts are found and the rest pose loses nothing, on both faces:
        // tests/contacts.rs.
        let face = crate::builtin::face().expect("the built-in face");
        let contacts = Contacts::new(&face);
        let rest: Vec<Vec<[f32; 3]>> = face.meshes.iter().map(|m| m.positions().to_vec()).collect();
        assert_eq!(contacts.measure(&rest).lids.inside, 0);
        // Every lid vertex half an eyeball radius further back (into the eyeballs, which
        // are behind the lids): some go in.
        let mut sunk = rest.clone();
        for eye in &contacts.eyes {
            let radius = Sphere::fit(&rest[eye.mesh]).expect("fit").radius;
            for &(m, v) in &eye.lids {
                sunk[m][v as usize][2] -= 0.5 * radius;
            }
        }
        assert!(contacts.measure(&sunk).lids.inside > 0);
    }
}
