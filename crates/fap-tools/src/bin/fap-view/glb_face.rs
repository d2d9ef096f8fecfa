//! `--face HEAD.glb`: a glTF head driven by its morph targets.

use std::path::Path;
use std::sync::Arc;

use fap_blend::emotion::ExpressionReader;
use fap_blend::model::Model;
use fap_face::load::gltf::{self, GlbOptions};
use fap_face::render::Scene;
use fap_tools::exit::Failure;

/// True if `path` names a glTF file (`.glb` or `.gltf`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"))
}

/// Loads the head at `path` into a scene, and says on standard error (once) what it lacks
/// and what was approximated.
///
/// # Errors
/// The file cannot be read (exit 2) or is not a head that can be driven (exit 1).
pub fn scene(path: &Path) -> Result<Scene, Failure> {
    let name = path.display();
    let head = gltf::open(path, GlbOptions::default()).map_err(|e| {
        if e.is_io() {
            Failure::io(format!("{name}: cannot read: {e}"))
        } else {
            Failure::invalid(format!("{name}: not a glTF head fap-view can drive: {e}"))
        }
    })?;
    for w in &head.warnings {
        eprintln!("fap-view: {name}: warning: {w}");
    }
    let (face, rig) = head
        .into_face()
        .map_err(|e| Failure::invalid(format!("{name}: {e}")))?;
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
    // VRM's emotion expressions read the stream's expression layer as fap-gen's VRM output
    // does.
    let rig = match ExpressionReader::new(Model::builtin()) {
        Ok(reader) => rig.with_emotions(Arc::new(move |f| reader.read(f))),
        Err(_) => rig,
    };
    Scene::with_rig(face, rig).map_err(|e| Failure::invalid(format!("{name}: {e}")))
}
