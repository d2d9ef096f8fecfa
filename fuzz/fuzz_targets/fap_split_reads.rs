//! The same frames whether the input arrives whole or one byte per read.
#![no_main]
use fap_format::fap::{self, ReadOptions};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let opts = ReadOptions::default().limits(fap_fuzz::limits());
    let whole = fap::read_with(data, opts).map(|l| l.stream).map_err(|e| e.to_string());
    let slow = fap::read_with(std::io::BufReader::with_capacity(1, data), opts).map(|l| l.stream).map_err(|e| e.to_string());
    assert_eq!(whole, slow);
});
