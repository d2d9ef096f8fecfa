//! `render`: one frame at 512×512 on one core — deform every mesh for a FAP frame,
//! recompute normals, rasterise with textures — for the built-in face and (when
//! ../shared/third_party is present) the Song head.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use fap_face::deform::DeformOptions;
use fap_face::render::{Camera, Scene, View};
use fap_face::{Face, LoadOptions};

fn frame_loop(c: &mut Criterion, name: &str, face: &Face, frames: &[fap_format::fap::Frame]) {
    let mut scene = Scene::new(face.clone(), DeformOptions::default()).expect("vertices");
    let camera = Camera::new(512, 512).with_view(View::FRONT);
    let mut k = 0;
    let mut group = c.benchmark_group("render");
    group.sample_size(20);
    group.bench_function(name, |b| {
        b.iter(|| {
            let frame = &frames[k % frames.len()];
            k += 1;
            scene.render(frame, &camera).expect("size");
            scene.stats().drawn
        })
    });
    group.finish();
}

fn builtin(c: &mut Criterion) {
    let face = fap_face::builtin::face().expect("the built-in face");
    let mut frames = Vec::new();
    for k in 0..50u32 {
        let mut f = fap_format::fap::Frame::new(k);
        let s = (k as f32 * 0.4).sin();
        for (n, v) in [
            (3u8, 300.0 + 300.0 * s),
            (12, 150.0 * s),
            (13, 150.0 * s),
            (31, 200.0 * s),
            (32, 200.0 * s),
        ] {
            f.set(fap_format::FapId::new(n).expect("fap"), v)
                .expect("a low-level FAP");
        }
        frames.push(f);
    }
    frame_loop(c, "builtin_512x512_frame", &face, &frames);
}

fn song(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/third_party");
    let (Ok(face), Ok(stream)) = (
        Face::load(
            root.join("crystal-ttvs/Song/song.fdp"),
            LoadOptions::default(),
        ),
        fap_format::fap::Stream::open(root.join("xface/faps/anger.fap")),
    ) else {
        eprintln!(
            "note: {} is absent; the Song head is not measured",
            root.display()
        );
        return;
    };
    frame_loop(c, "song_512x512_frame", &face, &stream.frames);
}

criterion_group!(benches, builtin, song);
criterion_main!(benches);
