//! The generator end to end on arbitrary text, in both modes, with a seed from the input:
//! no panic; every value finite; incremental generation (polling after every unit) gives
//! the batch frames; every frame is Eq. 3 over its trace, up to rounding.
#![no_main]
use fap_blend::BlendMode;
use fap_blend::generate::{GenOptions, Generator, generate};
use fap_blend::model::Model;
use fap_blend::ssml::{self, TextOptions};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&flags, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let Ok(script) = ssml::parse(text, TextOptions::pinyin(flags & 1 == 1)) else { return };
    let model = Model::default_model();
    let opts = GenOptions::default()
        .mode(if flags & 2 == 2 { BlendMode::Layered } else { BlendMode::Paper })
        .head_motion(flags & 4 == 4)
        .seed(u64::from(flags));
    let Ok(batch) = generate(&script, &model, opts) else { return };
    let mut g = Generator::new(&model, opts).expect("valid options");
    let mut frames = Vec::new();
    for u in &script.units {
        g.push(u).expect("the batch accepted it");
        g.poll(&mut frames);
    }
    let trace = g.finish(&mut frames);
    assert_eq!(frames, batch.stream.frames);
    assert_eq!(trace, batch.trace);
    // Recomputing is quadratic; check a spread of frames.
    let step = (frames.len() / 16).max(1);
    for f in frames.iter().step_by(step) {
        let values = trace.recompute(f.number);
        for (fap, v) in f.low_level() {
            assert!(v.is_finite());
            let r = values.get(&fap).copied().unwrap_or(0.0);
            assert_eq!(f64::from(v), r.round().clamp(-1e6, 1e6), "frame {} FAP {}", f.number, fap.number());
        }
    }
});
