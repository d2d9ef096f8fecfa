//! `fba`: encoding and decoding speed of the binary FBA stream, in frames per second, on a
//! synthetic talking-head stream (34 FAPs moving like a generated sentence's, 25 fps).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::fba::{self, EncodeOptions};

/// The FAPs a generated stream holds.
const FAPS: [u8; 34] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17, 19, 20, 21, 22, 31, 32, 33, 34, 35, 36, 37, 38,
    39, 40, 41, 42, 59, 60, 61, 62, 63,
];

fn frames(n: u32) -> Vec<Frame> {
    (0..n)
        .map(|k| {
            let t = f64::from(k) / 25.0;
            let mut f = Frame::new(k);
            for (i, &fap) in FAPS.iter().enumerate() {
                // Lips move at syllable rate, brows and lids slowly, some stay at rest.
                let v = match fap {
                    3..=17 => 300.0 * (t * 5.0 * std::f64::consts::TAU + i as f64).sin().max(0.0),
                    19..=22 => 600.0 * ((t * 0.4).sin().powi(40)),
                    31..=36 => 200.0 * (t * 0.3 + i as f64).sin().abs(),
                    _ => 0.0,
                };
                f.set(FapId::new(fap).expect("fap"), v.round() as f32)
                    .expect("a low-level FAP");
            }
            f
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let frames = frames(2500);
    let opts = EncodeOptions::default();
    let encoded = fba::encode(&frames, 25.0, &opts).expect("encodes");
    eprintln!(
        "note: {} frames in {} bytes, {:.2} kbit/s at 25 fps",
        frames.len(),
        encoded.bytes.len(),
        encoded.bytes.len() as f64 * 8.0 / 100.0 / 1000.0
    );
    let mut group = c.benchmark_group("fba");
    group.throughput(Throughput::Elements(frames.len() as u64));
    group.sample_size(20);
    group.bench_function("encode_2500_frames", |b| {
        b.iter(|| {
            fba::encode(&frames, 25.0, &opts)
                .expect("encodes")
                .bytes
                .len()
        })
    });
    group.bench_function("decode_2500_frames", |b| {
        b.iter(|| {
            let mut d = fba::Decoder::new(&encoded.bytes[..]).expect("start");
            let mut n = 0;
            while d.next_frame().expect("decodes").is_some() {
                n += 1;
            }
            n
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
