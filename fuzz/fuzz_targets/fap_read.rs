//! Any bytes through the .fap reader, in every dialect and mode.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| fap_fuzz::read_everything(data));
