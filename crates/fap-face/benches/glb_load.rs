//! `glb_load`: loading a glTF head of realistic size, built here: a 20,000-vertex skin
//! (a 142 × 142 grid, 39,762 triangles) with the 52 ARKit targets as dense accessors, each
//! moving a band of about a fifth of the vertices; once bare and once with a 1024 × 1024
//! PNG base-colour texture. The whole load is measured: GLB chunks, JSON, validation,
//! accessors, node transforms, texture decoding and `Head::into_face`. The peer in the same
//! run is the gltf crate parsing the same file without reading any accessor
//! (`gltf::Gltf::from_slice`).

#[path = "../tests/support/glb_builder.rs"]
mod glb_builder;

use criterion::{Criterion, criterion_group, criterion_main};
use fap_face::load::gltf::{self, GlbOptions};
use fap_format::rig::ArkitShape;
use glb_builder::{MeshSpec, NodeSpec, Place, Prim, build, grid};

/// The head's bytes, with a texture of `side` pixels when `side > 0`.
fn head(side: u32) -> Vec<u8> {
    let (positions, indices) = grid(142);
    let n = positions.len();
    let targets: Vec<Vec<[f32; 3]>> = (0..ArkitShape::COUNT)
        .map(|k| {
            let band = (k % 5) as f32 * 0.4 - 1.0;
            positions
                .iter()
                .map(|p| {
                    if (p[1] - band).abs() < 0.2 {
                        [0.01 * k as f32, -0.02, 0.005]
                    } else {
                        [0.0; 3]
                    }
                })
                .collect()
        })
        .collect();
    let uv = (side > 0).then(|| {
        positions
            .iter()
            .map(|p| [(p[0] + 1.0) / 2.0, (1.0 - p[1]) / 2.0])
            .collect()
    });
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets,
            uv,
        }],
        target_names: ArkitShape::ALL
            .iter()
            .map(|s| s.name().to_owned())
            .collect(),
    };
    let mut root = NodeSpec::new("Armature");
    root.children = vec![1];
    root.place = Place::Trs([0.0, 1.6, 0.0], [0.0, 0.0, 0.0, 1.0], [0.1; 3]);
    let mut node = NodeSpec::new("Head");
    node.mesh = Some(0);
    let png = (side > 0).then(|| {
        // A skin-like noise that does not compress to nothing.
        let img = image::RgbImage::from_fn(side, side, |x, y| {
            let h = (x.wrapping_mul(2_654_435_761) ^ y.wrapping_mul(40_503)) >> 27;
            image::Rgb([
                200 + (h as u8 & 31),
                150 + (x % 40) as u8,
                120 + (y % 50) as u8,
            ])
        });
        let mut out = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
            .expect("png");
        out
    });
    assert!(n == 20_164);
    build(&[mesh], &[root, node], &[0], png.as_deref()).to_bytes()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("glb_load");
    group.sample_size(20);
    for (label, side) in [
        ("head_20k_52_targets", 0),
        ("head_20k_52_targets_tex1024", 1024),
    ] {
        let bytes = head(side);
        eprintln!("{label}: {} bytes", bytes.len());
        group.bench_function(label, |b| {
            b.iter(|| {
                let head = gltf::from_slice(&bytes, GlbOptions::default()).expect("a head");
                let (face, _rig) = head.into_face().expect("a face");
                face.meshes.len()
            })
        });
        group.bench_function(format!("{label}_gltf_crate_parse_only"), |b| {
            b.iter(|| {
                ::gltf::Gltf::from_slice(&bytes)
                    .expect("parses")
                    .meshes()
                    .len()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
