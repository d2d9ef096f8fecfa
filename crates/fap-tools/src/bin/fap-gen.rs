//! `fap-gen`: Chinese text (plain or SSML with expression tags) to a FAP stream, by the
//! dominance-blending model of Wu et al. (2006).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, ValueEnum};
use fap_blend::generate::{GenOptions, Generator, Mode, Output as GenOutput};
use fap_blend::model::Model;
use fap_blend::ssml::{self, ReadOptions, Style, Unit};
use fap_blend::text_encoding::{self, TextEncoding};
use fap_blend::timing;
use fap_tools::output::{Output, write_atomic};
use fap_tools::{exit, input};

/// Generate a FAP stream from Chinese text with expression tags.
///
/// The input is plain text or SSML (`<speak>`, `<p>`, `<s>`, `<break>`, `<prosody rate>`,
/// `<phoneme ph>`, `<say-as>`, `<sub>`, `<mark>`) with the paper's expression element:
/// `<expression type="joy" intensity="0.8">…</expression>` or the literal
/// `<expression="joy">…</expression>`. Without --timing, a duration model times the
/// syllables; with --timing, the stream follows the TTS timing exactly.
#[derive(Parser, Debug)]
#[command(version, after_help = exit::HELP)]
struct Cli {
    /// The text or SSML file; `-` reads standard input.
    #[arg(value_name = "INPUT")]
    input: Option<PathBuf>,

    /// The text itself, instead of a file.
    #[arg(long, value_name = "TEXT", conflicts_with = "input")]
    text: Option<String>,

    /// Write the stream here instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,

    /// Frames per second.
    #[arg(long, default_value_t = 25.0, value_name = "FPS")]
    fps: f64,

    /// A model file (TOML, the shape of the built-in one: `--print-model`).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,

    /// Print the built-in model and exit.
    #[arg(long)]
    print_model: bool,

    /// How visemes and expressions are combined.
    #[arg(long, value_enum, default_value = "paper")]
    mode: ModeArg,

    /// Seed of blinks and head motion (same seed, same output).
    #[arg(long, default_value_t = 1)]
    seed: u64,

    /// No random blinks.
    #[arg(long)]
    no_blink: bool,

    /// Add subtle head motion (FAP 48-50).
    #[arg(long)]
    head_motion: bool,

    /// Syllable timing from a TTS: a Crystal TTVS syllable file or a TSV `start end syllable`.
    #[arg(long, value_name = "FILE")]
    timing: Option<PathBuf>,

    /// The timing file's format (default: from the extension, .tsv is TSV, else Crystal).
    #[arg(long, value_enum, value_name = "FORMAT")]
    timing_format: Option<TimingFormat>,

    /// The text is tone-numbered pinyin (`ni3 hao3`).
    #[arg(long)]
    pinyin: bool,

    /// The text's encoding: auto (BOM, else UTF-8, else GB18030), utf-8, utf-16le,
    /// utf-16be, gb18030 (gbk).
    #[arg(long, default_value = "auto", value_name = "ENCODING", value_parser = parse_encoding)]
    encoding: TextEncoding,

    /// Output form.
    #[arg(long, value_enum, default_value = "fap")]
    format: FormatArg,

    /// Also write the trace (segments, times, dominance parameters, additions) as JSON.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,

