//! The binary FBA stream: round trips (property tests), a stream assembled bit by bit from
//! the syntax without the encoder, the Xface samples, and hostile input.

use fap_format::FapId;
use fap_format::fap::{ExpressionFields, Fap1, Fap2, FapMask, Frame, VisemeFields};
use fap_format::fba::{self, DecodeError, EncodeOptions, Problem};
use proptest::prelude::*;

fn id(n: u8) -> FapId {
    FapId::new(n).expect("fap")
}

fn decode(bytes: &[u8]) -> Result<Vec<Frame>, DecodeError> {
    fba::decode_all(bytes, "t", 1 << 20).map(|s| s.frames)
}

/// Checks that `back` is `orig` within half a step of `quant` everywhere, with the same
/// numbers and masks.
fn assert_close(orig: &[Frame], back: &[Frame], quant: u8) {
    assert_eq!(orig.len(), back.len());
    let q = u32::from(quant);
    for (a, b) in orig.iter().zip(back) {
        assert_eq!(a.number, b.number);
        assert_eq!(a.mask(), b.mask(), "frame {}", a.number);
        for (f, v) in a.low_level() {
            let got = b.get(f).expect("present");
            let half = fba::step(f, q) / 2.0;
            assert!(
                (f64::from(v) - f64::from(got)).abs() <= half + 1e-9,
                "frame {} FAP {}: {v} came back as {got} (half a step is {half})",
                a.number,
                f.number()
            );
        }
        let half = f64::from(quant) / 2.0;
        let near = |x: u8, y: u8| (f64::from(x) - f64::from(y)).abs() <= half;
        match (a.viseme, b.viseme) {
            (Some(Fap1::Viseme(x)), Some(Fap1::Viseme(y))) => {
                assert_eq!((x.select1, x.select2, x.def), (y.select1, y.select2, y.def));
                assert!(near(x.blend, y.blend), "{x:?} {y:?}");
            }
            (None, None) => {}
            other => panic!("FAP 1: {other:?}"),
        }
        match (a.expression, b.expression) {
            (Some(Fap2::Expression(x)), Some(Fap2::Expression(y))) => {
                assert_eq!(
                    (x.select1, x.select2, x.init_face, x.def),
                    (y.select1, y.select2, y.init_face, y.def)
                );
                assert!(near(x.intensity1, y.intensity1) && near(x.intensity2, y.intensity2));
            }
            (None, None) => {}
            other => panic!("FAP 2: {other:?}"),
        }
    }
}

/// Random frames (see [`any_frames`]); in half the streams, where both FAPs of a left/right
/// or inner/outer pair are present, the second takes the first's value, as in generated and
/// Xface streams, so that the encoder leaves some out for the decoder to fill in.
fn frames() -> impl Strategy<Value = Vec<Frame>> {
    (any_frames(), any::<bool>()).prop_map(|(mut frames, mirrored)| {
        if mirrored {
            let pairs = fap_format::tables::groups::LEFT_RIGHT_PAIRS
                .iter()
                .chain(&fap_format::tables::groups::INNER_OUTER_PAIRS);
            let pairs: Vec<(u8, u8)> = pairs.copied().collect();
            for f in &mut frames {
                for &(a, b) in &pairs {
                    if let (Some(v), Some(_)) = (f.get(id(a)), f.get(id(b))) {
                        f.set(id(b), v).expect("a low-level FAP");
                    }
                }
            }
        }
        frames
    })
}

