//! `align`: the project's own share of `fap-gen --align` on one minute of speech-like sound
//! (eSpeak NG's share, saying the reference, is measured with hyperfine, see
//! docs/performance.md): MFCCs of the recording (16 kHz), the multiscale warp against a
//! reference 20 % faster, and the whole placement (silence model, warp, snapping, and the
//! backwards warp of the confidence). One minute in `t` seconds is 60/t times real time.

use criterion::{Criterion, criterion_group, criterion_main};
use fap_blend::ssml::Style;
use fap_blend::timing::Sounded;
use fap_tools::align::{self, Reference, features};
use fap_tools::speech::Item;

/// "Syllables": 0.2 s of a harmonic sound whose formant-like peak moves with k, then a gap
/// of 0.05 s (0.4 s every eighth: a pause), at `rate`, `stretch` times as long.
fn speechlike(rate: u32, seconds: f64, stretch: f64) -> (Vec<f32>, Vec<(f64, f64)>) {
    let mut out = Vec::new();
    let mut spans = Vec::new();
    let r = f64::from(rate);
    let mut k = 0usize;
    while (out.len() as f64) < seconds * r {
        let start = out.len() as f64 / r;
        let f0 = 110.0 + 20.0 * (k % 5) as f64;
        let peak = 500.0 + 300.0 * (k % 7) as f64;
        let n = (0.2 * stretch * r) as usize;
        for i in 0..n {
            let t = i as f64 / r;
            let v: f64 = (1..30)
                .map(|h| {
                    let f = f0 * f64::from(h);
                    let gain = (-((f - peak) / 400.0).powi(2)).exp();
                    gain * (2.0 * std::f64::consts::PI * f * t).sin()
                })
                .sum();
            out.push((0.05 * v) as f32);
        }
        spans.push((start, out.len() as f64 / r));
        let gap = if k % 8 == 7 { 0.4 } else { 0.05 };
        out.extend(std::iter::repeat_n(0.0f32, (gap * stretch * r) as usize));
        k += 1;
    }
    (out, spans)
}

fn bench(c: &mut Criterion) {
    let (rec, _) = speechlike(16_000, 60.0, 1.0);
    let (refs, spans) = speechlike(22_050, 50.0, 1.0 / 1.2);
    let upper = features::upper_hz(16_000, 22_050);
    let rec_features = features::of_samples(&rec, 16_000, upper);
    let syllable = fap_blend::pinyin::parse("ba1").expect("pinyin");
    let reference = Reference {
        features: features::of_samples(&refs, 22_050, upper),
        items: spans
            .iter()
            .map(|&(s, e)| Item::Syllable {
                syllable: syllable.clone(),
                style: Style::default(),
                times: Sounded {
                    start_s: s,
                    release_s: s + 0.02,
                    end_s: e,
                    closure_s: 0.0,
                },
            })
            .collect(),
        ..Reference::default()
    };
    let mut group = c.benchmark_group("align_one_minute");
    group.sample_size(10);
    group.bench_function("mfcc_16khz", |b| {
        b.iter(|| features::of_samples(&rec, 16_000, upper).frames.len())
    });
    group.bench_function("place", |b| {
        b.iter(|| {
            align::place("bench", &rec_features, &reference, 0.0)
                .map(|(items, _)| items.len())
                .unwrap_or(0)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
