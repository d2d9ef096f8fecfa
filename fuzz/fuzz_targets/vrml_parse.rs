//! Any text through the VRML97 reader: no panic, and every mesh it returns has valid indices.
#![no_main]
use fap_face::MeshLimits;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let mut limits = MeshLimits::default();
    limits.max_tokens = 100_000;
    limits.max_vertices = 100_000;
    if let Ok(scene) = fap_face::load::vrml::parse(&text, "fuzz.wrl", limits) {
        for m in &scene.meshes {
            assert!(m.triangles().iter().flatten().all(|&i| (i as usize) < m.vertex_count()));
        }
    }
});