/// Random frames: increasing numbers with gaps, a mask that changes now and then, values
/// within ±1500 (what any FAP can carry), and FAP 1/2 in Xface 1.0's compound form.
fn any_frames() -> impl Strategy<Value = Vec<Frame>> {
    let frame = (
        0u32..4,
        prop::collection::vec((3u8..=68, -1500i32..=1500), 0..20),
        prop::option::of((0u8..=14, 0u8..=14, 0u8..=63, any::<bool>())),
        prop::option::of((
            0u8..=6,
            0u8..=63,
            0u8..=6,
            0u8..=63,
            any::<bool>(),
            any::<bool>(),
        )),
        any::<bool>(),
    );
    prop::collection::vec(frame, 1..40).prop_map(|spec| {
        let mut out: Vec<Frame> = Vec::new();
        let mut number = 0u32;
        for (gap, values, vis, expr, keep_mask) in spec {
            number += gap;
            let mut f = Frame::new(number);
            number += 1;
            match (keep_mask, out.last()) {
                (true, Some(prev)) => {
                    // The previous mask, new values: predicted frames.
                    for (fap, _) in prev.low_level() {
                        f.set(
                            fap,
                            values.first().map_or(0, |v| v.1) as f32 * 0.5 + fap.number() as f32,
                        )
                        .expect("a low-level FAP");
                    }
                    f.viseme = prev.viseme.map(|_| {
                        Fap1::Viseme(VisemeFields::from_fields(
                            vis.map_or([1, 2, 3, 0], |v| [v.0, v.1, v.2, u8::from(v.3)]),
                        ))
                    });
                    f.expression = prev.expression.map(|_| {
                        Fap2::Expression(ExpressionFields::from_fields(
                            expr.map_or([1, 2, 3, 4, 0, 1], |e| {
                                [e.0, e.1, e.2, e.3, u8::from(e.4), u8::from(e.5)]
                            }),
                        ))
                    });
                }
                _ => {
                    for (fap, v) in values {
                        f.set(id(fap), v as f32).expect("a low-level FAP");
                    }
                    f.viseme = vis.map(|v| {
                        Fap1::Viseme(VisemeFields::from_fields([v.0, v.1, v.2, u8::from(v.3)]))
                    });
                    f.expression = expr.map(|e| {
                        Fap2::Expression(ExpressionFields::from_fields([
                            e.0,
                            e.1,
                            e.2,
                            e.3,
                            u8::from(e.4),
                            u8::from(e.5),
                        ]))
                    });
                }
            }
            out.push(f);
        }
        out
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn decode_of_encode_is_within_half_a_step(
        frames in frames(),
        quant in 1u8..=31,
        intra_every in 0u32..6,
    ) {
        let opts = EncodeOptions::default().fap_quant(quant).intra_every(intra_every);
        let enc = fba::encode(&frames, 25.0, &opts).expect("encodes");
        prop_assert!(fba::looks_like_fba(&enc.bytes));
        let back = decode(&enc.bytes).expect("decodes");
        assert_close(&frames, &back, quant);
    }

    #[test]
    fn values_on_the_grid_come_back_exactly(
        frames in frames(),
        quant in 1u8..=8,
    ) {
        // Move every value onto its step.
        let q = u32::from(quant);
        let on_grid: Vec<Frame> = frames
            .into_iter()
            .map(|mut f| {
                let values: Vec<(FapId, f32)> = f.low_level().collect();
                for (fap, v) in values {
                    let s = fba::step(fap, q);
                    f.set(fap, ((f64::from(v) / s).round() * s) as f32).expect("a low-level FAP");
                }
                f
            })
            .collect();
        let enc = fba::encode(&on_grid, 25.0, &EncodeOptions::default().fap_quant(quant)).expect("encodes");
        let back = decode(&enc.bytes).expect("decodes");
        for (a, b) in on_grid.iter().zip(&back) {
            for (fap, v) in a.low_level() {
                prop_assert_eq!(Some(v), b.get(fap));
            }
        }
    }

    #[test]
    fn every_prefix_and_flipped_bit_fails_cleanly(frames in frames(), cut in any::<prop::sample::Index>(), flip in any::<prop::sample::Index>()) {
        let enc = fba::encode(&frames, 25.0, &EncodeOptions::default()).expect("encodes");
        let n = cut.index(enc.bytes.len());
        let _ = decode(&enc.bytes[..n]);
        let mut bad = enc.bytes.clone();
        let bit = flip.index(bad.len() * 8);
        bad[bit / 8] ^= 0x80 >> (bit % 8);
        let _ = decode(&bad);
    }
}

// ---------------------------------------------------------------------------------------
// A stream assembled bit by bit from the syntax tables (docs/formats.md), with this test's
// own arithmetic coder for fresh (uniform) models. It does not call the encoder.

/// Payload bits with the stuffing rule (a 1 after 22 zeros), and aligned start codes.
#[derive(Default)]
struct Bits {
    bits: Vec<bool>,
    zeros: u32,
}

impl Bits {
    fn put(&mut self, value: u32, n: u32) {
        for k in (0..n).rev() {
            let b = (value >> k) & 1 == 1;
            self.bits.push(b);
            self.zeros = if b { 0 } else { self.zeros + 1 };
            if self.zeros == 22 {
                self.bits.push(true);
                self.zeros = 0;
            }
        }
    }

    fn start_code(&mut self, code: u8) {
        while !self.bits.len().is_multiple_of(8) {
            self.bits.push(false);
        }
        for k in (0..32).rev() {
            self.bits
                .push(((0x0000_0100u32 | u32::from(code)) >> k) & 1 == 1);
        }
        self.zeros = 0;
    }

    fn bytes(mut self) -> Vec<u8> {
        while !self.bits.len().is_multiple_of(8) {
            self.bits.push(false);
        }
        self.bits
            .chunks(8)
            .map(|c| c.iter().fold(0u8, |b, &x| (b << 1) | u8::from(x)))
            .collect()
    }
}

/// A 16-bit integer arithmetic coder for symbols of fresh uniform models (`symbol` of `n`).
struct Coder {
    low: u32,
    high: u32,
    follow: u32,
}

impl Coder {
    fn new() -> Coder {
        Coder {
            low: 0,
            high: 0xffff,
            follow: 0,
        }
    }

    fn out(&mut self, bits: &mut Bits, b: bool) {
        bits.put(u32::from(b), 1);
        for _ in 0..self.follow {
            bits.put(u32::from(!b), 1);
        }
        self.follow = 0;
    }

    fn code(&mut self, bits: &mut Bits, symbol: u32, n: u32) {
        let width = self.high - self.low + 1;
        self.high = self.low + width * (symbol + 1) / n - 1;
        self.low += width * symbol / n;
        loop {
            if self.high < 0x8000 {
                self.out(bits, false);
            } else if self.low >= 0x8000 {
                self.out(bits, true);
                self.low -= 0x8000;
                self.high -= 0x8000;
            } else if self.low >= 0x4000 && self.high < 0xc000 {
                self.follow += 1;
                self.low -= 0x4000;
                self.high -= 0x4000;
            } else {
                break;
            }
            self.low *= 2;
            self.high = self.high * 2 + 1;
        }
    }

    fn flush(mut self, bits: &mut Bits) {
        self.follow += 1;
        let b = self.low >= 0x4000;
        self.out(bits, b);
    }
}

/// An intra plane's start code and header at 25 fps, up to and with `fap_quant` 2.
fn intra_start(b: &mut Bits) {
    b.start_code(0xBB);
    b.put(1, 1); // is_intra
    b.put(1, 2); // fba_object_mask: FAPs
    b.put(1, 1); // is_frame_rate
    b.put(25, 8); // frame_rate
    b.put(0, 4); // seconds
    b.put(0, 1); // frequency_offset
    b.put(0, 1); // is_time_code
    b.put(0, 1); // skip_frames
    b.put(2, 5); // fap_quant
}

/// The plane header of an intra plane at 25 fps with fap_quant 2, FAP 1 and FAPs 3 and 5.
fn intra_header(b: &mut Bits) {
    intra_start(b);
    // Group 1 (FAP 1, 2): a mask, FAP 1 only.
    b.put(1, 1);
    b.put(1, 2);
    b.put(0b10, 2);
    // Group 2 (FAP 3..18): a mask with FAPs 3 and 5.
    b.put(1, 1);
    b.put(1, 2);
    b.put(0b1010_0000_0000_0000, 16);
    // Groups 3..10: nothing.
    for _ in 3..=10 {
        b.put(1, 1);
        b.put(0, 2);
    }
    b.put(0, 1); // gender
    b.put(0, 1); // coding_type: predictive
    b.put(0, 4); // no new ranges: the defaults
}

#[test]
fn a_stream_assembled_from_the_syntax_decodes() {
    let mut b = Bits::default();
    b.start_code(0xBA);
    // Blend and intensity at fap_quant 2: 0..=32. FAP 3 (QP 4): step 8, default intra range
    // ±540, predicted ±180. FAP 5 (QP 2): step 4, intra ±930, predicted ±300.

    // Frame 0, intra: viseme 3/0, blend 40 (→ 20 steps), def; FAP 3 = 200, FAP 5 = -36.
    intra_header(&mut b);
    let mut c = Coder::new();
    c.code(&mut b, 3, 15);
    c.code(&mut b, 0, 15);
    c.code(&mut b, 20, 33);
    c.flush(&mut b);
    b.put(1, 1); // viseme_def
    let mut c = Coder::new();
    c.code(&mut b, 25 + 540, 1081);
    c.code(&mut b, (-9i32 + 930) as u32, 1861);
    c.flush(&mut b);

    // Frame 1, intra: viseme 5/2, blend 63 (→ 32 steps), no def; FAP 3 = 0, FAP 5 = 100.
    intra_header(&mut b);
    let mut c = Coder::new();
    c.code(&mut b, 5, 15);
    c.code(&mut b, 2, 15);
    c.code(&mut b, 32, 33);
    c.flush(&mut b);
    b.put(0, 1);
    let mut c = Coder::new();
    c.code(&mut b, 540, 1081);
    c.code(&mut b, 25 + 930, 1861);
    c.flush(&mut b);

    // Frame 3 (one skipped), predicted: viseme 6/2, blend 60 (30 steps), def;
    // FAP 3 = 16 (+2 steps), FAP 5 = 92 (−2 steps).
    b.put(0, 1); // is_intra
    b.put(1, 2);
    b.put(1, 1); // skip_frames
    b.put(1, 4); // one frame
    let mut c = Coder::new();
    c.code(&mut b, 1 + 14, 29);
    c.code(&mut b, 14, 29);
    c.code(&mut b, (30 - 32 + 32) as u32, 65);
    c.flush(&mut b);
    b.put(1, 1);
    let mut c = Coder::new();
    c.code(&mut b, 2 + 180, 361);
    c.code(&mut b, (-2i32 + 300) as u32, 601);
    c.flush(&mut b);
    b.start_code(0xB1);

    let stream = fba::decode_all(&b.bytes()[..], "fixture", 100).expect("decodes");
    assert_eq!(stream.header.fps, 25.0);
    let f = &stream.frames;
    let numbers: Vec<u32> = f.iter().map(|x| x.number).collect();
    assert_eq!(numbers, [0, 1, 3]);
    let vis = |x: &Frame| match x.viseme {
        Some(Fap1::Viseme(v)) => v.fields(),
        other => panic!("{other:?}"),
    };
    assert_eq!(vis(&f[0]), [3, 0, 40, 1]);
    assert_eq!(vis(&f[1]), [5, 2, 63, 0]);
    assert_eq!(vis(&f[2]), [6, 2, 60, 1]);
    let low = |x: &Frame| (x.get(id(3)), x.get(id(5)));
    assert_eq!(low(&f[0]), (Some(200.0), Some(-36.0)));
    assert_eq!(low(&f[1]), (Some(0.0), Some(100.0)));
    assert_eq!(low(&f[2]), (Some(16.0), Some(92.0)));
    assert!(
        f.iter()
            .all(|x| x.expression.is_none() && x.low_level_mask().len() == 2)
    );
}

#[test]
fn a_group_with_mask_type_2_has_its_missing_faps_filled_in() {
    let mut b = Bits::default();
    b.start_code(0xBA);
    intra_start(&mut b);
    b.put(1, 1); // group 1: nothing
    b.put(0, 2);
    // Group 2: mask type 2 (the decoder interpolates), FAPs 3 and 6 sent.
    b.put(1, 1);
    b.put(2, 2);
    b.put(0b1001_0000_0000_0000, 16);
    // Group 8 (outer lips): mask type 1, FAP 53 sent, so 54 (and FAPs 51/52 from the
    // inner lips) stay absent.
    for group in 3..=10 {
        b.put(1, 1);
        if group == 8 {
            b.put(1, 2);
            b.put(0b00_1000_0000, 10);
        } else {
            b.put(0, 2);
        }
    }
    b.put(0, 1); // gender
    b.put(0, 1); // coding_type
    b.put(0, 4); // default ranges: FAP 3 ±540, FAP 6 ±300, FAP 53 ±300 (intra, quant 2)
    let mut c = Coder::new();
    c.code(&mut b, 540 + 10, 1081); // FAP 3: 10 steps of 8 = 80
    c.code(&mut b, 300 - 5, 601); // FAP 6: -5 steps of 4 = -20
    c.code(&mut b, 300 + 7, 601); // FAP 53: 7 steps of 4 = 28
    c.flush(&mut b);
    b.start_code(0xB1);

    let f = &fba::decode_all(&b.bytes()[..], "fixture", 10)
        .expect("decodes")
        .frames;
    assert_eq!(f.len(), 1);
    let got: Vec<(u8, f32)> = f[0].low_level().map(|(k, v)| (k.number(), v)).collect();
    // Group 2 gains FAP 7 from 6 (left/right); none of its other FAPs has a sent
    // counterpart. Group 8 has mask type 1: FAP 54 stays absent beside 53.
    assert_eq!(got, [(3, 80.0), (6, -20.0), (7, -20.0), (53, 28.0)]);
}

#[test]
fn symmetric_faps_are_coded_once_and_come_back_all() {
    let frames: Vec<Frame> = (0..50u32)
        .map(|n| {
            let mut f = Frame::new(n);
            let open = (f64::from(n) * 0.7).sin() * 200.0;
            f.set(id(3), (open / 4.0).round() as f32 * 4.0)
                .expect("low-level");
            for fap in [6, 7, 12, 13, 59, 60] {
                f.set(id(fap), (open * 0.3).round() as f32 * 2.0)
                    .expect("low-level");
            }
            // One-sided: FAP 19 without 20, and FAP 4 without its outer 51.
            f.set(id(19), 30.0).expect("low-level");
            f.set(id(4), -(open * 0.2).round() as f32 * 2.0)
                .expect("low-level");
            f
        })
        .collect();
    let all =
        fba::encode(&frames, 25.0, &EncodeOptions::default().interpolate(false)).expect("encodes");
    let fewer = fba::encode(&frames, 25.0, &EncodeOptions::default()).expect("encodes");
    assert!(
        fewer.bytes.len() * 10 < all.bytes.len() * 8,
        "{} bytes with interpolation, {} without",
        fewer.bytes.len(),
        all.bytes.len()
    );
    for bytes in [&all.bytes, &fewer.bytes] {
        let back = decode(bytes).expect("decodes");
        assert_close(&frames, &back, 1);
        // Values on the grid: exactly the input, and the missing sides stay missing.
        assert!(back == frames, "the decoded frames differ from the input");
    }
}

// ---------------------------------------------------------------------------------------

#[path = "../../../tests/support/third_party.rs"]
mod shared;
use shared::third_party;

#[test]
fn the_xface_samples_survive_within_half_a_step() {
    let Some(dir) = third_party("") else { return };
    let mut n = 0;
    for entry in std::fs::read_dir(dir.join("xface/faps")).expect("samples") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "fap") {
            continue;
        }
        let bytes = std::fs::read(&path).expect("read");
        let stream = fap_format::fap::read(&bytes[..]).expect("a sample");
        for quant in [1u8, 2, 4, 8] {
            let enc = fba::encode(
                &stream.frames,
                stream.header.fps,
                &EncodeOptions::default().fap_quant(quant),
            )
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let back = decode(&enc.bytes).expect("decodes");
            assert_close(&stream.frames, &back, quant);
        }
        n += 1;
    }
    assert_eq!(n, 8);
}

