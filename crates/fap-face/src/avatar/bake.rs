//! A stream's frames as keyframes of an avatar's animation.

use fap_format::fap::Frame;

use super::targets::TargetKind;
use super::{Avatar, Error};

/// Keyframes of one animation of an [`Avatar`]: at each frame's time, the weight of every
/// morph target (the FAP targets carry the frame; the ARKit and Oculus ones stay 0, so
/// that the sum is the deformation itself), the head's turn and each eye's.
///
/// The weight of a FAP target is the FAP's value (after the standard's fill, as the
/// renderer fills it) over [`super::FAP_VALUE_PER_WEIGHT`], clamped as the deformer clamps
/// it. Keyframes are interpolated linearly: at a frame's time a player shows exactly that
/// frame, and between frames the deformation of the linearly interpolated FAP values (the
/// translations are linear in them) with the turns slerped.
#[derive(Clone, Debug)]
pub struct Bake<'a> {
    avatar: &'a Avatar,
    filled: Frame,
    /// Seconds, increasing.
    pub(super) times_s: Vec<f32>,
    /// `targets` weights per keyframe.
    pub(super) weights: Vec<f32>,
    /// The head's turn per keyframe, `[x, y, z, w]`.
    pub(super) head: Vec<[f32; 4]>,
    /// Each eye's turn per keyframe.
    pub(super) eyes: [Vec<[f32; 4]>; 2],
}

impl<'a> Bake<'a> {
    pub(super) fn new(avatar: &'a Avatar) -> Result<Bake<'a>, Error> {
        if !avatar
            .targets()
            .iter()
            .any(|t| matches!(t.kind, TargetKind::Fap(_)))
        {
            return Err(Error::NoFapTargets);
        }
        Ok(Bake {
            avatar,
            filled: Frame::new(0),
            times_s: Vec::new(),
            weights: Vec::new(),
            head: Vec::new(),
            eyes: [Vec::new(), Vec::new()],
        })
    }

    /// The avatar this bake animates.
    pub fn avatar(&self) -> &'a Avatar {
        self.avatar
    }

    /// The number of keyframes.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// True before the first keyframe.
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }

    /// Adds `frame` as the keyframe at `time_s` seconds.
    ///
    /// # Errors
    /// The time is not finite or, as a 32-bit float, not after the last keyframe's
    /// ([`Error::TimeNotIncreasing`]); nothing is added then.
    pub fn push(&mut self, time_s: f64, frame: &Frame) -> Result<(), Error> {
        let t = next_keyframe_time(&self.times_s, time_s)?;
        let frame = if self.avatar.fill {
            self.filled.clone_from(frame);
            fap_format::fap::fill::standard(&mut self.filled);
            &self.filled
        } else {
            frame
        };
        let deformer = &self.avatar.deformer;
        let targets = &self.avatar.targets;
        self.weights.extend(
            targets
                .list
                .iter()
                .zip(&targets.per_weight)
                .map(|(t, &per)| match t.kind {
                    TargetKind::Fap(fap) if per != 0.0 => deformer.motion(frame, fap) / per,
                    _ => 0.0,
                }),
        );
        self.head.push(deformer.head_rotation(frame));
        for (k, eye) in self.eyes.iter_mut().enumerate() {
            eye.push(deformer.eye_rotation(frame, k));
        }
        self.times_s.push(t);
        Ok(())
    }
}

/// `time_s` as the next keyframe's time after `times_s`: as a 32-bit float, finite and
/// after the last one.
///
/// # Errors
/// [`Error::TimeNotIncreasing`] otherwise.
pub(crate) fn next_keyframe_time(times_s: &[f32], time_s: f64) -> Result<f32, Error> {
    let t = time_s as f32;
    if t.is_finite() && times_s.last().is_none_or(|&last| t > last) {
        Ok(t)
    } else {
        Err(Error::TimeNotIncreasing {
            frame: times_s.len(),
            time_s,
        })
    }
}
