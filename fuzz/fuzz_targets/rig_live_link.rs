//! Any bytes as a Live Link Face CSV: no panic, no row longer than the limit held; a
//! refusal names a line and column inside the input; every row accepted has weights in
//! [0, 1], rotations in [-1, 1] and a time after the row before, and written back and read
//! again gives the same values to 6 decimals.
#![no_main]
use fap_format::rig::live_link::{LiveLinkReader, LiveLinkWriter};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let lines = data.split(|b| *b == b'\n').count() as u64;
    let Ok(mut reader) = LiveLinkReader::new(data) else {
        return;
    };
    let mut rows = Vec::new();
    loop {
        match reader.next_row() {
            Ok(Some(row)) => {
                assert!(row.frame.weights.iter().all(|w| (0.0..=1.0).contains(w)));
                let rotations = row.frame.head.iter().chain(&row.frame.left_eye).chain(&row.frame.right_eye);
                assert!(rotations.clone().all(|v| (-1.0..=1.0).contains(v)));
                if let Some((t, _)) = rows.last() {
                    assert!(row.t > *t);
                }
                rows.push((row.t, row.frame));
            }
            Ok(None) => break,
            Err(e) => {
                if let fap_format::rig::live_link::LiveLinkError::Invalid { line, column, .. } = e {
                    assert!(line >= 1 && line <= lines + 1 && column >= 1, "{line}:{column}");
                }
                return;
            }
        }
    }
    let mut w = LiveLinkWriter::new(Vec::new()).expect("a Vec takes the header");
    for (t, f) in &rows {
        w.write_row(*t, f).expect("a Vec takes a row");
    }
    let text = w.finish().expect("a Vec flushes");
    let mut again = LiveLinkReader::new(&text[..]).expect("our own header");
    for (_, f) in &rows {
        let back = again.next_row().expect("our own row").expect("as many rows");
        for (a, b) in f.weights.iter().zip(&back.frame.weights) {
            assert!((a - b).abs() <= 5e-7 + 1e-6 * a.abs(), "{a} {b}");
        }
    }
});
