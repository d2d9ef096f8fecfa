fn main() {
    let path = std::env::args().nth(1).expect("a .fap");
    let q: u8 = std::env::args().nth(2).map_or(1, |s| s.parse().expect("q"));
    let bytes = std::fs::read(&path).expect("read");
    let s = fap_format::fap::read(&bytes[..]).expect("fap");
    let enc = fap_format::fba::encode(&s.frames, s.header.fps, &fap_format::fba::EncodeOptions::default().fap_quant(q)).expect("encode");
    let dec = fap_format::fba::decode_all(&enc.bytes[..], "x", 1 << 24).expect("decode");
    let mut max_err = 0f64;
    for (a, b) in s.frames.iter().zip(&dec.frames) {
        assert_eq!(a.mask(), b.mask(), "mask {}", a.number);
        for (f, v) in a.low_level() {
            let e = (f64::from(v) - f64::from(b.get(f).unwrap())).abs();
            let st = fap_format::fba::step(f, u32::from(q));
            assert!(e <= st / 2.0 + 1e-6, "frame {} fap {} {} vs {:?}", a.number, f.number(), v, b.get(f));
            max_err = max_err.max(e);
        }
    }
    assert_eq!(s.frames.len(), dec.frames.len());
    let secs = s.frames.len() as f64 / s.header.fps;
    println!("{path}: {} frames, {} bytes, {:.2} kbit/s, intra {}, max err {max_err}, text {} bytes", s.frames.len(), enc.bytes.len(), enc.bytes.len() as f64 * 8.0 / secs / 1000.0, enc.intra_frames, bytes.len());
}
