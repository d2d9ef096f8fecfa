//! `--face HEAD.glb`: a glTF head driven by its morph targets, rendered or baked.

use std::path::Path;
use std::sync::Arc;

use fap_blend::emotion::ExpressionReader;
use fap_blend::model::Model;
use fap_face::avatar::HeadBake;
use fap_face::load::gltf::{self, EmotionReader, GlbOptions, MorphRig};
use fap_face::render::Scene;
use fap_format::fap::Frame;
use fap_tools::exit::Failure;
use fap_tools::output::write_atomic;

/// Loads the head at `path` into a scene, and says on standard error (once) what it lacks
/// and what was approximated.
///
/// # Errors
/// The file cannot be read (exit 2) or is not a head that can be driven (exit 1).
pub fn scene(path: &Path) -> Result<Scene, Failure> {
    let name = path.display();
    let head = gltf::open(path, GlbOptions::default()).map_err(|e| not_a_head(path, &e))?;
    warn(path, &head.warnings);
    let (face, rig) = head
        .into_face()
        .map_err(|e| Failure::invalid(format!("{name}: {e}")))?;
    note_missing(path, &rig);
    let rig = match emotions() {
        Some(reader) => rig.with_emotions(reader),
        None => rig,
    };
    Scene::with_rig(face, rig).map_err(|e| Failure::invalid(format!("{name}: {e}")))
}

/// `-o OUT.glb` with `--face HEAD.glb`: the head's own file with `frames` as one animation
/// more, frame `k` at `(first + k) / fps` seconds.
///
/// # Errors
/// The head cannot be read (exit 2) or driven (exit 1), a frame's time does not increase
/// (exit 1), or the output cannot be written (exit 2).
pub fn bake(
    path: &Path,
    fill: bool,
    stream: &str,
    fps: f64,
    first: u32,
    frames: &[Frame],
    out: &Path,
) -> Result<(), Failure> {
    let name = path.display();
    let bake = HeadBake::open(path, GlbOptions::default()).map_err(|e| not_a_head(path, &e))?;
    note_missing(path, bake.rig());
    let mut bake = match emotions() {
        Some(reader) => bake.with_emotions(reader),
        None => bake,
    }
    .with_fill(fill);
    for (k, frame) in frames.iter().enumerate() {
        let time_s = (f64::from(first) + k as f64) / fps;
        bake.push(time_s, frame)
            .map_err(|e| Failure::invalid(format!("{stream}: {e}")))?;
    }
    warn(path, bake.warnings());
    let glb = bake
        .to_glb()
        .map_err(|e| Failure::invalid(format!("{name}: cannot write the GLB: {e}")))?;
    write_atomic(out, &glb).map_err(Failure::Io)
}

fn not_a_head(path: &Path, e: &fap_face::Error) -> Failure {
    let name = path.display();
    if e.is_io() {
        Failure::io(format!("{name}: cannot read: {e}"))
    } else {
        Failure::invalid(format!("{name}: not a glTF head fap-view can drive: {e}"))
    }
}

fn warn(path: &Path, warnings: &[String]) {
    for w in warnings {
        eprintln!("fap-view: {}: warning: {w}", path.display());
    }
}

/// VRM's emotion expressions read the stream's expression layer as fap-gen's VRM output
/// does.
fn emotions() -> Option<EmotionReader> {
    let reader = ExpressionReader::new(Model::builtin()).ok()?;
    Some(Arc::new(move |f| reader.read(f)))
}

/// Says on standard error which shapes of its rig the head has no target for.
fn note_missing(path: &Path, rig: &MorphRig) {
    let name = path.display();
    let missing = rig.missing();
    if !missing.is_empty() {
        let names: Vec<&str> = missing.iter().map(|s| s.name()).collect();
        eprintln!(
            "fap-view: {name}: note: driven through its {}; it has no target for {} of them, which stay still: {}",
            rig.family().name(),
            names.len(),
            names.join(", ")
        );
    }
}
