//! Bit rate and error of the binary FBA stream for `.fap` files, at fap_quant 1, 2, 4, 8:
//!
//! ```sh
//! cargo run --release -p fap-format --example fba_rates -- FILE.fap...
//! ```
//!
//! Prints, per file and fap_quant, the `.fba` size, its bit rate at the file's frame rate,
//! and the largest and RMS error over every value of every frame, in FAP units.

use fap_format::fba::{self, EncodeOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("file\tframes\tfps\ttext_bytes\tquant\tfba_bytes\tkbit_s\tmax_err\trms_err");
    for path in std::env::args().skip(1) {
        let bytes = std::fs::read(&path)?;
        let stream = fap_format::fap::read(&bytes[..])?;
        let seconds = stream.frames.len() as f64 / stream.header.fps;
        for quant in [1u8, 2, 4, 8] {
            let opts = EncodeOptions::default().fap_quant(quant);
            let enc = fba::encode(&stream.frames, stream.header.fps, &opts)?;
            let back = fba::decode_all(&enc.bytes[..], "back", 1 << 24)?;
            let (mut max, mut sum, mut n) = (0f64, 0f64, 0usize);
            for (a, b) in stream.frames.iter().zip(&back.frames) {
                for (fap, v) in a.low_level() {
                    let e = f64::from(v) - f64::from(b.get(fap).unwrap_or(0.0));
                    max = max.max(e.abs());
                    sum += e * e;
                    n += 1;
                }
            }
            let rms = if n == 0 { 0.0 } else { (sum / n as f64).sqrt() };
            println!(
                "{path}\t{}\t{}\t{}\t{quant}\t{}\t{:.2}\t{max}\t{rms:.2}",
                stream.frames.len(),
                stream.header.fps,
                bytes.len(),
                enc.bytes.len(),
                enc.bytes.len() as f64 * 8.0 / seconds / 1000.0
            );
        }
    }
    Ok(())
}
