//! Any bytes through a bake onto a glTF head (`HeadBake`), under tight limits: no panic;
//! when the bytes are a head, frames with every kind of motion bake into a GLB that the
//! loader reads back as a head with the same meshes, and its animation's keyframes are
//! finite.
#![no_main]
use fap_face::avatar::HeadBake;
use fap_face::load::gltf::{self, GlbOptions};
use fap_face::MeshLimits;
use fap_format::fap::Frame;
use fap_format::FapId;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut limits = MeshLimits::default();
    limits.max_vertices = 100_000;
    limits.max_texture_side = 256;
    limits.max_depth = 32;
    let opts = GlbOptions::default().limits(limits).max_elements(200_000);
    let Ok(mut bake) = HeadBake::new(data, opts) else { return };
    let mut frame = Frame::new(0);
    bake.push(0.0, &frame).expect("the first time");
    for (n, v) in [(3u8, 900.0f32), (12, 300.0), (19, 1000.0), (23, 40_000.0), (26, -30_000.0), (48, -20_000.0), (49, 30_000.0), (50, 1e9)] {
        if let Some(f) = FapId::new(n) {
            let _ = frame.set(f, v);
        }
    }
    bake.push(0.04, &frame).expect("a later time");
    let glb = bake.to_glb().expect("a head bakes");
    let before = gltf::from_slice(data, opts.textures(false)).expect("a head");
    let after = gltf::from_slice(&glb, opts.max_elements(usize::MAX).textures(false))
        .expect("the baked file is a head");
    assert_eq!(before.meshes.len(), after.meshes.len());
    let doc = ::gltf::Gltf::from_slice(&glb).expect("valid glTF");
    let blob = doc.blob.as_deref().expect("a binary chunk");
    let anim = doc.animations().last().expect("the bake");
    assert_eq!(anim.name(), Some("fap"));
    for ch in anim.channels() {
        let reader = ch.reader(|b| (b.index() == 0).then_some(blob));
        if let Some(out) = reader.read_outputs() {
            use ::gltf::animation::util::ReadOutputs;
            let finite = match out {
                ReadOutputs::Translations(t) => t.flatten().all(f32::is_finite),
                ReadOutputs::Rotations(r) => r.into_f32().flatten().all(f32::is_finite),
                ReadOutputs::Scales(s) => s.flatten().all(f32::is_finite),
                ReadOutputs::MorphTargetWeights(w) => w.into_f32().all(f32::is_finite),
            };
            assert!(finite, "keyframes are finite");
        }
    }
});
