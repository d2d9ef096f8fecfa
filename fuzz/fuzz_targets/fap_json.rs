//! Any bytes through the JSON reader; whatever it accepts writes and reads back the same.
#![no_main]
use fap_format::fap;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(stream) = fap::json::from_reader(data) {
        let bytes = fap::json::to_writer(Vec::new(), &stream).expect("in memory");
        let again = fap::json::from_reader(&bytes[..]).expect("our own JSON reads back");
        assert_eq!(again, stream);
    }
});
