//! FAP-driven deformation of a bound face.
//!
//! For every feature point and influence, each vertex of the point's zone gets a weight
//! from its distance d to the control vertex P:
//! - Xface's raised cosine: `w = (cos(π·d/D) + 1) · c`, with d the 3-D distance (`Sph`) or
//!   |Δx|, |Δy|, |Δz| (`WaveX/Y/Z`), D the largest d in the zone and c the influence weight
//!   (so the control vertex gets 2c and the farthest vertex 0). When D = 0, every vertex
//!   gets 2c (Xface divides by zero there).
//! - The paper's Gaussian RBF for the lip points 2.2, 2.3, 8.1 and 8.2:
//!   `w = 2c · exp(−d² / (2σ²))`, d the 3-D distance and σ the distance to the farthest
//!   zone vertex; the factor 2 makes the control vertex move exactly as under Xface's
//!   function, so only the falloff changes.
//!
//! Then, in the [`DeformMode::Standard`] mode (the default), the weights keep the
//! standard's meaning of a FAP value, the displacement of its feature point in FAPU:
//! - each feature point's fields of one FAP are rescaled so that its control vertex moves
//!   exactly value × FAPU along the FAP's direction (a control vertex its zone leaves out
//!   is taken into it; a weight of 0 still moves nothing, a negative one still moves the
//!   other way; where zones of one FAP reach each other's control vertices, the scales
//!   solve the small linear system that makes every one of them exact);
//! - the lips ride the jaw: open, thrust and shift of the jaw (FAP 3, 14, 15) move the
//!   lower-lip feature points by exactly the jaw's motion and the upper-lip points not at
//!   all, whatever share of the face's jaw zone reaches them (the lip point's own vertical
//!   field spreads the correction); the lower-lip FAPs then move the lip relative to the
//!   jaw, as the generator's model assumes (the inner-lip gap is FAP 3 − FAP 4 − FAP 5);
//! - each feature point's field fades out where a neighbour's field of another FAP along
//!   the same axis takes over, so that neighbouring FAPs at one value (a lip that moves as
//!   a whole, or the outer lip filled from the inner) still move each point by exactly that
//!   value instead of adding up the overlapping zones; and where several such fields
//!   overlap (the brow points of one side), they share the union of their zones instead
//!   of adding up, so that together they fall off as one zone does;
//! - every zone fades to 0 at its edge, so that large values do not tear the surface where
//!   a zone's edge is nearer than its farthest vertex (`docs/deformation.md` has the rules);
//! - the fields of the ENS FAPs (brows, cheeks, nose, ears) get skirts where their zones are
//!   too narrow for their motion: no field falls faster along the mesh than a motion of 512
//!   units can follow without folding (see `slope`; the brow points, shaped together with
//!   their neighbours, and the lips keep their zones);
//! - the eyelid FAPs (19-22), and the skirts above, slide the lids over the eyeballs: each of
//!   their vertices near an eyeball moves along the eyeball's surface (the FAP's direction
//!   projected along z onto the sphere's tangent plane at the vertex, so its motion across
//!   the face is unchanged and only its depth follows the eyeball) instead of straight into
//!   it.
//!
//! A point that the file puts on another point's control vertex, leaving that vertex out of
//! its own zone (Song's outer lip corners), is read beside it (see
//! [`crate::face::BoundPoint::file_vertex`]), so that the shared vertex is not moved twice.
//!
//! So the same stream makes the same motion, in FAPU, on every face. [`DeformMode::Xface`]
//! keeps Xface 1.0's raw weights, bit for bit, for streams authored against them.
//!
//! Weights go into Xface's 8 slots per vertex (the first slot whose weight is exactly 0;
//! a vertex whose slots are full drops the influence). In the standard mode a FAP takes one
//! slot of a vertex however many of its fields reach it: their weights add. A frame moves
//! each vertex by `Σ_slots dir(fap) · (F(fap) · w)`, with F the FAP value times its FAPU and
//! dir Xface's direction vector (the standard's direction; for the upper lids Xface adds a
//! forward half so that the lid follows the eyeball), or in the standard mode a lid vertex's
//! own direction along its eyeball (a constant, so the motion stays linear in the value: a
//! FAP's morph target is its motion at one value). Eyeball (FAP 23-26) and head (FAP 48-50)
//! rotations are applied after, about the eye-mesh centres and the head pivot, in the
//! standard's angle unit (1e-5 rad).
//!
//! Values that are not finite count as 0. A translation is clamped to the size of the face
//! (the diagonal of its bounds) and an angle to ±π, so that a wild value (a corrupt file,
//! `1e38`) distorts at most within the face's own scale instead of throwing vertices to
//! infinity.

