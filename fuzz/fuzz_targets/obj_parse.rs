//! Any bytes through the OBJ reader: no panic; a refusal names a line and column inside the
//! input (or is a limit or an index error of a mesh); every mesh returned has valid indices
//! and finite positions.
#![no_main]
use fap_face::MeshLimits;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut limits = MeshLimits::default();
    limits.max_vertices = 100_000;
    limits.max_triangles = 200_000;
    let no_materials = |_: &std::path::Path| None;
    match fap_face::load::obj::from_bytes(data, limits, no_materials) {
        Ok(meshes) => {
            for m in &meshes {
                assert!(m.triangles().iter().flatten().all(|&i| (i as usize) < m.vertex_count()));
                assert!(m.positions().iter().flatten().all(|c| c.is_finite()));
            }
        }
        Err(e) => {
            if let Some(p) = e.pos() {
                let lines = data.iter().filter(|&&b| b == b'\n').count() as u32 + 1;
                assert!(p.line >= 1 && p.line <= lines, "{e} ({lines} lines)");
                assert!(p.column >= 1);
            }
        }
    }
});
