//! Lids that slide over the eyeballs (the standard mode).
//!
//! The eyelid FAPs 19-22 (`close_t_l_eyelid` … `close_b_r_eyelid`) move their feature
//! points along y. Moved straight, a lid vertex near an eyeball goes into it: the lower lids
//! of Song's anger (raised 650 IRISD) went an eighth of an eyeball radius in. So each vertex
//! of those FAPs' fields that rests near an eyeball gets its own direction: the FAP's
//! direction u projected along the face's forward axis (z) onto the plane tangent to the
//! eyeball's sphere at the vertex (normal n = rest − centre), `u + t·ẑ` with
//! `t = −(u·n) / n_z`. The vertex keeps its motion across the face (x and y, so every
//! feature point still moves exactly value × FAPU along u) and only its depth follows the
//! eyeball: forward where the lid rolls over the front of the eye, back where it rolls
//! under. That is the lid turning about the eyeball's horizontal axis, to first order; the
//! motion stays linear in the value (a constant direction per vertex), and a vertex moved
//! along its tangent plane by any amount only gets farther from the centre, so it never
//! enters the sphere. (The orthogonal projection would also slide the corners of the lids
//! sideways, away from the corners of the eye that stay put, and fold the lid there.)
//!
//! The tilt t is the tangent of the vertex's elevation seen from the side, at most
//! [`MAX_TILT`] (it grows without bound toward the top and bottom of the eyeball). The
//! direction replaces the FAP's (for the upper lids Xface's `(0, −1, 0.5)`, whose forward
//! half was a rough version of the same idea) fully within [`NEAR`] eyeball radii of the
//! centre and where the normal points forward by [`FRONT`] or more; between NEAR and [`FAR`]
//! radii and between 0 and FRONT the two blend smoothly, so that the skin around the eye
//! (the brow dragged by the zone) keeps the FAP's direction and nothing tears.

use fap_format::FapId;
use glam::Vec3;

use crate::smoothstep::smoothstep;

/// Within this many eyeball radii of its centre, a lid vertex slides over the eyeball.
pub(super) const NEAR: f32 = 1.3;

/// Beyond this many eyeball radii, a vertex keeps its FAP's direction.
pub(super) const FAR: f32 = 1.6;

/// A vertex whose normal from the eyeball's centre points forward (+z) by at least this
/// slides fully; one at or behind the centre's plane keeps its FAP's direction.
pub(super) const FRONT: f32 = 0.25;

/// The largest tilt of a lid vertex's direction across the FAP's (the tangent of 63°).
pub(super) const MAX_TILT: f32 = 2.0;

/// Whether `fap` is an eyelid FAP (19-22), whose fields slide over the eyeballs.
pub(super) fn slides(fap: FapId) -> bool {
    (19..=22).contains(&fap.number())
}

/// An eyeball's sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Eyeball {
    pub centre: Vec3,
    pub radius: f32,
}

impl Eyeball {
    /// The sphere of an eyeball mesh's rest positions (see [`crate::sphere::fit`]).
    pub fn fit(positions: &[[f32; 3]]) -> Option<Eyeball> {
        crate::sphere::fit(positions).map(|(c, radius)| Eyeball {
            centre: Vec3::from(c),
            radius,
        })
    }

    /// How much a vertex resting at `rest` slides over this eyeball: 1 within [`NEAR`]
    /// radii and [`FRONT`] in front, 0 beyond [`FAR`] or behind the centre, smooth between.
    fn share(&self, rest: Vec3) -> f32 {
        let d = rest - self.centre;
        let r = d.length() / self.radius;
        if !r.is_finite() || r >= FAR {
            return 0.0;
        }
        let forward = if r > 0.0 { d.z / d.length() } else { 0.0 };
        (1.0 - smoothstep(NEAR, FAR, r)) * smoothstep(0.0, FRONT, forward)
    }
}

/// The direction `u` (a unit vector across z) projected along z onto the plane tangent to
/// the eyeball's sphere at `rest`: `u + t·ẑ`, its tilt t at most [`MAX_TILT`]. `u` itself
/// where the normal does not point forward or backward (the rim of the eyeball seen from
/// the front).
pub(super) fn tangent(eye: &Eyeball, rest: Vec3, u: Vec3) -> Vec3 {
    let n = (rest - eye.centre).normalize_or_zero();
    if n.z.abs() < 1e-6 {
        return u;
    }
    let tilt = -n.dot(u) / n.z;
    u + Vec3::Z * tilt.clamp(-MAX_TILT, MAX_TILT)
}

