//! `load`: loading a face (parse the VRML mesh and the .fdp, bind the feature points), and
//! computing its deformation weights (`Deformer::new`) in both modes.
//! Measures the Crystal TTVS "Song" head from ../shared/third_party when it is there, and
//! the project's small grid face and the built-in face always; and making the built-in face
//! (`builtin_parts`: geometry, textures and its `.fdp` document) and reading its exported
//! OBJ (`builtin_obj`: 1.2 MB, 11 meshes, from memory).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use fap_face::deform::{DeformMode, DeformOptions, Deformer};
use fap_face::{Face, LoadOptions, MeshLimits, builtin, load};

/// `Deformer::new` for `face` in both modes.
fn deformers(c: &mut Criterion, label: &str, face: &Face) {
    let mut group = c.benchmark_group("deformer");
    group.sample_size(20);
    for (mode, name) in [
        (DeformMode::Standard, "standard"),
        (DeformMode::Xface, "xface"),
    ] {
        group.bench_function(format!("{label}_{name}"), |b| {
            b.iter(|| Deformer::new(face, DeformOptions::default().mode(mode)).dropped)
        });
    }
    group.finish();
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut group = c.benchmark_group("load");
    group.sample_size(20);
    let grid = root.join("fixtures/face/grid.fdp");
    group.bench_function("grid_face", |b| {
        b.iter(|| {
            Face::load(&grid, LoadOptions::default())
                .expect("loads")
                .points
                .len()
        })
    });
    let song = root.join("../shared/third_party/crystal-ttvs/Song");
    if song.is_dir() {
        let fdp = song.join("song.fdp");
        group.bench_function("song_face_without_textures", |b| {
            b.iter(|| {
                Face::load(&fdp, LoadOptions::default().textures(false))
                    .expect("loads")
                    .points
                    .len()
            })
        });
        group.bench_function("song_face_with_textures", |b| {
            b.iter(|| {
                Face::load(&fdp, LoadOptions::default())
                    .expect("loads")
                    .points
                    .len()
            })
        });
        let wrl = song.join("song.WRL");
        group.bench_function("song_wrl_only", |b| {
            b.iter(|| {
                load::load(&wrl, MeshLimits::default())
                    .expect("loads")
                    .meshes
                    .len()
            })
        });
    } else {
        eprintln!(
            "note: {} is absent; measuring the grid face only",
            song.display()
        );
    }
    group.bench_function("builtin_parts", |b| {
        b.iter(|| builtin::parts().expect("the built-in face").meshes.len())
    });
    let parts = builtin::parts().expect("the built-in face");
    let obj = fap_face::export::obj(&parts.meshes, "builtin.mtl");
    let mtl = fap_face::export::mtl(&parts.meshes);
    group.bench_function("builtin_obj", |b| {
        b.iter(|| {
            load::obj::from_bytes(obj.as_bytes(), MeshLimits::default(), |_| {
                Some(mtl.clone().into_bytes())
            })
            .expect("reads")
            .len()
        })
    });
    group.finish();
    deformers(c, "builtin", &builtin::face().expect("the built-in face"));
    let song = root.join("../shared/third_party/crystal-ttvs/Song/song.fdp");
    if song.is_file() {
        let face = Face::load(&song, LoadOptions::default().textures(false)).expect("loads");
        deformers(c, "song", &face);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
