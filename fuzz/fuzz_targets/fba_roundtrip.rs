//! Structured frames through the `.fba` encoder and decoder at any fap_quant and intra
//! period: the encoder refuses them or the decoder gives every value back within half a
//! step, with the same frame numbers and masks.
#![no_main]
use arbitrary::Arbitrary;
use fap_format::FapId;
use fap_format::fap::{ExpressionFields, Fap1, Fap2, Frame, VisemeFields};
use fap_format::fba::{self, EncodeOptions};

#[derive(Arbitrary, Debug)]
struct Input {
    quant: u8,
    intra_every: u8,
    fps: u16,
    frames: Vec<(u8, Vec<(u8, i16)>, Option<(u8, u8, u8, bool)>, Option<(u8, u8, u8, u8, bool, bool)>)>,
}

libfuzzer_sys::fuzz_target!(|input: Input| {
    let quant = 1 + input.quant % 31;
    let mut number = 0u32;
    let frames: Vec<Frame> = input
        .frames
        .into_iter()
        .take(200)
        .map(|(gap, values, v, e)| {
            number += u32::from(gap % 4);
            let mut f = Frame::new(number);
            number += 1;
            for (n, x) in values {
                if let Some(id) = FapId::new(3 + n % 66) {
                    f.set(id, f32::from(x % 2000)).expect("3 to 68 are low-level");
                }
            }
            f.viseme = v.map(|(a, b, c, d)| Fap1::Viseme(VisemeFields { select1: a % 15, select2: b % 15, blend: c % 64, def: d }));
            f.expression = e.map(|(a, b, c, d, g, h)| {
                Fap2::Expression(ExpressionFields { select1: a % 7, intensity1: b % 64, select2: c % 7, intensity2: d % 64, init_face: g, def: h })
            });
            f
        })
        .collect();
    let fps = f64::from(input.fps % 2000 + 1) / 8.0;
    let opts = EncodeOptions::default().fap_quant(quant).intra_every(u32::from(input.intra_every % 8));
    let Ok(enc) = fba::encode(&frames, fps, &opts) else { return };
    let back = fba::decode_all(&enc.bytes[..], "f", 1 << 16).expect("what the encoder writes decodes");
    assert_eq!(back.frames.len(), frames.len());
    for (a, b) in frames.iter().zip(&back.frames) {
        assert_eq!(a.number, b.number);
        assert_eq!(a.mask(), b.mask());
        for (fap, x) in a.low_level() {
            let y = b.get(fap).expect("present");
            let half = fba::step(fap, u32::from(quant)) / 2.0;
            assert!((f64::from(x) - f64::from(y)).abs() <= half + 1e-9, "FAP {}: {x} -> {y}", fap.number());
        }
    }
});
