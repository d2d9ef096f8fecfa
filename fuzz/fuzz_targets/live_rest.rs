//! Live input on arbitrary text: the text is cut into fragments at `|`, and a byte before
//! each fragment gives a rest (in tenths of a second, up to 25.5 s). Fed through
//! `FragmentReader` and `Generator::rest_until`, polling after every step, the frames must
//! be those of the whole text parsed at once with each rest pushed as a pause unit; and
//! `commit_frames` at every fifth frame must never panic and keep the frames numbered in
//! order.
#![no_main]
use fap_blend::BlendMode;
use fap_blend::generate::{GenOptions, Generator};
use fap_blend::model::Model;
use fap_blend::ssml::{FragmentReader, PauseKind, TextOptions, Unit};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&flags, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let read = TextOptions::pinyin(flags & 1 == 1);
    let opts = GenOptions::default().mode(if flags & 2 == 2 { BlendMode::Layered } else { BlendMode::Paper });
    let model = Model::default_model();
    // Fragments and the rest before each: the first char's code point mod 256, in 0.1 s.
    let mut steps: Vec<(f64, &str)> = Vec::new();
    for piece in text.split('|').take(32) {
        let rest_s = piece.chars().next().map_or(0, |c| u32::from(c) % 256) as f64 / 10.0;
        steps.push((rest_s, piece));
    }
    // Live: fragments and rests.
    let mut reader = FragmentReader::new(read);
    let mut live = Generator::new(&model, opts).expect("options");
    let mut batch = Generator::new(&model, opts).expect("options");
    let mut frames = Vec::new();
    for (rest_s, piece) in &steps {
        let style = reader.style();
        if live.rest_until(0.0, style).is_err() {
            return;
        }
        let from = if live.segment_count() == 0 {
            live.input_end_s().max(fap_blend::duration::LEAD_S)
        } else {
            live.input_end_s()
        };
        if live.rest_until(from + rest_s, style).is_err() {
            return;
        }
        let pause = Unit::Pause { seconds: *rest_s, kind: PauseKind::Break, pos: Default::default(), style };
        batch.push(&pause).expect("the live generator took it");
        let Ok(script) = reader.read(piece) else { return };
        for u in &script.units {
            if live.push(u).is_err() {
                return;
            }
            batch.push(u).expect("the live generator took it");
        }
        live.poll(&mut frames);
    }
    live.finish(&mut frames);
    let mut want = Vec::new();
    batch.finish(&mut want);
    if opts.mode == BlendMode::Layered {
        assert_eq!(frames, want);
    } else {
        // The paper mode sums one layer in another order: equal up to rounding ties.
        assert_eq!(frames.len(), want.len());
        for (a, b) in frames.iter().zip(&want) {
            for ((fa, va), (fb, vb)) in a.low_level().zip(b.low_level()) {
                assert_eq!(fa, fb);
                assert!((va - vb).abs() <= 1.0, "frame {} FAP {}", a.number, fa.number());
            }
        }
    }

    // Committing frames as a real-time caller does.
    let mut reader = FragmentReader::new(read);
    let mut g = Generator::new(&model, opts).expect("options");
    let mut out = Vec::new();
    let mut n = 0u32;
    for (rest_s, piece) in &steps {
        n += (*rest_s * 10.0) as u32 % 40;
        if g.commit_frames(n, f64::from(flags >> 4) / 10.0, reader.style()).is_err() {
            return;
        }
        g.poll(&mut out);
        let Ok(script) = reader.read(piece) else { return };
        for u in &script.units {
            if g.push(u).is_err() {
                return;
            }
        }
    }
    g.finish(&mut out);
    for (k, f) in out.iter().enumerate() {
        assert_eq!(f.number as usize, k);
        assert!(f.low_level().all(|(_, v)| v.is_finite()));
    }
});
