//! Any bytes through the glTF head loader (GLB or glTF JSON), under tight limits: no panic;
//! a head it returns has valid indices, finite positions and displacements inside their
//! meshes, and posing it by a frame with every kind of FAP keeps every vertex finite.
#![no_main]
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
    let Ok(head) = gltf::from_slice(data, opts) else { return };
    assert_eq!(head.meshes.len(), head.targets.len());
    assert_eq!(head.meshes.len(), head.textures.len());
    for (m, targets) in head.meshes.iter().zip(&head.targets) {
        assert!(m.triangles().iter().flatten().all(|&i| (i as usize) < m.vertex_count()));
        assert!(m.positions().iter().flatten().all(|c| c.is_finite()));
        for t in targets {
            assert_eq!(t.indices.len(), t.deltas.len());
            assert!(t.indices.iter().all(|&i| (i as usize) < m.vertex_count()));
        }
    }
    let Ok((face, rig)) = head.into_face() else { return };
    let mut rig = rig;
    let mut frame = Frame::new(0);
    for (n, v) in [(3u8, 900.0f32), (12, 300.0), (19, 1000.0), (23, 40_000.0), (48, -20_000.0), (49, 30_000.0), (50, 1e9)] {
        if let Some(f) = FapId::new(n) {
            let _ = frame.set(f, v);
        }
    }
    rig.read(&frame);
    let mut out = Vec::new();
    for (k, m) in face.meshes.iter().enumerate() {
        rig.apply(k, m.positions(), &mut out);
        assert_eq!(out.len(), m.vertex_count());
        assert!(out.iter().flatten().all(|c| c.is_finite()));
    }
});
