//! `speech`: the project's own share of `fap-gen --audio` (eSpeak NG's is measured with
//! hyperfine, see docs/performance.md): finding the sound in 20 syllable clips, laying them
//! into a track with fades and closures, normalising it and encoding the WAV.

use criterion::{Criterion, criterion_group, criterion_main};
use fap_tools::speech::track::{self, Track};

const RATE: u32 = 22_050;

/// A clip like eSpeak NG's: 40 ms of silence, 50 ms of a quiet onset, 200 ms of a voiced
/// vowel, 250 ms of trailing silence.
fn clip(k: usize) -> Vec<i16> {
    let n = |s: f64| (s * f64::from(RATE)) as usize;
    let f0 = 120.0 + 10.0 * k as f64;
    let tone = |amp: f64, i: usize| {
        (amp * (2.0 * std::f64::consts::PI * f0 * i as f64 / f64::from(RATE)).sin()) as i16
    };
    let mut v = vec![0i16; n(0.04)];
    v.extend((0..n(0.05)).map(|i| tone(2000.0, i)));
    v.extend((0..n(0.2)).map(|i| tone(12000.0, i)));
    v.extend(vec![0i16; n(0.25)]);
    v
}

fn bench(c: &mut Criterion) {
    let clips: Vec<Vec<i16>> = (0..20).map(clip).collect();
    let mut group = c.benchmark_group("speech");
    group.bench_function("measure_20_clips", |b| {
        b.iter(|| clips.iter().filter_map(|c| track::measure(c, RATE)).count())
    });
    let extents: Vec<track::Extent> = clips
        .iter()
        .map(|c| track::measure(c, RATE).expect("sound"))
        .collect();
    group.bench_function("assemble_normalise_encode_20_syllables", |b| {
        b.iter(|| {
            let mut t = Track::new(RATE);
            t.silence(0.3);
            for (c, e) in clips.iter().zip(&extents) {
                t.silence(0.06);
                t.clip(c, e.onset, e.offset);
            }
            t.set_length(t.seconds() + 0.4);
            t.normalise();
            t.to_wav().expect("wav").len()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
