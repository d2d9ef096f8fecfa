//! `parse`: throughput of the streaming reader on a generated 100,000-frame Xface-style file
//! (68-entry masks, 52 FAPs per frame, integer values, CRLF and trailing spaces as in Xface's
//! samples), and of the writer on the same stream.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fap_format::FapId;
use fap_format::fap::{self, Frame, Header, ReadOptions, Stream, WriteOptions};

/// The FAPs of a typical Xface sample mask (FAP 3-20, 23-26, 31-42, 48-60, 63).
fn typical_faps() -> Vec<FapId> {
    let mut ids: Vec<u8> = (3..=20)
        .chain(23..=26)
        .chain(31..=42)
        .chain(48..=60)
        .collect();
    ids.push(63);
    ids.into_iter().filter_map(FapId::new).collect()
}

fn generated(frames: u32) -> Stream {
    let faps = typical_faps();
    let mut seed: u32 = 12345;
    let frames = (0..frames)
        .map(|n| {
            let mut f = Frame::new(n);
            for (k, fap) in faps.iter().enumerate() {
                seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                let v = ((seed >> 16) % 1400) as i32 - 700 + k as i32;
                f.set(*fap, v as f32).expect("a low-level FAP");
            }
            f
        })
        .collect::<Vec<_>>();
    Stream {
        header: Header::new(r"C:\generated\TempFile", 25.0, frames.len() as u64),
        frames,
        trailing_comments: vec![],
    }
}

fn bench(c: &mut Criterion) {
    let stream = generated(100_000);
    let bytes = fap::write(Vec::new(), &stream, &WriteOptions::xface_exact()).expect("writes");
    let mut group = c.benchmark_group("parse");
    group.throughput(Throughput::Bytes(bytes.len() as u64));
    group.sample_size(10);
    group.bench_function("stream_100k_frames", |b| {
        b.iter(|| {
            let mut reader =
                fap::Reader::with_options(&bytes[..], ReadOptions::default()).expect("header");
            let mut frame = Frame::new(0);
            let mut n = 0u32;
            while reader.read_frame_into(&mut frame).expect("valid") {
                n += 1;
            }
            assert_eq!(n, 100_000);
        })
    });
    group.bench_function("whole_file_100k_frames", |b| {
        b.iter(|| fap::read(&bytes[..]).expect("valid").frames.len())
    });
    group.bench_function("write_100k_frames", |b| {
        b.iter(|| {
            fap::write(
                Vec::with_capacity(bytes.len()),
                &stream,
                &WriteOptions::xface_exact(),
            )
            .expect("writes")
            .len()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