    /// No summary on standard error.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ModeArg {
    Paper,
    Layered,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    Fap,
    Json,
    Csv,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum TimingFormat {
    Crystal,
    Tsv,
}

fn parse_encoding(s: &str) -> Result<TextEncoding, String> {
    TextEncoding::from_name(s)
        .ok_or_else(|| format!("`{s}` is not one of auto, utf-8, utf-16le, utf-16be, gb18030, gbk"))
}

enum Failure {
    Invalid(anyhow::Error),
    Io(anyhow::Error),
}

fn io(e: anyhow::Error) -> Failure {
    Failure::Io(e)
}

/// Longest text or timing input read, bytes.
const MAX_INPUT_BYTES: u64 = 16 << 20;

fn read(path: &Path) -> Result<(String, Vec<u8>), Failure> {
    let mut opened = input::open(path)
        .map_err(|e| io(anyhow::anyhow!("{}: cannot read: {e}", path.display())))?;
    let bytes = input::read_limited(&mut opened, MAX_INPUT_BYTES)
        .map_err(|e| io(anyhow::anyhow!("{}: cannot read: {e}", opened.name)))?;
    Ok((opened.name, bytes))
}

fn run(cli: &Cli) -> Result<(), Failure> {
    if cli.print_model {
        let mut out = std::io::stdout().lock();
        return out
            .write_all(fap_blend::model::DEFAULT_MODEL.as_bytes())
            .map_err(|e| io(anyhow::anyhow!("cannot write to standard output: {e}")));
    }
    if !(cli.fps.is_finite() && (1.0..=1000.0).contains(&cli.fps)) {
        return Err(io(anyhow::anyhow!(
            "--fps {} is not a number from 1 to 1000",
            cli.fps
        )));
    }
    let model = match &cli.model {
        None => Model::default_model(),
        Some(p) => {
            let (name, bytes) = read(p)?;
            let text = String::from_utf8(bytes)
                .map_err(|_| Failure::Invalid(anyhow::anyhow!("{name}: the model is not UTF-8")))?;
            Model::parse(&text).map_err(|e| {
                let at = match (e.line, e.column) {
                    (Some(l), Some(c)) => format!("{l}:{c}: "),
                    _ => String::new(),
                };
                Failure::Invalid(anyhow::anyhow!("{name}:{at}{e}"))
            })?
        }
    };
    let opts = GenOptions::default()
        .fps(cli.fps)
        .mode(match cli.mode {
            ModeArg::Paper => Mode::Paper,
            ModeArg::Layered => Mode::Layered,
        })
        .seed(cli.seed)
        .blinks(!cli.no_blink)
        .head_motion(cli.head_motion);

    // The text, if any.
    let text = match (&cli.text, &cli.input) {
        (Some(t), _) => Some(("--text".to_owned(), t.clone())),
        (None, Some(p)) => {
            let (name, bytes) = read(p)?;
            let t = text_encoding::decode(&bytes, cli.encoding)
                .map_err(|e| Failure::Invalid(anyhow::anyhow!("{name}: {e}")))?;
            Some((name, t))
        }
        (None, None) => None,
    };
    if text.is_none() && cli.timing.is_none() {
        return Err(io(anyhow::anyhow!(
            "give a text file (or - for standard input), --text, or --timing"
        )));
    }
    let script = match &text {
        Some((name, t)) => {
            let s = ssml::parse(t, ReadOptions::pinyin(cli.pinyin))
                .map_err(|e| Failure::Invalid(anyhow::anyhow!("{name}:{e}")))?;
            if !cli.quiet {
                for w in &s.warnings {
                    eprintln!("fap-gen: {name}:{}: warning: {}", w.pos, w.message);
                }
            }
            Some((name.clone(), s))
        }
        None => None,
    };

    let mut g = Generator::new(&model, opts).map_err(|e| io(anyhow::anyhow!("{e}")))?;
    let mut frames = Vec::new();
    let syllable_count = match &cli.timing {
        Some(p) => {
            let (name, bytes) = read(p)?;
            let t = String::from_utf8(bytes).map_err(|_| {
                Failure::Invalid(anyhow::anyhow!("{name}: the timing file is not UTF-8"))
            })?;
            let tsv = match cli.timing_format {
                Some(TimingFormat::Tsv) => true,
                Some(TimingFormat::Crystal) => false,
                None => p.extension().is_some_and(|e| e.eq_ignore_ascii_case("tsv")),
            };
            let timed = if tsv {
                timing::parse_tsv(&t)
            } else {
                timing::parse_crystal(&t)
            }
            .map_err(|e| Failure::Invalid(anyhow::anyhow!("{name}:{e}")))?;
            // Styles come from the text, syllable by syllable, when there is one.
            let styles: Vec<Style> = match &script {
                Some((tname, s)) => {
                    let st: Vec<Style> = s
                        .units
                        .iter()
                        .filter_map(|u| match u {
                            Unit::Syllable { style, .. } => Some(*style),
                            _ => None,
                        })
                        .collect();
                    if st.len() != timed.len() {
                        return Err(Failure::Invalid(anyhow::anyhow!(
                            "{tname} has {} syllables but {name} times {}; they must match",
                            st.len(),
                            timed.len()
                        )));
                    }
                    st
                }
                None => vec![Style::default(); timed.len()],
            };
            for (s, style) in timed.iter().zip(styles) {
                g.push_timed(&s.syllable, s.start_s, s.end_s, style)
                    .map_err(|e| Failure::Invalid(anyhow::anyhow!("{name}:{}:1: {e}", s.line)))?;
            }
            timed.len()
        }
        None => {
            let (name, s) = script
                .as_ref()
                .ok_or_else(|| io(anyhow::anyhow!("no text")))?;
            for u in &s.units {
                g.push(u)
                    .map_err(|e| Failure::Invalid(anyhow::anyhow!("{name}:{}: {e}", u.pos())))?;
            }
            s.syllables().count()
        }
    };
    let trace = g.finish(&mut frames);
    let out = GenOutput {
        stream: {
            let mut header = fap_format::fap::Header::new("fap-gen", cli.fps, frames.len() as u64);
            header.comments.clear();
            fap_format::fap::Stream {
                header,
                frames,
                trailing_comments: Vec::new(),
            }
        },
        trace,
    };
    let mut sink = Output::create(cli.output.as_deref()).map_err(io)?;
    let written = match cli.format {
        FormatArg::Fap => fap_format::fap::write(
            &mut sink,
            &out.stream,
            &fap_format::fap::WriteOptions::new(),
        )
        .map(|_| ())
        .map_err(anyhow::Error::from),
        FormatArg::Json => fap_format::fap::json::to_writer(&mut sink, &out.stream)
            .map(|_| ())
            .map_err(anyhow::Error::from),
        FormatArg::Csv => (|| -> anyhow::Result<()> {
            let mut w = fap_format::fap::csv::CsvWriter::new(&mut sink, cli.fps)?;
            for f in &out.stream.frames {
                w.write_frame(f)?;
            }
            w.finish()?;
            Ok(())
        })(),
    };
    written.map_err(|e| io(e.context("cannot write the stream")))?;
    if let Some(p) = &cli.trace {
        let json = serde_json::to_vec_pretty(&out.trace)
            .map_err(|e| io(anyhow::anyhow!("cannot write the trace: {e}")))?;
        write_atomic(p, &json).map_err(io)?;
    }
    sink.commit().map_err(io)?;
    if !cli.quiet {
        eprintln!(
            "fap-gen: {} syllables, {:.2} s, {} frames at {} fps{}",
            syllable_count,
            out.trace.duration_s,
            out.stream.frames.len(),
            cli.fps,
            cli.output
                .as_ref()
                .map_or(String::new(), |p| format!(" -> {}", p.display()))
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    fap_tools::signals::install();
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => exit::code(exit::OK),
        Err(Failure::Io(e)) | Err(Failure::Invalid(e)) if exit::is_broken_pipe(&e) => {
            exit::code(exit::OK)
        }
        Err(Failure::Invalid(e)) => {
            eprintln!("fap-gen: {e:#}");
            exit::code(exit::INVALID)
        }
        Err(Failure::Io(e)) => {
            eprintln!("fap-gen: {e:#}");
            exit::code(exit::USAGE_OR_IO)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn arguments_are_consistent() {
        Cli::command().debug_assert();
    }
}
