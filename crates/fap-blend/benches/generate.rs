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
    // The long-text path of `fap-gen`: no trace, finished segments forgotten, frames
    // taken as they become final (100 sentences, about 14 minutes of stream).
    let long = ssml::parse(&SENTENCE.repeat(100), TextOptions::default()).expect("parses");
    group.bench_function("stream_100_sentences_no_trace", |b| {
        b.iter(|| {
            let opts = GenOptions::default().keep_trace(false);
            let mut g = Generator::new(&model, opts).expect("generator");
            let mut frames = Vec::with_capacity(512);
            let mut count = 0;
            for u in &long.units {
                g.push(u).expect("push");
                while g.poll_max(&mut frames, 512) > 0 {
                    count += frames.len();
                    frames.clear();
                }
            }
            g.end_input();
            while g.poll_max(&mut frames, 512) > 0 {
                count += frames.len();
                frames.clear();
            }
            count
        })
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
