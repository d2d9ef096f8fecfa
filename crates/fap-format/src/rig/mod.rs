//! FAP streams as the rigs avatars use today, and back: Apple's 52 ARKit blendshapes with
//! Live Link Face's head and eye rotations, the 15 Oculus visemes, VRM 1.0's expressions
//! and Rhubarb Lip Sync's mouth shapes.
//!
//! The mappings are data, each row with its source: `data/rig/arkit.tsv` gives every ARKit
//! shape as a FAP recipe grounded in FACS action units (Greta's MPEG-4 AU library), scaled
//! in FAPU so that a weight means the same motion on every face; `data/rig/visemes.tsv`
//! ties the paper's 20 visemes to the Oculus, Rhubarb and VRM mouth shapes and gives each a
//! prototype mouth, from which any frame is read. `docs/rigs.md` writes them up, with the
//! round-trip errors.
//!
//! - [`ArkitMap`]: FAP frame <-> [`ArkitFrame`], one frame at a time.
//! - [`VisemeTable`]: the Oculus, Rhubarb and VRM mouth of a frame ([`VisemeTable::nearest`],
//!   [`VisemeTable::oculus_weights`]), and of a paper viseme ([`VisemeTable::by_label`]).
//! - [`VrmFrame`]: VRM 1.0 expression weights.
//! - [`live_link`]: Live Link Face's CSV, written and read a row at a time.
//! - [`json`] (feature `serde`): the `arkit-json`, `vrm-json`, `talkinghead-json` and
//!   `rhubarb-json` forms.
//! - [`RigWriter`] (feature `serde`): any rig form a frame at a time, reading expressions
//!   through an [`ExpressionLayer`] and taking cues from a [`CueTrack`] where given.
//!
//! ```
//! use fap_format::{fap::Frame, rig::{ArkitMap, ArkitShape}, FapId};
//!
//! let mut frame = Frame::new(0);
//! frame.set(FapId::OPEN_JAW, 512.0).expect("a low-level FAP");
//! let rig = ArkitMap::standard().to_arkit(&frame);
//! assert!((rig.weight(ArkitShape::JawOpen) - 0.5).abs() < 1e-6);
//! let back = ArkitMap::standard().to_fap(&rig, 0);
//! assert_eq!(back.get(FapId::OPEN_JAW), Some(512.0));
//! ```

mod arkit;
mod recipe;
mod visemes;
mod vrm;
#[cfg(feature = "serde")]
mod writer;

pub mod cues;
#[cfg(feature = "serde")]
pub mod json;
pub mod live_link;

pub use arkit::{
    ARKIT_TABLE, ArkitFrame, ArkitMap, ArkitReader, ArkitShape, ROTATION_UNIT_RAD, Rotation,
};
pub use recipe::{RecipeError, RecipeRow, Recipes};
pub use visemes::{
    MouthFeatures, OculusViseme, RhubarbShape, SOFT_WIDTH, VISEME_TABLE, VisemeRow, VisemeTable,
    VrmVowel, mouth_features, mouth_frame,
};
pub use vrm::{Emotions, VrmExpression, VrmFrame};
#[cfg(feature = "serde")]
pub use writer::{CueTrack, ExpressionLayer, RigWriter};
