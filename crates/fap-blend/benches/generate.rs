//! `generate`: batch generation speed (seconds of output per second of compute) for the
//! paper's surprise sentence repeated, and the incremental first-frame latency.

use criterion::{Criterion, criterion_group, criterion_main};
use fap_blend::generate::{GenOptions, Generator, generate};
use fap_blend::model::Model;
use fap_blend::ssml::{self, TextOptions};

const SENTENCE: &str = "我张大了嘴巴，眼珠子差点没跳出来。<expression type=\"surprise\">天哪！太不可思议了！金字塔竟然这么大！</expression>";

fn bench(c: &mut Criterion) {
    let model = Model::default_model();
    let text = SENTENCE.repeat(10);
    let script = ssml::parse(&text, TextOptions::default()).expect("parses");
    let out = generate(&script, &model, GenOptions::default()).expect("generates");
    eprintln!(
        "note: batch input is {:.1} s of output",
        out.trace.duration_s
    );
    let mut group = c.benchmark_group("generate");
    group.sample_size(20);
    group.bench_function("batch_10_sentences", |b| {
        b.iter(|| generate(&script, &model, GenOptions::default()).expect("generates"))
    });
    group.bench_function("parse_and_read_10_sentences", |b| {
        b.iter(|| ssml::parse(&text, TextOptions::default()).expect("parses"))
    });
    let one = ssml::parse(SENTENCE, TextOptions::default()).expect("parses");
    group.bench_function("incremental_first_frames", |b| {
        b.iter(|| {
            let mut g = Generator::new(&model, GenOptions::default()).expect("generator");
            let mut frames = Vec::new();
            for u in &one.units {
                g.push(u).expect("push");
                g.poll(&mut frames);
                if !frames.is_empty() {
                    break;
                }
            }
            frames.len()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
