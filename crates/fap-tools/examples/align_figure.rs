//! Draws docs/audio.md's alignment figure: a recording's waveform, its true syllable onsets
//! (a Crystal TTVS syllable file, or a TSV `start end syllable`) and those `fap-gen --align`
//! found (its `--timing-out` TSV), over the FAP 3 curve of the stream it made.
//!
//! ```sh
//! cargo run --release -p fap-tools --example align_figure -- \
//!   SPEECH.wav TRUTH.txt FOUND.tsv STREAM.fap OUT.png [TITLE]
//! ```

use std::io::BufReader;

use anyhow::Context as _;
use fap_blend::timing;
use fap_format::FapId;
use fap_tools::plot_alignment::{AlignmentFigure, alignment_figure};

fn onsets(path: &str) -> anyhow::Result<Vec<(f64, String)>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {path}"))?;
    let timed = if path.ends_with(".tsv") {
        timing::parse_tsv(&text)
    } else {
        timing::parse_crystal(&text)
    }
    .map_err(|e| anyhow::anyhow!("{path}:{e}"))?;
    Ok(timed
        .into_iter()
        .map(|s| (s.start_s, s.syllable.to_string()))
        .collect())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [wav, truth, found, fap, out, rest @ ..] = args.as_slice() else {
        anyhow::bail!("usage: align_figure SPEECH.wav TRUTH FOUND.tsv STREAM.fap OUT.png [TITLE]");
    };
    let mut reader = hound::WavReader::open(wav).with_context(|| format!("cannot read {wav}"))?;
    let spec = reader.spec();
    let channels = usize::from(spec.channels.max(1));
    let raw: Vec<f32> = match spec.sample_format {
        hound::SampleFormat::Float => reader.samples::<f32>().collect::<Result<_, _>>()?,
        hound::SampleFormat::Int => {
            let scale = 1.0 / (1u64 << (spec.bits_per_sample.clamp(1, 32) - 1)) as f32;
            reader
                .samples::<i32>()
                .map(|s| s.map(|v| v as f32 * scale))
                .collect::<Result<_, _>>()?
        }
    };
    let samples: Vec<f32> = raw
        .chunks(channels)
        .map(|c| c.iter().sum::<f32>() / c.len() as f32)
        .collect();
    let stream = fap_format::fap::read(BufReader::new(
        std::fs::File::open(fap).with_context(|| format!("cannot read {fap}"))?,
    ))
    .map_err(|e| anyhow::anyhow!("{fap}: {e}"))?;
    let fps = stream.header.fps;
    let fap3: Vec<(f64, f64)> = stream
        .frames
        .iter()
        .map(|f| {
            (
                f64::from(f.number) / fps,
                f.get(FapId::OPEN_JAW).map_or(0.0, f64::from),
            )
        })
        .collect();
    let truth = onsets(truth)?;
    let found = onsets(found)?;
    let title = rest.first().map_or("alignment", String::as_str);
    let fig = AlignmentFigure {
        samples: &samples,
        sample_rate: spec.sample_rate,
        truth: &truth,
        found: &found,
        fap3: &fap3,
        title,
    };
    let pm = alignment_figure(&fig, 1000, 560)?;
    std::fs::write(out, fap_tools::encode::png(&pm)?)
        .with_context(|| format!("cannot write {out}"))?;
    Ok(())
}
