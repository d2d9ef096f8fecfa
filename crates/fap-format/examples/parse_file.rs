//! Streams .fap files from disk with the reader and prints frame counts and throughput;
//! useful for profiling (`perf record`) and for checking that memory stays flat.
use std::time::Instant;

fn main() {
    for path in std::env::args().skip(1) {
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        let start = Instant::now();
        let mut frames = 0u64;
        let result = fap_format::fap::Reader::open(&path, Default::default()).and_then(|mut r| {
            let mut frame = fap_format::fap::Frame::new(0);
            while r.read_frame_into(&mut frame)? {
                frames += 1;
            }
            Ok(())
        });
        let secs = start.elapsed().as_secs_f64();
        match result {
            Ok(()) => println!(
                "{path}: {frames} frames, {:.1} MB/s",
                size as f64 / secs / 1e6
            ),
            Err(e) => println!("{path}:{e}"),
        }
    }
}
