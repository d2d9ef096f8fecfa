//! A face as a glTF 2.0 avatar (one binary `.glb`), and FAP streams baked into its
//! animation.
//!
//! - [`Avatar`]: a face with its morph targets, made once: the 52 ARKit shapes and the 15
//!   Oculus visemes, each the displacement this crate's own [`Deformer`] gives that shape's
//!   FAP recipe, and optionally ([`MorphSet::Faps`]) one target per translational FAP.
//! - [`Bake`]: a stream's frames as keyframes of that avatar: the FAP targets' weights,
//!   the head's turn (FAPs 48-50) and the eyes' (23-26).
//! - [`Avatar::to_glb`]: the GLB, with the animation when a bake is given.
//! - [`HeadBake`]: a stream baked onto a user's own glTF head, as the weights of its
//!   ARKit, Oculus or VRM targets and the turns of its head and eye nodes, written back as
//!   the same file with one animation more.
//!
//! The node layout: a `head` node at the head's pivot (the point [`Deformer`] turns the
//! head about) holds one node per mesh, and the eyes' nodes `LeftEye` and `RightEye` at
//! their eyeballs' centres. Each mesh is stored relative to its node, so that turning the
//! node turns it as the deformer does. `docs/gltf.md` describes the file.
//!
//! ```
//! use fap_face::avatar::{Avatar, AvatarOptions, MorphSet};
//! use fap_format::{FapId, fap::Frame};
//!
//! let face = fap_face::builtin::face()?;
//! let avatar = Avatar::new(&face, AvatarOptions::default().morphs(MorphSet::Faps));
//! let mut bake = avatar.bake()?;
//! let mut frame = Frame::new(0);
//! frame.set(FapId::OPEN_JAW, 400.0)?;
//! bake.push(0.0, &frame)?;
//! let glb = avatar.to_glb(Some(&bake))?;
//! assert_eq!(&glb[..4], b"glTF");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bake;
mod error;
mod glb;
mod head_bake;
mod targets;

pub use bake::Bake;
pub use error::Error;
pub use head_bake::HeadBake;
pub use targets::{
    FAP_VALUE_PER_WEIGHT, MorphSet, NEGLIGIBLE_SHARE, TH_STAND_IN, Target, TargetKind,
};

use crate::deform::{DeformOptions, Deformer};
use crate::face::Face;
use crate::mesh::Mesh;
use crate::texture::Texture;

/// How an avatar is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct AvatarOptions {
    /// The deformation the targets are made with. Default: [`DeformOptions::default`].
    pub deform: DeformOptions,
    /// Which targets. Default: [`MorphSet::Rig`].
    pub morphs: MorphSet,
    /// Apply the standard's left/right and inner/outer fill to each frame (the rig shapes'
    /// and a bake's), as the renderer does. Default: true.
    pub fill: bool,
}

impl Default for AvatarOptions {
    fn default() -> Self {
        AvatarOptions {
            deform: DeformOptions::default(),
            morphs: MorphSet::Rig,
            fill: true,
        }
    }
}

impl AvatarOptions {
    /// Sets the deformation.
    #[must_use]
    pub fn deform(mut self, deform: DeformOptions) -> AvatarOptions {
        self.deform = deform;
        self
    }

    /// Sets the targets.
    #[must_use]
    pub fn morphs(mut self, morphs: MorphSet) -> AvatarOptions {
        self.morphs = morphs;
        self
    }

    /// Sets whether frames are filled.
    #[must_use]
    pub fn fill(mut self, fill: bool) -> AvatarOptions {
        self.fill = fill;
        self
    }
}

/// Which node a mesh hangs from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    /// Turns with the head only.
    Head,
    /// Turns as eye 0 (left) or 1 (right), and with the head.
    Eye(usize),
}

/// A face with its morph targets, ready to write as a GLB or to bake streams into.
#[derive(Clone, Debug)]
pub struct Avatar {
    meshes: Vec<Mesh>,
    textures: Vec<Option<Texture>>,
    roles: Vec<Role>,
    deformer: Deformer,
    fill: bool,
    targets: targets::Targets,
}

impl Avatar {
    /// Computes the targets of `face`.
    pub fn new(face: &Face, opts: AvatarOptions) -> Avatar {
        let deformer = Deformer::new(face, opts.deform);
        let targets = targets::compute(face, &deformer, opts.morphs, opts.fill);
        let eyes = deformer.eyes();
        let roles = (0..face.meshes.len())
            .map(
                |k| match eyes.iter().position(|e| e.is_some_and(|(m, _)| m == k)) {
                    Some(e) => Role::Eye(e),
                    None => Role::Head,
                },
            )
            .collect();
        Avatar {
            meshes: face.meshes.clone(),
            textures: face.textures.clone(),
            roles,
            deformer,
            fill: opts.fill,
            targets,
        }
    }

    /// The morph targets, in their order in the file.
    pub fn targets(&self) -> &[Target] {
        &self.targets.list
    }