mod adjacency;
mod fields;
mod lids;
mod lip_fill;
mod slope;
mod taper;
mod total;

use fap_format::fap::Frame;
use fap_format::fap::scale::{UnitTable, factor};
use fap_format::tables::faps::MotionKind;
use fap_format::{FapId, FeaturePointId};
use glam::{EulerRot, Mat3, Vec3};

use crate::face::Face;

/// Xface's number of influence slots per vertex.
pub const SLOTS: usize = 8;

/// Which falloff the lip points use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Falloff {
    /// The paper's Gaussian RBF for 2.2, 2.3, 8.1, 8.2; raised cosine elsewhere. Default.
    #[default]
    Paper,
    /// Xface's raised cosine everywhere.
    Xface,
}

/// What a FAP value means to the face's influence weights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DeformMode {
    /// The standard's meaning: every feature point moves by exactly its FAP's value in
    /// FAPU, and the lips ride the jaw (see the module docs). Default.
    #[default]
    Standard,
    /// Xface 1.0's raw weights: a feature point moves by value × FAPU × 2c (c its influence
    /// weight), so a face authored with c = 0.25 moves half as far. With [`Falloff::Xface`]
    /// this is Xface's player, bit for bit.
    Xface,
}

/// Deformation options.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct DeformOptions {
    /// The lip falloff. Default: [`Falloff::Paper`].
    pub falloff: Falloff,
    /// The FAPU table. Default: the standard's ([`UnitTable::Standard`]).
    pub units: UnitTable,
    /// What the weights mean. Default: [`DeformMode::Standard`].
    pub mode: DeformMode,
}

impl DeformOptions {
    /// Sets the lip falloff.
    pub fn falloff(mut self, falloff: Falloff) -> DeformOptions {
        self.falloff = falloff;
        self
    }

