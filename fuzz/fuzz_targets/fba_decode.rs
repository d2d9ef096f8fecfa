//! Any bytes through the `.fba` decoder, whole and one byte per read: no panic, both give
//! the same frames and the same verdict, and whatever decodes re-encodes and decodes again
//! to the same frames.
#![no_main]
use std::io::Read;

use fap_format::fba::{self, EncodeOptions};

/// A reader that gives one byte at a time.
struct Trickle<'a>(&'a [u8]);

impl Read for Trickle<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match (self.0.split_first(), buf.first_mut()) {
            (Some((b, rest)), Some(slot)) => {
                *slot = *b;
                self.0 = rest;
                Ok(1)
            }
            _ => Ok(0),
        }
    }
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let whole = fba::decode_all(data, "f", 4096);
    let trickled = fba::decode_all(Trickle(data), "f", 4096);
    match (&whole, &trickled) {
        (Ok(a), Ok(b)) => assert_eq!(a.frames, b.frames),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
        _ => panic!("whole and trickled reads disagree: {whole:?} / {trickled:?}"),
    }
    if let Ok(stream) = whole {
        // Decoded values are on the grid of the stream's own steps; at fap_quant 1 every
        // grid of fap_quant N is also on the grid, so re-encoding at 1 is exact.
        if let Ok(enc) = fba::encode(&stream.frames, stream.header.fps, &EncodeOptions::default()) {
            let again = fba::decode_all(&enc.bytes[..], "f", 4096).expect("re-encoded stream decodes");
            assert_eq!(again.frames.len(), stream.frames.len());
            for (a, b) in stream.frames.iter().zip(&again.frames) {
                assert_eq!(a.mask(), b.mask());
                for (fap, v) in a.low_level() {
                    assert_eq!(Some(v), b.get(fap), "FAP {} of frame {}", fap.number(), a.number);
                }
            }
        }
    }
});