// ---------------------------------------------------------------------------------------
// Hostile input.

fn problem(bytes: &[u8]) -> Problem {
    match decode(bytes) {
        Err(DecodeError::Invalid { problem, .. }) => problem,
        other => panic!("expected an invalid-content error, got {other:?}"),
    }
}

fn sample() -> Vec<u8> {
    let mut frames = Vec::new();
    for n in 0..30u32 {
        let mut f = Frame::new(n);
        f.set(id(3), (n * 10) as f32).expect("a low-level FAP");
        f.set(id(31), 50.0 - n as f32).expect("a low-level FAP");
        frames.push(f);
    }
    fba::encode(&frames, 25.0, &EncodeOptions::default())
        .expect("encodes")
        .bytes
}

#[test]
fn hostile_streams_get_clear_errors() {
    let good = sample();
    // `sample` encodes frames 0 to 29.
    assert_eq!(decode(&good).expect("valid").len(), 30);
    // Truncated anywhere: an error, never a panic; cut before the end code: truncation.
    for n in 0..good.len() {
        assert!(decode(&good[..n]).is_err(), "a prefix of {n} bytes");
    }
    assert!(matches!(
        problem(&good[..good.len() - 4]),
        Problem::NoEndCode | Problem::Truncated
    ));
    // Not an FBA stream.
    assert_eq!(problem(b"2.1 name 25 3\n"), Problem::NotFba);
    assert_eq!(problem(&[0, 0, 1, 0xB0]), Problem::NotFba);
    // A P plane first.
    assert_eq!(
        problem(&[0, 0, 1, 0xBA, 0b0010_0000, 0, 0, 1, 0xB1]),
        Problem::PBeforeIntra
    );
    // Body animation parameters, and the DCT mode.
    assert_eq!(
        problem(&[0, 0, 1, 0xBA, 0, 0, 1, 0xBB, 0b1100_0000]),
        Problem::Baps
    );
    let mut dct = fba::encode(&[Frame::new(0)], 25.0, &EncodeOptions::default())
        .expect("encodes")
        .bytes;
    // The coding_type bit of this empty intra plane: after 8 header bytes, 1+2+1+8+4+1+1+1 = 19
    // header bits, 5 of fap_quant, 10 × 3 of group masks and the gender bit: bit 55.
    let bit = 8 * 8 + 55;
    dct[bit / 8] |= 0x80 >> (bit % 8);
    assert_eq!(problem(&dct), Problem::Dct);
    // Endless skip chunks: an intra plane at 25 fps whose skip_frames chunks are all 15.
    // Bits: 1 01 1 00011001 0000 0 0 1, then ones.
    let mut skips = vec![
        0,
        0,
        1,
        0xBA,
        0,
        0,
        1,
        0xBB,
        0b1011_0001,
        0b1001_0000,
        0b0011_1111,
    ];
    skips.extend(std::iter::repeat_n(0xff, 1 << 20));
    assert!(matches!(problem(&skips), Problem::TooManySkipped(_)));
    // 23 zeros inside a plane: the emulation-prevention bit is missing. Every low-level FAP
    // of an intra plane (every one coded), and its arithmetic-coded values overwritten with
    // zeros.
    let mut all = Frame::new(0);
    for n in 3..=68 {
        all.set(id(n), 0.0).expect("a low-level FAP");
    }
    let mut zeros = fba::encode(&[all], 25.0, &EncodeOptions::default().interpolate(false))
        .expect("encodes")
        .bytes;
    let end = zeros.len() - 4;
    zeros[17..end].iter_mut().for_each(|b| *b = 0);
    assert_eq!(problem(&zeros), Problem::Emulation);
    // A marker bit of 0 (the first group's marker, after fap_quant).
    let mut marker = fba::encode(&[Frame::new(0)], 25.0, &EncodeOptions::default())
        .expect("encodes")
        .bytes;
    let bit = 8 * 8 + 19 + 5;
    marker[bit / 8] &= !(0x80 >> (bit % 8));
    assert_eq!(problem(&marker), Problem::Marker);
}

