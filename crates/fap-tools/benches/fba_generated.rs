//! `fba_generated`: decoding speed of the binary FBA stream for generated sentences (the
//! three of `fixtures/paper/` that `docs/formats.md` measures), in frames per second. The
//! `fba` bench of fap-format measures a synthetic stream with all 34 FAPs sent; generated
//! sentences move both sides of the face alike, so the encoder sends about 21 of them.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fap_blend::generate::{GenOptions, generate};
use fap_blend::model::Model;
use fap_blend::ssml::{self, TextOptions};
use fap_format::fba::{self, EncodeOptions};

fn bench(c: &mut Criterion) {
    let model = Model::default_model();
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/paper");
    let streams: Vec<(Vec<u8>, usize)> = ["joy", "fear", "surprise"]
        .iter()
        .map(|name| {
            let text = std::fs::read_to_string(fixtures.join(format!("{name}.ssml")))
                .expect("a fixture sentence");
            let script = ssml::parse(&text, TextOptions::default()).expect("parses");
            let out = generate(&script, &model, GenOptions::default()).expect("generates");
            let frames = &out.stream.frames;
            let enc = fba::encode(frames, 25.0, &EncodeOptions::default()).expect("encodes");
            (enc.bytes, frames.len())
        })
        .collect();
    let total: usize = streams.iter().map(|s| s.1).sum();
    let mut group = c.benchmark_group("fba_generated");
    group.throughput(Throughput::Elements(total as u64));
    group.bench_function("decode_3_sentences", |b| {
        b.iter(|| {
            let mut n = 0;
            for (bytes, _) in &streams {
                let mut d = fba::Decoder::new(&bytes[..]).expect("start");
                while d.next_frame().expect("decodes").is_some() {
                    n += 1;
                }
            }
            n
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
