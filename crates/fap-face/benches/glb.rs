//! `glb`: a face as a GLB avatar (`Avatar::new`, which deforms every target, then
//! `Avatar::to_glb`, which lays out the buffers, chooses dense or sparse targets and
//! encodes the PNG textures), a 10-minute stream baked into its animation, and the same
//! stream baked onto that avatar's GLB read back as a user's head (`HeadBake`: the rig's
//! weights of its 67 ARKit and Oculus targets and its head and eye nodes' turns).
//! Measures the Crystal TTVS "Song" head from ../shared/third_party when it is there, and
//! the built-in face always.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use fap_face::avatar::{Avatar, AvatarOptions, HeadBake, MorphSet};
use fap_face::load::gltf::GlbOptions;
use fap_face::{Face, LoadOptions, builtin};
use fap_format::FapId;
use fap_format::fap::Frame;

/// Ten minutes at 25 frames a second.
const TEN_MINUTES: u32 = 10 * 60 * 25;

/// A stream that moves every low-level FAP (slow sines of different periods, within the
/// ranges speech and expressions use; the angles a few degrees).
fn stream(frames: u32) -> Vec<Frame> {
    (0..frames)
        .map(|k| {
            let mut f = Frame::new(k);
            for fap in FapId::low_level() {
                let n = f32::from(fap.number());
                let phase = k as f32 / (10.0 + n);
                let amplitude = if matches!(fap.number(), 23..=26 | 48..=50) {
                    8000.0
                } else {
                    200.0
                };
                let _ = f.set(fap, amplitude * phase.sin());
            }
            f
        })
        .collect()
}

fn export(c: &mut Criterion, label: &str, face: &Face) {
    let mut group = c.benchmark_group("export");
    group.sample_size(10);
    for (morphs, name) in [(MorphSet::Rig, "rig"), (MorphSet::Faps, "rig_and_faps")] {
        group.bench_function(format!("{label}_{name}"), |b| {
            b.iter(|| {
                let avatar = Avatar::new(face, AvatarOptions::default().morphs(morphs));
                avatar.to_glb(None).expect("written").len()
            })
        });
    }
    group.finish();
}

fn bake(c: &mut Criterion, label: &str, face: &Face, frames: &[Frame]) {
    let mut group = c.benchmark_group("bake");
    group.sample_size(10);
    group.bench_function(format!("{label}_ten_minutes"), |b| {
        b.iter(|| {
            let avatar = Avatar::new(face, AvatarOptions::default().morphs(MorphSet::Faps));
            let mut bake = avatar.bake().expect("FAP targets");
            for (k, f) in frames.iter().enumerate() {
                bake.push(k as f64 / 25.0, f).expect("increasing");
            }
            avatar.to_glb(Some(&bake)).expect("written").len()
        })
    });
    group.finish();
}

fn head_bake(c: &mut Criterion, label: &str, face: &Face, frames: &[Frame]) {
    let head = Avatar::new(face, AvatarOptions::default())
        .to_glb(None)
        .expect("written");
    let mut group = c.benchmark_group("head_bake");
    group.sample_size(10);
    group.bench_function(format!("{label}_ten_minutes"), |b| {
        b.iter(|| {
            let mut bake = HeadBake::new(&head, GlbOptions::default()).expect("a head");
            for (k, f) in frames.iter().enumerate() {
                bake.push(k as f64 / 25.0, f).expect("increasing");
            }
            bake.to_glb().expect("written").len()
        })
    });
    group.finish();
}

fn bench(c: &mut Criterion) {
    let frames = stream(TEN_MINUTES);
    let builtin = builtin::face().expect("the built-in face");
    export(c, "builtin", &builtin);
    bake(c, "builtin", &builtin, &frames);
    head_bake(c, "builtin", &builtin, &frames);
    let song = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/third_party/crystal-ttvs/Song/song.fdp");
    if song.is_file() {
        let face = Face::load(&song, LoadOptions::default()).expect("Song loads");
        export(c, "song", &face);
        bake(c, "song", &face, &frames);
        head_bake(c, "song", &face, &frames);
        let mut group = c.benchmark_group("export");
        group.sample_size(10);
        group.bench_function("song_load_and_rig", |b| {
            b.iter(|| {
                let face = Face::load(&song, LoadOptions::default()).expect("Song loads");
                let avatar = Avatar::new(&face, AvatarOptions::default());
                avatar.to_glb(None).expect("written").len()
            })
        });
        group.finish();
    } else {
        eprintln!(
            "note: {} is absent; only the built-in face is measured",
            song.display()
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