/// The direction of `fap` (an eyelid FAP, see [`slides`]) at a vertex resting at `rest`:
/// `old` (the FAP's direction in the table) blended with the tangent direction over the
/// eyeball it slides over most ([`tangent`] of the FAP's unit direction, scaled to `old`'s
/// component along it). `old` when no eyeball is near.
pub(super) fn direction(fap: FapId, old: Vec3, rest: Vec3, eyeballs: &[Eyeball]) -> Vec3 {
    let Some(u) = fap.info().unit_vector().map(Vec3::from) else {
        return old;
    };
    let best = eyeballs
        .iter()
        .map(|e| (e, e.share(rest)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match best {
        Some((eye, s)) if s > 0.0 => {
            let bent = tangent(eye, rest, u) * old.dot(u);
            old + s * (bent - old)
        }
        _ => old,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fap(n: u8) -> FapId {
        FapId::new(n).expect("fap")
    }

    const EYE: Eyeball = Eyeball {
        centre: Vec3::new(1.0, 2.0, 3.0),
        radius: 2.0,
    };

    /// A point `r` radii from the eye's centre, at `elevation` radians above its front
    /// (the yz plane, in front).
    fn at(r: f32, elevation: f32) -> Vec3 {
        aside(r, elevation, 0.0)
    }

    /// A point `r` radii from the eye's centre, at `elevation` radians above its front and
    /// `azimuth` radians to the face's left (+x).
    fn aside(r: f32, elevation: f32, azimuth: f32) -> Vec3 {
        let (s, c) = elevation.sin_cos();
        EYE.centre + r * EYE.radius * Vec3::new(c * azimuth.sin(), s, c * azimuth.cos())
    }

    #[test]
    fn a_lid_vertex_slides_along_the_eyeball_and_keeps_its_vertical_motion() {
        for n in [19, 20, 21, 22] {
            let f = fap(n);
            let old = Vec3::from(f.info().xface_direction);
            let u = Vec3::from(f.info().unit_vector().expect("a direction"));
            for (elevation, azimuth) in [-0.9f32, -0.5, -0.1, 0.0, 0.3, 0.8]
                .into_iter()
                .flat_map(|e| [(e, 0.0), (e, 0.7), (e, -0.8)])
            {
                let rest = aside(1.1, elevation, azimuth);
                let dir = direction(f, old, rest, &[EYE]);
                let normal = rest - EYE.centre;
                // Tangent to the sphere, with the same motion along the FAP's direction and
                // none sideways: only the depth changes.
                assert!(
                    dir.dot(normal).abs() < 1e-4 * normal.length(),
                    "{n} {elevation} {azimuth}: {dir}"
                );
                assert!((dir.dot(u) - old.dot(u)).abs() < 1e-6, "{n}: {dir}");
                assert_eq!(dir.x, 0.0, "{n}: {dir}");
                // Any amount of it keeps the vertex outside the sphere.
                for value in [-30.0f32, -3.0, 3.0, 30.0] {
                    let moved = rest + value * dir;
                    assert!(moved.distance(EYE.centre) >= rest.distance(EYE.centre) - 1e-4);
                }
                // Tilted by the tangent of the elevation seen from the side.
                let side = elevation.tan() / azimuth.cos();
                assert!((dir.z.abs() - side.abs()).abs() < 1e-4, "{dir}");
            }
        }
        // The upper lid above the front moves down and forward, the lower lid below it up
        // and forward.
        let down = direction(
            fap(19),
            Vec3::from(fap(19).info().xface_direction),
            at(1.1, 0.5),
            &[EYE],
        );
        assert!(down.y < 0.0 && down.z > 0.0, "{down}");
        let up = direction(fap(21), Vec3::Y, at(1.1, -0.5), &[EYE]);
        assert!(up.y > 0.0 && up.z > 0.0, "{up}");
    }

    #[test]
    fn far_and_hind_vertices_keep_the_faps_direction_and_the_blend_is_smooth() {
        let f = fap(19);
        let old = Vec3::from(f.info().xface_direction);
        // Beyond FAR radii, or behind the centre: the old direction, exactly.
        assert_eq!(direction(f, old, at(FAR + 0.01, 0.3), &[EYE]), old);
        assert_eq!(
            direction(f, old, EYE.centre + Vec3::new(0.0, 2.0, -1.0), &[EYE]),
            old
        );
        assert_eq!(direction(f, old, at(1.1, 0.3), &[]), old);
        // From NEAR to FAR the direction goes from the tangent to the old one without a jump.
        let mut last = direction(f, old, at(1.0, 0.3), &[EYE]);
        let steps = 200;
        for i in 1..=steps {
            let r = 1.0 + (FAR + 0.1 - 1.0) * i as f32 / steps as f32;
            let dir = direction(f, old, at(r, 0.3), &[EYE]);
            assert!(dir.distance(last) < 0.05, "a jump at {r}: {last} to {dir}");
            assert!((dir.y - old.y).abs() < 1e-6, "{dir}");
            last = dir;
        }
        // Near the top pole the tilt is bounded.
        let top = direction(f, old, at(1.1, 1.5), &[EYE]);
        assert!(top.is_finite() && top.z <= MAX_TILT + 1e-4, "{top}");
    }

    #[test]
    fn only_the_eyelid_faps_slide() {
        let sliding: Vec<u8> = (1..=68).filter(|&n| slides(fap(n))).collect();
        assert_eq!(sliding, [19, 20, 21, 22]);
    }
}
