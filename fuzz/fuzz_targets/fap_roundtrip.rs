//! Structured streams: write -> read gives the same stream, in every dialect.
#![no_main]
use arbitrary::Arbitrary;
use fap_format::FapId;
use fap_format::fap::{Dialect, ExpressionFields, Fap1, Fap2, Frame, Header, Stream, VisemeFields};

#[derive(Arbitrary, Debug)]
struct Input {
    dialect: u8,
    name: String,
    fps: u16,
    frames: Vec<(Vec<(u8, f32)>, Option<(u8, u8, u8, bool)>, Option<(u8, u8, u8, u8, bool, bool)>, Option<f32>, Vec<String>)>,
    comments: Vec<String>,
}

libfuzzer_sys::fuzz_target!(|input: Input| {
    let dialect = Dialect::ALL[usize::from(input.dialect) % 4];
    let compound = dialect.compound_high_level();
    let frames: Vec<Frame> = input
        .frames
        .into_iter()
        .take(64)
        .enumerate()
        .map(|(i, (values, v, e, single, comments))| {
            let mut f = Frame::new(i as u32);
            for (n, x) in values {
                if let Some(id) = FapId::new(3 + n % 66) {
                    f.set(id, x).expect("3 to 68 are low-level");
                }
            }
            if compound {
                f.viseme = v.map(|(a, b, c, d)| Fap1::Viseme(VisemeFields { select1: a % 15, select2: b % 15, blend: c % 64, def: d }));
                f.expression = e.map(|(a, b, c, d, g, h)| {
                    Fap2::Expression(ExpressionFields { select1: a % 7, intensity1: b % 64, select2: c % 7, intensity2: d % 64, init_face: g, def: h })
                });
            } else {
                f.viseme = single.map(Fap1::Single);
            }
            f.comments = comments;
            f
        })
        .collect();
    let mut header = Header::new(input.name, f64::from(input.fps.max(1)), frames.len() as u64);
    header.comments = input.comments;
    let stream = Stream { header, frames, trailing_comments: vec![] };
    // Invalid names, non-finite values and comments with line breaks are refused by the
    // writer; anything it writes must read back identically.
    fap_fuzz::rewrite(&stream, dialect);
});