    /// Sets the deformation mode.
    pub fn mode(mut self, mode: DeformMode) -> DeformOptions {
        self.mode = mode;
        self
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Slot {
    weight: f32,
    /// 0-based FAP slot (Xface's idx); 0 means empty.
    fap: u8,
    /// The direction the FAP moves this vertex: the FAP's own (Xface's direction vector),
    /// or in the standard mode a lid vertex's own (see [`lids`]).
    dir: Vec3,
}

/// The weights of one mesh.
#[derive(Clone, Debug)]
struct MeshWeights {
    slots: Vec<[Slot; SLOTS]>,
}

/// Computes the per-vertex weights of a face once; then deforms it frame by frame.
#[derive(Clone, Debug)]
pub struct Deformer {
    weights: Vec<MeshWeights>,
    factors: [f32; FapId::COUNT],
    /// (mesh, centre) of the left and right eyes.
    eyes: [Option<(usize, [f32; 3])>; 2],
    head_pivot: [f32; 3],
    /// The largest translation a FAP may cause: the face's bounding diagonal.
    max_shift: f32,
    /// Influences dropped because all 8 slots of a vertex were taken.
    pub dropped: usize,
}

/// Turns the points about `pivot` by `m`.
pub(crate) fn turn(points: &mut [[f32; 3]], pivot: [f32; 3], m: Mat3) {
    let pivot = Vec3::from(pivot);
    for p in points {
        *p = (pivot + m * (Vec3::from(*p) - pivot)).to_array();
    }
}

/// The standard's rotations, right-handed about the model axes (x to the face's left, y up,
/// z out of the face): yaw about y, then pitch about x, then roll about z, applied in the
/// order roll, pitch, yaw (as `Mat3::from_euler(YXZ, ..)` composes them).
pub(crate) fn yaw_pitch_roll(yaw: f32, pitch: f32, roll: f32) -> Mat3 {
    Mat3::from_euler(EulerRot::YXZ, yaw, pitch, roll)
}

impl Deformer {
    /// Computes the weights of every bound feature point of `face`.
    pub fn new(face: &Face, opts: DeformOptions) -> Deformer {
        let mut weights: Vec<MeshWeights> = face
            .meshes
            .iter()
            .map(|m| MeshWeights {
                slots: vec![[Slot::default(); SLOTS]; m.vertex_count()],
            })
            .collect();
        let centre = |mesh: usize| {
            face.meshes[mesh]
                .bounds()
                .map(|(lo, hi)| Vec3::from(lo).midpoint(Vec3::from(hi)).to_array())
        };
        let eye = |item: &str| {
            face.bindings
                .iter()
                .find(|(_, i)| i == item)
                .and_then(|(m, _)| centre(*m).map(|c| (*m, c)))
        };
        // Eyes bound by name, or meshes whose names say so (the Song head has no binds).
        let named = |word: &str| {
            face.meshes
                .iter()
                .position(|m| m.name().to_ascii_lowercase().contains(word))
                .and_then(|m| centre(m).map(|c| (m, c)))
        };
        let eyes = [
            eye("LeftEye").or_else(|| named("eyeball_left")),
            eye("RightEye").or_else(|| named("eyeball_right")),
        ];
        let standard = opts.mode == DeformMode::Standard;
        let mut all = fields::raw(face, opts.falloff, standard);
        if standard {
            let adjacency = adjacency::of_meshes(face, &all);
            taper::taper(face, &mut all, &adjacency);
            slope::limit(face, &mut all, &adjacency, |f| {
                factor(f, &face.fapu, opts.units).abs()
            });
            fields::normalise(face, &mut all);
        }
        let mut dropped = 0;
        for field in &all {
            if standard && field.fap.info().motion == MotionKind::Rotation {
                // Rotations turn meshes (below); a translation of 1e-5 units per AU is
                // Xface's accident, not the standard's meaning.
                continue;
            }
            let slots = &mut weights[field.mesh].slots;
            let fap = field.fap.index() as u8;
            for &(v, w) in &field.weights {
                let row = &mut slots[v as usize];
                // In the standard mode a FAP takes one slot of a vertex, whatever number of
                // its fields reach it (the jaw and its riders): the weights add, as the
                // motions would, and no other FAP's field is dropped for want of a slot.
                let same = standard
                    .then(|| row.iter().position(|s| s.weight != 0.0 && s.fap == fap))
                    .flatten();
                match (same, row.iter().position(|s| s.weight == 0.0)) {
                    (Some(i), _) => row[i].weight += w,
                    (None, Some(i)) => {
                        row[i] = Slot {
                            weight: w,
                            fap,
                            dir: Vec3::from(field.fap.info().xface_direction),
                        }
                    }
                    (None, None) => dropped += 1,
                }
            }
        }
        let factors = std::array::from_fn(|i| factor(FapId::from_index(i), &face.fapu, opts.units));
        if standard {
            slide_lids(face, &eyes, &mut weights);
        }
        let head_pivot = FeaturePointId::new(7, 1)
            .and_then(|id| face.feature_point_position(id))
            .or_else(|| {
                face.meshes
                    .first()
                    .and_then(|m| m.bounds())
                    .map(|(lo, hi)| [(lo[0] + hi[0]) / 2.0, lo[1], (lo[2] + hi[2]) / 2.0])
            })
            .unwrap_or([0.0; 3]);
        let max_shift = face
            .bounds()
            .map_or(0.0, |(lo, hi)| Vec3::from(hi).distance(Vec3::from(lo)));
        Deformer {
            weights,
            factors,
            eyes,
            head_pivot,
            max_shift,
            dropped,
        }
    }

    /// The value of `fap` in `frame` as the deformer uses it: in model units (radians for
    /// angles), 0 when absent or not finite, clamped to the face's size (±π for angles), so
    /// that bad values never throw vertices out of the picture.
    pub fn motion(&self, frame: &Frame, fap: FapId) -> f32 {
        let v = frame.value_or_zero(fap) * self.factors[fap.index()];
        if !v.is_finite() {
            return 0.0;
        }
        let limit = if fap.info().unit == Some(fap_format::FapuKind::Au) {
            std::f32::consts::PI
        } else {
            self.max_shift
        };
        v.clamp(-limit, limit)
    }

    /// Deforms mesh `mesh` of the face for `frame`: writes `rest` moved by the frame into
    /// `out` (resized to fit). `rest` is the mesh's rest positions.
    pub fn apply(&self, frame: &Frame, mesh: usize, rest: &[[f32; 3]], out: &mut Vec<[f32; 3]>) {
        self.translate(frame, mesh, rest, out);
        for (k, eye) in self.eyes.iter().enumerate() {
            if let Some((m, c)) = eye
                && *m == mesh
            {
                let (yaw, pitch) = self.eye_angles(frame, k);
                if yaw != 0.0 || pitch != 0.0 {
                    turn(out, *c, yaw_pitch_roll(yaw, pitch, 0.0));
                }
            }
        }
        let (yaw, pitch, roll) = self.head_angles(frame);
        if pitch != 0.0 || yaw != 0.0 || roll != 0.0 {
            turn(out, self.head_pivot, yaw_pitch_roll(yaw, pitch, roll));
        }
    }

    /// The first step of [`Deformer::apply`]: `rest` moved by the frame's translation
    /// fields only, before the eyes and the head turn. It is linear in the FAP values
    /// (each FAP adds its own field times [`Deformer::motion`]).
    pub fn translate(
        &self,
        frame: &Frame,
        mesh: usize,
        rest: &[[f32; 3]],
        out: &mut Vec<[f32; 3]>,
    ) {
        out.clear();
        out.extend_from_slice(rest);
        if let Some(w) = self.weights.get(mesh) {
            // Once a frame, not once a slot: the values in model units.
            let moves: [f32; FapId::COUNT] =
                std::array::from_fn(|i| self.motion(frame, FapId::from_index(i)));
            for (p, slots) in out.iter_mut().zip(&w.slots) {
                let mut q = Vec3::from(*p);
                for s in slots.iter().filter(|s| s.fap != 0) {
                    let f = moves[usize::from(s.fap)];
                    if f != 0.0 {
                        q += s.dir * (f * s.weight);
                    }
                }
                *p = q.to_array();
            }
        }
    }

    /// The meshes turned as the left and right eyes (FAPs 23/25 and 24/26), each with the
    /// centre it turns about.
    pub fn eyes(&self) -> [Option<(usize, [f32; 3])>; 2] {
        self.eyes
    }

    /// The point every mesh turns about for FAPs 48-50.
    pub fn head_pivot(&self) -> [f32; 3] {
        self.head_pivot
    }

    /// The (yaw, pitch) of eye `k` (0 left, 1 right), radians.
    fn eye_angles(&self, frame: &Frame, k: usize) -> (f32, f32) {
        eye_angles(|f| self.motion(frame, f), k)
    }

    /// The head's (yaw, pitch, roll), radians.
    fn head_angles(&self, frame: &Frame) -> (f32, f32, f32) {
        head_angles(|f| self.motion(frame, f))
    }

    /// The turn of eye `k` (0 left, 1 right) for `frame`, about its centre, as a unit
    /// quaternion `[x, y, z, w]` (the rotation [`Deformer::apply`] applies).
    pub fn eye_rotation(&self, frame: &Frame, k: usize) -> [f32; 4] {
        let (yaw, pitch) = self.eye_angles(frame, k);
        glam::Quat::from_euler(EulerRot::YXZ, yaw, pitch, 0.0)
            .normalize()
            .to_array()
    }

    /// The head's turn for `frame`, about [`Deformer::head_pivot`], as a unit quaternion
    /// `[x, y, z, w]` (the rotation [`Deformer::apply`] applies).
    pub fn head_rotation(&self, frame: &Frame) -> [f32; 4] {
        let (yaw, pitch, roll) = self.head_angles(frame);
        glam::Quat::from_euler(EulerRot::YXZ, yaw, pitch, roll)
            .normalize()
            .to_array()
    }
}

/// Gives every vertex of the eyelid FAPs' fields near an eyeball its own direction, along the
/// eyeball's surface ([`lids`]): the spheres are fitted to the rest positions of the meshes
/// that turn as the eyes, whose own vertices keep their directions.
fn slide_lids(face: &Face, eyes: &[Option<(usize, [f32; 3])>; 2], weights: &mut [MeshWeights]) {
    let eye_meshes: Vec<usize> = eyes.iter().flatten().map(|(m, _)| *m).collect();
    let eyeballs = eyeballs(face, eyes);
    if eyeballs.is_empty() {
        return;
    }
    for (m, (mesh, w)) in face.meshes.iter().zip(weights).enumerate() {
        if eye_meshes.contains(&m) {
            continue;
        }
        for (rest, row) in mesh.positions().iter().zip(&mut w.slots) {
            for s in row.iter_mut().filter(|s| s.fap != 0) {
                let fap = FapId::from_index(usize::from(s.fap));
                if lids::slides(fap) || slope::spreads(fap) {
                    s.dir = lids::direction(fap, s.dir, Vec3::from(*rest), &eyeballs);
                }
            }
        }
    }
}

/// The spheres of the meshes that turn as the eyes, fitted to their rest positions.
fn eyeballs(face: &Face, eyes: &[Option<(usize, [f32; 3])>; 2]) -> Vec<lids::Eyeball> {
    eyes.iter()
        .flatten()
        .filter_map(|&(m, _)| lids::Eyeball::fit(face.meshes[m].positions()))
        .collect()
}

/// Eye `k`'s (yaw, pitch), radians, from `angle` (a FAP's turn): FAPs 23 and 25 for the left
/// eye, 24 and 26 for the right. The one home of that mapping, for the deformer and the rig
/// of a glTF head.
pub(crate) fn eye_angles(angle: impl Fn(FapId) -> f32, k: usize) -> (f32, f32) {
    let at = |n: u8| FapId::new(n).map_or(0.0, &angle);
    if k == 0 {
        (at(23), at(25))
    } else {
        (at(24), at(26))
    }
}

/// The head's (yaw, pitch, roll), radians, from `angle` (a FAP's turn): FAPs 49, 48, 50.
pub(crate) fn head_angles(angle: impl Fn(FapId) -> f32) -> (f32, f32, f32) {
    let at = |n: u8| FapId::new(n).map_or(0.0, &angle);
    (at(49), at(48), at(50))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wild_values_stay_within_the_face() {
        let face = crate::builtin::face().expect("the built-in face");
        let d = Deformer::new(&face, DeformOptions::default());
        let (lo, hi) = face.bounds().expect("bounds");
        let size = d.max_shift;
        let mut frame = Frame::new(0);
        for (n, v) in [
            (3u8, 1e38f32),
            (12, -1e38),
            (48, 1e30),
            (31, f32::NAN),
            (19, f32::INFINITY),
        ] {
            frame
                .set(FapId::new(n).expect("fap"), v)
                .expect("a low-level FAP");
        }
        let mut out = Vec::new();
        for (k, m) in face.meshes.iter().enumerate() {
            d.apply(&frame, k, m.positions(), &mut out);
            // The skin: every vertex finite and within three face sizes of the face
            // (anchor vertices of the other parts are far away by design).
            for p in &out {
                for i in 0..3 {
                    assert!(p[i].is_finite(), "{}: {p:?}", m.name());
                    if k == 0 {
                        assert!(
                            p[i] > lo[i] - 3.0 * size && p[i] < hi[i] + 3.0 * size,
                            "{p:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn lid_vertices_near_an_eyeball_slide_over_it_in_the_standard_mode_only() {
        let face = crate::builtin::face().expect("the built-in face");
        let standard = Deformer::new(&face, DeformOptions::default());
        let xface = Deformer::new(&face, DeformOptions::default().mode(DeformMode::Xface));
        let (_, ball) = face.mesh("eyeball_left").expect("an eyeball");
        let eye = lids::Eyeball::fit(ball.positions()).expect("a sphere");
        let fap = FapId::CLOSE_T_L_EYELID;
        let table = Vec3::from(fap.info().xface_direction);
        let (m, lid) = face.mesh("lid_upper_left").expect("a lid");
        let slot = |d: &Deformer, v: usize| {
            d.weights[m].slots[v]
                .iter()
                .find(|s| s.weight != 0.0 && usize::from(s.fap) == fap.index())
                .copied()
        };
        let mut slid = 0;
        for (v, rest) in lid.positions().iter().enumerate() {
            let rest = Vec3::from(*rest);
            if let Some(s) = slot(&xface, v) {
                assert_eq!(s.dir, table, "Xface's direction, bit for bit");
            }
            let Some(s) = slot(&standard, v) else {
                continue;
            };
            // The same vertical motion everywhere, none sideways.
            assert_eq!(
                (s.dir.x, s.dir.y),
                (table.x, table.y),
                "vertex {v}: {}",
                s.dir
            );
            let normal = rest - eye.centre;
            let r = normal.length() / eye.radius;
            if r < lids::NEAR && normal.z >= lids::FRONT * normal.length() {
                assert!(
                    s.dir.dot(normal).abs() < 1e-4 * normal.length(),
                    "vertex {v}: {}",
                    s.dir
                );
                slid += 1;
            } else if r >= lids::FAR {
                assert_eq!(s.dir, table, "vertex {v}, {r} radii out");
            }
        }
        assert!(slid > 10, "{slid} vertices slide");
    }

    #[test]
    fn rotations_follow_the_standard_directions() {
        let turned =
            |p: [f32; 3], yaw, pitch, roll| yaw_pitch_roll(yaw, pitch, roll) * Vec3::from(p);
        // yaw left: the gaze (+z) turns toward +x (the face's left).
        assert!(turned([0.0, 0.0, 1.0], 0.1, 0.0, 0.0).x > 0.0);
        // pitch down: the gaze turns toward -y.
        assert!(turned([0.0, 0.0, 1.0], 0.0, 0.1, 0.0).y < 0.0);
        // roll right: the top of the head (+y) moves toward -x (the face's right).
        assert!(turned([0.0, 1.0, 0.0], 0.0, 0.0, 0.1).x < 0.0);
        // Roll first, then pitch, then yaw: the head's forward axis after a roll alone
        // stays +z; after roll and yaw it is the yawed one.
        let g = turned([0.0, 0.0, 1.0], 0.3, 0.0, 0.5);
        assert!((g.x - 0.3f32.sin()).abs() < 1e-6 && g.y.abs() < 1e-6);
        // Pivoting: the pivot stays put.
        let mut pts = [[1.0, 2.0, 3.0]];
        turn(&mut pts, [1.0, 2.0, 3.0], yaw_pitch_roll(0.4, 0.2, 0.1));
        assert_eq!(pts, [[1.0, 2.0, 3.0]]);
    }
}