    /// An empty bake of this avatar, to push frames into.
    ///
    /// # Errors
    /// The avatar has no FAP targets ([`Error::NoFapTargets`]).
    pub fn bake(&self) -> Result<Bake<'_>, Error> {
        Bake::new(self)
    }

    /// The avatar as a GLB: meshes, materials, PNG textures, nodes, morph targets, and the
    /// bake's animation when one is given.
    ///
    /// # Errors
    /// No mesh has a triangle, a texture cannot be encoded, the bake is of another avatar
    /// or empty, or the file would pass 4 GiB.
    pub fn to_glb(&self, bake: Option<&Bake<'_>>) -> Result<Vec<u8>, Error> {
        glb::write(self, bake)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fap_format::FapId;
    use fap_format::fap::Frame;

    #[test]
    fn the_builtin_face_has_every_rig_target_and_the_fap_ones() {
        let face = crate::builtin::face().expect("the built-in face");
        let rig = Avatar::new(&face, AvatarOptions::default());
        assert_eq!(rig.targets().len(), 52 + 15);
        assert_eq!(rig.targets()[0].name, "eyeBlinkLeft");
        assert!(rig.targets().iter().any(|t| t.name == "viseme_sil"));
        assert!(rig.bake().is_err(), "no FAP targets to bake into");
        let all = Avatar::new(&face, AvatarOptions::default().morphs(MorphSet::Faps));
        let faps: Vec<&Target> = all
            .targets()
            .iter()
            .filter(|t| matches!(t.kind, TargetKind::Fap(_)))
            .collect();
        // Every low-level FAP but the seven rotations.
        assert_eq!(faps.len(), 66 - 7);
        assert!(faps.iter().any(|t| t.name == "fap_3_open_jaw"));
        // jawOpen moves the chin; viseme_sil moves nothing.
        let jaw = all.targets().iter().position(|t| t.name == "jawOpen");
        let sil = all.targets().iter().position(|t| t.name == "viseme_sil");
        let moved = |i: Option<usize>| {
            all.targets.moves[i.expect("a target")]
                .iter()
                .map(Vec::len)
                .sum::<usize>()
        };
        assert!(moved(jaw) > 10);
        assert_eq!(moved(sil), 0);
    }

    #[test]
    fn the_gltf_crate_reads_and_validates_what_is_written() {
        let face = crate::builtin::face().expect("the built-in face");
        let avatar = Avatar::new(&face, AvatarOptions::default().morphs(MorphSet::Faps));
        let mut bake = avatar.bake().expect("FAP targets");
        let mut f = Frame::new(0);
        f.set(FapId::OPEN_JAW, 300.0).expect("low level");
        bake.push(0.0, &f).expect("first");
        f.set(FapId::new(49).expect("yaw"), 20000.0)
            .expect("low level");
        bake.push(0.04, &f).expect("second");
        let glb = avatar.to_glb(Some(&bake)).expect("written");
        let gltf = gltf::Gltf::from_slice(&glb).expect("a valid glTF");
        let names: Vec<&str> = gltf.nodes().filter_map(|n| n.name()).collect();
        for n in ["head", "LeftEye", "RightEye", "skin"] {
            assert!(names.contains(&n), "{names:?}");
        }
        let skin = gltf
            .meshes()
            .find(|m| m.name() == Some("skin"))
            .expect("skin");
        let targets = skin
            .primitives()
            .next()
            .expect("a primitive")
            .morph_targets()
            .count();
        assert_eq!(targets, avatar.targets().len());
        // Every target is sparse, dense, or the shared zero; at least one of each kind.
        let sparse = gltf
            .accessors()
            .filter(|a| a.sparse().is_some_and(|s| s.count() > 1))
            .count();
        assert!(sparse > 0);
        let anim = gltf.animations().next().expect("the bake");
        assert_eq!(anim.name(), Some("fap"));
        // One weights channel per mesh node, the head's turn and each eye's.
        assert_eq!(anim.channels().count(), gltf.meshes().count() + 3);
    }

    #[test]
    fn a_bake_refuses_times_that_do_not_increase() {
        let face = crate::builtin::face().expect("the built-in face");
        let avatar = Avatar::new(&face, AvatarOptions::default().morphs(MorphSet::Faps));
        let mut bake = avatar.bake().expect("FAP targets");
        assert!(matches!(avatar.to_glb(Some(&bake)), Err(Error::NoFrames)));
        let mut f = Frame::new(0);
        f.set(FapId::OPEN_JAW, 300.0).expect("low level");
        bake.push(0.0, &f).expect("first");
        bake.push(0.04, &f).expect("second");
        assert!(matches!(
            bake.push(0.04, &f),
            Err(Error::TimeNotIncreasing { frame: 2, .. })
        ));
        assert!(bake.push(f64::NAN, &f).is_err());
        assert_eq!(bake.len(), 2);
        let other = avatar.clone();
        assert!(matches!(other.to_glb(Some(&bake)), Err(Error::ForeignBake)));
    }
}
