//! `rig`: FAP frames to ARKit weights and back, and Live Link Face CSV rows written and
//! read, in frames per second, on a synthetic expressive talking-head stream (34 FAPs, 25
//! fps).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::rig::live_link::{LiveLinkReader, LiveLinkWriter};
use fap_format::rig::{ArkitFrame, ArkitMap, VisemeTable};

/// The FAPs a generated stream holds.
const FAPS: [u8; 34] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17, 19, 20, 21, 22, 31, 32, 33, 34, 35, 36, 37, 38,
    39, 40, 41, 42, 59, 60, 61, 62, 63,
];

/// Frames whose face FAPs are blends of three action units at slowly varying strengths
/// (brows AU1 and AU4, cheeks AU6, in FAPU as Greta's library gives them), as an expressive
/// generated stream's are, and whose mouth and lids move at syllable and blink rate.
fn frames(n: u32) -> Vec<Frame> {
    const AU1: [(u8, f64); 6] = [
        (31, 370.0),
        (32, 370.0),
        (33, 250.0),
        (34, 250.0),
        (35, 50.0),
        (36, 50.0),
    ];
    const AU4: [(u8, f64); 6] = [
        (31, -195.0),
        (32, -195.0),
        (33, -195.0),
        (34, -195.0),
        (37, 150.0),
        (38, 150.0),
    ];
    const AU6: [(u8, f64); 6] = [
        (21, 100.0),
        (22, 100.0),
        (39, -100.0),
        (40, -100.0),
        (41, 400.0),
        (42, 400.0),
    ];
    (0..n)
        .map(|k| {
            let t = f64::from(k) / 25.0;
            let mut values = [0.0f64; 69];
            for (i, &fap) in FAPS.iter().enumerate() {
                values[usize::from(fap)] = match fap {
                    3..=17 => 300.0 * (t * 5.0 * std::f64::consts::TAU + i as f64).sin().max(0.0),
                    19 | 20 => 1150.0 * ((t * 0.4).sin().powi(40)),
                    _ => 0.0,
                };
            }
            for (au, phase) in [(&AU1, 0.0), (&AU4, 2.0), (&AU6, 4.0)] {
                let strength = (0.5 + 0.5 * (t * 0.3 + phase).sin()).powi(2);
                for &(fap, v) in au {
                    values[usize::from(fap)] += v * strength;
                }
            }
            let mut f = Frame::new(k);
            for &fap in &FAPS {
                f.set(
                    FapId::new(fap).expect("fap"),
                    values[usize::from(fap)].round() as f32,
                )
                .expect("a low-level FAP");
            }
            f
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let frames = frames(2500);
    let map = ArkitMap::standard();
    let rigs: Vec<ArkitFrame> = frames.iter().map(|f| map.to_arkit(f)).collect();
    let mut csv = LiveLinkWriter::new(Vec::new()).expect("header");
    for (i, r) in rigs.iter().enumerate() {
        csv.write_row(i as f64 / 25.0, r).expect("row");
    }
    let csv = csv.finish().expect("done");
    let mut g = c.benchmark_group("rig");
    g.throughput(Throughput::Elements(frames.len() as u64));
    g.bench_function("fap_to_arkit", |b| {
        b.iter(|| {
            let mut reader = map.reader();
            frames
                .iter()
                .map(|f| reader.read(f).weights[17])
                .sum::<f32>()
        })
    });
    g.bench_function("fap_to_arkit_each_alone", |b| {
        b.iter(|| {
            frames
                .iter()
                .map(|f| map.to_arkit(f).weights[17])
                .sum::<f32>()
        })
    });
    g.bench_function("arkit_to_fap", |b| {
        b.iter(|| {
            rigs.iter()
                .map(|r| map.to_fap(r, 0).value_or_zero(FapId::OPEN_JAW))
                .sum::<f32>()
        })
    });
    g.bench_function("oculus_weights", |b| {
        let table = VisemeTable::standard();
        b.iter(|| {
            frames
                .iter()
                .map(|f| table.oculus_weights(f)[0])
                .sum::<f32>()
        })
    });
    g.bench_function("live_link_write", |b| {
        b.iter(|| {
            let mut w = LiveLinkWriter::new(Vec::with_capacity(csv.len())).expect("header");
            for (i, r) in rigs.iter().enumerate() {
                w.write_row(i as f64 / 25.0, r).expect("row");
            }
            w.finish().expect("done").len()
        })
    });
    g.bench_function("live_link_read", |b| {
        b.iter(|| {
            let mut r = LiveLinkReader::new(&csv[..]).expect("header");
            let mut n = 0;
            while r.next_row().expect("row").is_some() {
                n += 1;
            }
            n
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