#[test]
fn a_megabyte_of_noise_never_panics() {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut noise = vec![0u8; 1 << 20];
    for b in &mut noise {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        *b = x as u8;
    }
    assert_eq!(problem(&noise), Problem::NotFba);
    // The same behind a valid start code and plane start.
    let mut framed = vec![0, 0, 1, 0xBA, 0, 0, 1, 0xBB];
    framed.extend(&noise);
    let _ = decode(&framed);
}

#[test]
fn encoder_refuses_what_it_cannot_code() {
    let mut f = Frame::new(0);
    f.set(id(3), 1e9).expect("a low-level FAP");
    assert!(matches!(
        fba::encode(&[f], 25.0, &EncodeOptions::default()),
        Err(fba::EncodeError::OutOfRange { fap: 3, .. })
    ));
    let mut f = Frame::new(0);
    f.viseme = Some(Fap1::Single(3.0));
    assert!(matches!(
        fba::encode(&[f.clone()], 25.0, &EncodeOptions::default()),
        Err(fba::EncodeError::SingleHighLevel(0, 1))
    ));
    // Left out with the FAP selection, it encodes.
    let mut low = FapMask::ALL;
    low.remove(FapId::VISEME);
    assert!(fba::encode(&[f], 25.0, &EncodeOptions::default().faps(low)).is_ok());
    assert!(matches!(
        fba::encode(
            &[Frame::new(5), Frame::new(5)],
            25.0,
            &EncodeOptions::default()
        ),
        Err(fba::EncodeError::Order {
            index: 1,
            number: 5
        })
    ));
    assert!(fba::encode(&[Frame::new(0)], 0.0, &EncodeOptions::default()).is_err());
    assert!(
        fba::encode(
            &[Frame::new(0)],
            25.0,
            &EncodeOptions::default().fap_quant(0)
        )
        .is_err()
    );
}

