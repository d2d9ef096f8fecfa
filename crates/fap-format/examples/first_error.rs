//! Prints the first error (strict mode) of each .fap file given: `path:line:col: message`.
fn main() {
    for path in std::env::args().skip(1) {
        match fap_format::fap::Stream::open(&path) {
            Ok(s) => println!("{path}: ok, {} frames", s.frames.len()),
            Err(e) => println!("{path}:{e}"),
        }
    }
}
