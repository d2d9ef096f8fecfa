//! The README's library example: stream the frames of a fixture.
use fap_format::{FapId, fap};

fn main() -> Result<(), fap::Error> {
    let file = std::io::BufReader::new(std::fs::File::open("fixtures/fap/xface_001.fap")?);
    let mut reader = fap::Reader::new(file)?; // reads and checks the header
    println!("{} fps", reader.header().fps);
    let jaw = FapId::from_name("open_jaw").expect("a standard name");
    for frame in &mut reader {
        // constant memory: one frame at a time
        let frame = frame?;
        println!("frame {}: open_jaw {:?}", frame.number, frame.get(jaw));
    }
    Ok(())
}