/// An intra plane with FAP 1 only (viseme 5/0, blend 0), as [`intra_header`] writes it but
/// with group 2 empty, then `then` appended.
fn viseme_only(then: impl FnOnce(&mut Bits)) -> Vec<u8> {
    let mut b = Bits::default();
    b.start_code(0xBA);
    b.start_code(0xBB);
    b.put(0b1011, 4); // intra, FAPs, is_frame_rate
    b.put(25, 8);
    b.put(0, 4 + 1 + 1 + 1); // seconds, offset, time code, skip
    b.put(2, 5); // fap_quant
    b.put(1, 1);
    b.put(1, 2);
    b.put(0b10, 2); // group 1: FAP 1
    for _ in 2..=10 {
        b.put(1, 1);
        b.put(0, 2);
    }
    b.put(0, 2 + 4); // gender, coding_type, no new ranges
    let mut c = Coder::new();
    c.code(&mut b, 5, 15);
    c.code(&mut b, 0, 15);
    c.code(&mut b, 0, 33);
    c.flush(&mut b);
    b.put(0, 1);
    then(&mut b);
    b.start_code(0xB1);
    b.bytes()
}

#[test]
fn a_predicted_value_beyond_its_field_is_a_range_error() {
    // One good P frame (select1 5 → 6), then one that adds 14 more: 20 > 14.
    let bytes = viseme_only(|b| {
        for d in [1u32, 14] {
            b.put(0, 1);
            b.put(1, 2);
            b.put(0, 1);
            let mut c = Coder::new();
            c.code(b, d + 14, 29);
            c.code(b, 14, 29);
            c.code(b, 32, 65);
            c.flush(b);
            b.put(0, 1);
        }
    });
    match decode(&bytes) {
        Err(DecodeError::Invalid {
            problem:
                Problem::Range {
                    fap: 1,
                    value: 20,
                    min: 0,
                    max: 14,
                },
            bit,
        }) => assert!(bit > 8 * 8, "bit {bit}"),
        other => panic!("{other:?}"),
    }
    // Without the second frame it decodes.
    let ok = viseme_only(|_| {});
    assert_eq!(decode(&ok).expect("valid").len(), 1);
}

#[test]
fn a_mask_cut_short_is_truncation_at_its_bit() {
    // An intra plane that ends inside group 2's mask bits.
    let mut b = Bits::default();
    b.start_code(0xBA);
    b.start_code(0xBB);
    b.put(0b1011, 4);
    b.put(25, 8);
    b.put(0, 7);
    b.put(1, 5);
    b.put(1, 1);
    b.put(0, 2); // group 1: none
    b.put(1, 1);
    b.put(1, 2); // group 2: a mask of 16 bits follows...
    b.put(0b101, 3); // ...but only 3 come
    let bytes = b.bytes();
    match decode(&bytes) {
        Err(DecodeError::Invalid {
            problem: Problem::Truncated,
            bit,
        }) => {
            // Past the bits present: the start of the next byte at most.
            assert!(
                bit >= 8 * 8 + 33 && bit <= bytes.len() as u64 * 8,
                "bit {bit}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_streaming_encoder_writes_what_encode_does_in_bounded_groups() {
    // A stream longer than a group may be: same mask, slowly changing values.
    let n = fba::MAX_GROUP_FRAMES * 2 + 17;
    let frames: Vec<Frame> = (0..n)
        .map(|i| {
            let mut f = Frame::new(i as u32 * 2);
            f.set(FapId::OPEN_JAW, (i % 300) as f32).expect("low-level");
            f.set(id(19), -((i % 50) as f32)).expect("low-level");
            f
        })
        .collect();
    let opts = EncodeOptions::default();
    let whole = fba::encode(&frames, 25.0, &opts).expect("encodes");
    let mut e = fba::Encoder::new(Vec::new(), 25.0, &opts).expect("starts");
    for f in &frames {
        e.write_frame(f).expect("writes");
    }
    let (bytes, summary) = e.finish().expect("finishes");
    assert_eq!(bytes, whole.bytes, "the same bytes, frame by frame");
    assert_eq!(summary.frames, n);
    // Each group holds at most MAX_GROUP_FRAMES frames: 3 intra planes, not 1.
    assert_eq!(summary.intra_frames, 3);
    assert_close(&frames, &decode(&bytes).expect("decodes"), 1);
}

#[test]
fn the_streaming_encoder_reports_a_failing_writer() {
    struct Full;
    impl std::io::Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::other("disk full"))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let e = fba::Encoder::new(Full, 25.0, &EncodeOptions::default());
    assert!(matches!(e, Err(fba::WriteError::Io(_))));
}
