//! `fap-gen`: Chinese text (plain or SSML with expression tags) to a FAP stream, by the
//! dominance-blending model of Wu et al. (2006).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory as _, Parser, ValueEnum};
use fap_blend::BlendMode;
use fap_blend::feed::{Feed, FeedError};
use fap_blend::generate::{GenOptions, Generator, STREAM_NAME};
use fap_blend::model::Model;
use fap_blend::ssml::{self, Script, TextOptions};
use fap_blend::text_encoding::{self, TextEncoding};
use fap_blend::timing;
use fap_format::FrameRate;
use fap_format::{FrameSink, StreamFormat};
use fap_tools::convert::{Target, fap_write_options, start_sink};
use fap_tools::exit::Failure;
use fap_tools::frame_pipeline::{self, RunError};
use fap_tools::manual::DocArgs;
use fap_tools::ordered_parallel;
use fap_tools::output::{OutputSink, write_atomic};
use fap_tools::{exit, input, speech};

/// Generate a FAP stream from Chinese text with expression tags.
///
/// The input is plain text or SSML (`<speak>`, `<p>`, `<s>`, `<break>`, `<prosody rate>`,
/// `<phoneme ph>`, `<say-as>`, `<sub>`, `<mark>`) with the paper's expression element:
/// `<expression type="joy" intensity="0.8">…</expression>` or the literal
/// `<expression="joy">…</expression>`. Without --timing, a duration model times the
/// syllables; with --timing, the stream follows the TTS timing exactly.
#[derive(Parser, Debug)]
#[command(name = "fap-gen", version, after_help = exit::HELP)]
#[command(group = clap::ArgGroup::new("espeak_user").args(["audio", "align"]).multiple(true))]
struct Cli {
    /// The text or SSML file; `-` reads standard input. Several files need --out-dir.
    #[arg(value_name = "INPUT")]
    inputs: Vec<PathBuf>,

    /// The text itself, instead of a file.
    #[arg(long, value_name = "TEXT", conflicts_with = "inputs")]
    text: Option<String>,

    /// Write the stream here instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,

    /// Generate a stream for every input into DIR (created if missing), each named
    /// `<input's stem>.<format's extension>`. A bad input is reported and the others still
    /// generated; the exit status is the worst outcome.
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with_all = ["output", "text", "timing", "trace", "audio", "timing_out", "align"]
    )]
    out_dir: Option<PathBuf>,

    /// Frames per second, from 0.001 to 1000.
    #[arg(long, default_value = "25", value_name = "FPS")]
    fps: FrameRate,

    /// Threads computing and formatting frames (default: every core). The output is the
    /// same for any number.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=256))]
    jobs: Option<u16>,

    /// A model file (TOML, the shape of the built-in one: `--print-model`).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,

    /// Print the built-in model and exit.
    #[arg(long)]
    print_model: bool,

    /// How visemes and expressions are combined: `layered` adds the expression to the
    /// speech (its mouth stays visible; b/p/m still close), `paper` is the paper's Eq. 3.
    #[arg(long, value_enum, default_value = "layered")]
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

    /// Syllable timing from a TTS: a Crystal TTVS syllable file, a TSV `start end syllable`,
    /// ElevenLabs' alignment, Azure or edge-tts word events (JSON lines), SRT or WebVTT.
    #[arg(long, value_name = "FILE")]
    timing: Option<PathBuf>,

    /// The timing file's format (default: ElevenLabs, Azure, edge-tts, SRT and WebVTT by
    /// their content; otherwise from the extension, .tsv is TSV, else Crystal).
    #[arg(long, value_enum, value_name = "FORMAT")]
    timing_format: Option<TimingFormat>,

    /// The text is tone-numbered pinyin (`ni3 hao3`).
    #[arg(long)]
    pinyin: bool,

    /// The text's encoding: auto (BOM, else UTF-8, else GB18030), utf-8, utf-16le,
    /// utf-16be, gb18030 (gbk).
    #[arg(long, default_value = "auto", value_name = "ENCODING", value_parser = parse_encoding)]
    encoding: TextEncoding,

    /// Output form: fap, json or csv, or a rig's (arkit-csv, arkit-json, talkinghead-json,
    /// rhubarb-json, vrm-json: docs/rigs.md); with --stream, jsonl (the default there) or
    /// xface-frames.
    #[arg(long, value_enum, value_name = "FORMAT")]
    format: Option<FormatArg>,

    /// With --stream --format jsonl: add each frame's rig weights to its line, for any of
    /// arkit, oculus and vrm (comma-separated): `"arkit":{"weights":{…},"head":[…],…}`,
    /// `"oculus":{"viseme_sil":…}`, `"vrm":{"aa":…}`.
    #[arg(long, value_name = "RIGS", requires = "stream", value_parser = parse_rigs, help_heading = "Streaming")]
    rig: Option<fap_tools::rig_out::RigChoice>,

    /// Read text from standard input as it arrives (a line, or an SSML fragment ended by a
    /// blank line; elements may stay open across lines) and write each frame to standard
    /// output as soon as it is final, flushed: jsonl or xface-frames.
    #[arg(
        long,
        help_heading = "Streaming",
        conflicts_with_all = ["text", "output", "out_dir", "timing", "trace", "audio", "timing_out", "align"]
    )]
    stream: bool,

    /// Pace the frames to the wall clock (frame n at start + n / fps); while no text comes,
    /// rest frames (the mouth at rest, blinks going on, the expression held).
    #[arg(long, requires = "stream", help_heading = "Streaming")]
    realtime: bool,

    /// With --realtime: text that arrives during a rest starts this long after the next
    /// frame to come (its anticipatory coarticulation before that frame is cut; from the
    /// model's lookahead up, nothing is cut).
    #[arg(
        long,
        value_name = "SECONDS",
        default_value_t = fap_blend::live::DEFAULT_LEAD_S,
        requires = "realtime",
        help_heading = "Streaming"
    )]
    lead: f64,

    /// With --stream (jsonl): also write each viseme as it is placed
    /// (`{"event":"viseme","syllable","viseme","t_on","t_off"}`) and each rest
    /// (`{"event":"rest","from","to"}`).
    #[arg(long, requires = "stream", help_heading = "Streaming")]
    stream_trace: bool,

    /// Also write the trace (segments, times, dominance parameters, additions) as JSON.
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,

    /// Also synthesize neutral Mandarin speech for the text with eSpeak NG (voice
    /// cmn-latn-pinyin) into this WAV (16-bit mono); the face is timed by the audio.
    #[arg(
        long,
        value_name = "WAV",
        conflicts_with = "timing",
        help_heading = "Audio"
    )]
    audio: Option<PathBuf>,

    /// Time the face by a recording of the text (WAV of any rate, mono or stereo, 16/24-bit
    /// or float; other formats through ffmpeg): each syllable is found where it sounds, by
    /// aligning the recording to eSpeak NG saying the text. The face is not made if the
    /// alignment's confidence is below --min-confidence.
    #[arg(
        long,
        value_name = "SPEECH",
        conflicts_with_all = ["timing", "audio"],
        help_heading = "Audio"
    )]
    align: Option<PathBuf>,

    /// With --align: the lowest confidence (0 to 1) accepted.
    #[arg(
        long,
        value_name = "C",
        default_value_t = fap_tools::align::DEFAULT_MIN_CONFIDENCE,
        requires = "align",
        help_heading = "Audio"
    )]
    min_confidence: f64,

    /// The eSpeak NG program (default: `espeak-ng` on PATH), for --audio or --align.
    #[arg(
        long,
        value_name = "PATH",
        requires = "espeak_user",
        help_heading = "Audio"
    )]
    espeak: Option<PathBuf>,

    /// Write each syllable's times as TSV `start end syllable` (seconds), as --timing reads.
    #[arg(long, value_name = "FILE", help_heading = "Audio")]
    timing_out: Option<PathBuf>,

    /// No summary on standard error (a batch still ends with one if an input failed).
    #[arg(short, long)]
    quiet: bool,

    #[command(flatten)]
    docs: DocArgs,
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
    /// One JSON object per frame and line (--stream).
    Jsonl,
    /// Headerless Xface mask/values line pairs (--stream).
    XfaceFrames,
    /// Live Link Face's CSV of ARKit weights (docs/rigs.md).
    ArkitCsv,
    /// ARKit weights per frame as JSON.
    ArkitJson,
    /// TalkingHead's viseme and word lists, from the generator's own visemes.
    TalkingheadJson,
    /// Rhubarb Lip Sync's mouth cues, from the generator's own visemes.
    RhubarbJson,
    /// VRM 1.0 expression weights per frame.
    VrmJson,
}

impl FormatArg {
    /// The rig form's target, for the rig formats.
    fn rig_target(self) -> Option<Target> {
        Some(match self {
            FormatArg::ArkitCsv => Target::ArkitCsv,
            FormatArg::ArkitJson => Target::ArkitJson,
            FormatArg::TalkingheadJson => Target::TalkingheadJson,
            FormatArg::RhubarbJson => Target::RhubarbJson,
            FormatArg::VrmJson => Target::VrmJson,
            _ => return None,
        })
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum TimingFormat {
    Crystal,
    Tsv,
    Elevenlabs,
    Azure,
    EdgeTts,
    Srt,
    Vtt,
}

fn parse_rigs(s: &str) -> Result<fap_tools::rig_out::RigChoice, String> {
    fap_tools::rig_out::RigChoice::parse(s)
}

fn parse_encoding(s: &str) -> Result<TextEncoding, String> {
    TextEncoding::from_name(s)
        .ok_or_else(|| format!("`{s}` is not one of auto, utf-8, utf-16le, utf-16be, gb18030, gbk"))
}

/// Longest text or timing input read, bytes.
const MAX_INPUT_BYTES: u64 = 16 << 20;

fn read_utf8(path: &Path, what: &str) -> Result<(String, String), Failure> {
    let (name, mut bytes) = input::read_all(path, MAX_INPUT_BYTES).map_err(Failure::Io)?;
    // A byte-order mark is no text (as in text files): positions count from after it.
    if bytes.starts_with(b"\xef\xbb\xbf") {
        bytes.drain(..3);
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let (line, column) = input::utf8_position(e.as_bytes(), at);
        Failure::invalid(format!(
            "{name}:{line}:{column}: the {what} is not UTF-8 (byte offset {at})"
        ))
    })?;
    Ok((name, text))
}

fn load_model(path: Option<&Path>) -> Result<Model, Failure> {
    let Some(p) = path else {
        return Ok(Model::default_model());
    };
    let (name, text) = read_utf8(p, "model")?;
    Model::parse(&text).map_err(|e| {
        let at = match (e.line, e.column) {
            (Some(l), Some(c)) => format!("{l}:{c}: "),
            _ => String::new(),
        };
        Failure::invalid(format!("{name}:{at}{e}"))
    })
}

/// What the generator is fed, and the name of the file it came from (for messages).
type NamedFeed<'a> = (String, Feed<'a>);

/// Reads --timing (when given) and checks it against the text.
fn prepare<'a>(cli: &Cli, script: Option<&'a (String, Script)>) -> Result<NamedFeed<'a>, Failure> {
    let Some(p) = &cli.timing else {
        let (name, s) = script.ok_or_else(|| Failure::io("no text"))?;
        return Ok((name.clone(), Feed::Text(s)));
    };
    let (name, text) = read_utf8(p, "timing file")?;
    let timed = read_timing(cli.timing_format, p, &text)
        .map_err(|e| Failure::invalid(format!("{name}:{e}")))?;
    let feed = Feed::timed(timed, script.map(|(_, s)| s)).map_err(|e| {
        let tname = script.map_or("", |(t, _)| t.as_str());
        Failure::invalid(format!(
            "{tname} has {} syllables but {name} times {}; they must match",
            e.text, e.timing
        ))
    })?;
    Ok((name, feed))
}

/// Reads a timing file in `format`, or in the format its content (else its extension) tells.
fn read_timing(
    format: Option<TimingFormat>,
    path: &Path,
    text: &str,
) -> Result<Vec<timing::TimedSyllable>, timing::TimingError> {
    use fap_blend::tts_timing::{self, ServiceFormat};
    let service = match format {
        Some(TimingFormat::Crystal) => return timing::parse_crystal(text),
        Some(TimingFormat::Tsv) => return timing::parse_tsv(text),
        Some(TimingFormat::Elevenlabs) => ServiceFormat::ElevenLabs,
        Some(TimingFormat::Azure) => ServiceFormat::Azure,
        Some(TimingFormat::EdgeTts) => ServiceFormat::EdgeTts,
        Some(TimingFormat::Srt) => ServiceFormat::Srt,
        Some(TimingFormat::Vtt) => ServiceFormat::WebVtt,
        None => match tts_timing::detect(text)? {
            Some(f) => f,
            None if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("tsv")) =>
            {
                return timing::parse_tsv(text);
            }
            None => return timing::parse_crystal(text),
        },
    };
    tts_timing::parse(text, service)
}

/// Feeds the generator everything, calling `each` after every push (to write the frames
/// that became final); a refusal names the input and its place. Returns the number of
/// syllables.
fn push_all<'m>(
    g: &mut Generator<'m>,
    (name, feed): &NamedFeed<'_>,
    each: &mut dyn FnMut(&mut Generator<'m>) -> Result<(), Failure>,
) -> Result<usize, Failure> {
    feed.push_all(g, each).map_err(|e| match e {
        FeedError::Stopped(f) => f,
        FeedError::Refused { pos: Some(_), .. } => Failure::invalid(format!("{name}:{e}")),
        FeedError::Refused { pos: None, .. } => Failure::invalid(format!("{name}: {e}")),
    })
}

fn run(cli: &Cli) -> Result<u8, Failure> {
    for p in cli.inputs.iter().chain(&cli.model).chain(&cli.timing) {
        fap_tools::output::protect_input(p);
    }
    if cli.print_model {
        fap_tools::output::stdout_is_open().map_err(|e| {
            Failure::Io(anyhow::Error::from(e).context("cannot write to standard output"))
        })?;
        let mut out = std::io::stdout().lock();
        return out
            .write_all(fap_blend::model::DEFAULT_MODEL.as_bytes())
            .map(|()| exit::OK)
            .map_err(|e| {
                Failure::Io(anyhow::Error::from(e).context("cannot write to standard output"))
            });
    }
    // clap's `requires` lets these through when --text is given (it conflicts with
    // --stream): an option that cannot act says so.
    if !cli.stream {
        for (flag, on) in [
            ("--realtime", cli.realtime),
            ("--stream-trace", cli.stream_trace),
        ] {
            if on {
                return Err(Failure::usage(format!(
                    "{flag} applies to --stream (live generation), which is not given"
                )));
            }
        }
    }
    let model = load_model(cli.model.as_deref())?;
    if cli.stream {
        return run_live(cli, model);
    }
    if matches!(cli.format, Some(FormatArg::Jsonl | FormatArg::XfaceFrames)) {
        return Err(Failure::usage(
            "--format jsonl and xface-frames are live forms: they need --stream",
        ));
    }
    let Some(dir) = &cli.out_dir else {
        let input = match cli.inputs.as_slice() {
            [] => None,
            [one] => Some(one.as_path()),
            _ => {
                return Err(Failure::usage(
                    "several inputs need --out-dir DIR (one stream each, named after its input)",
                ));
            }
        };
        return generate_one(cli, &model, input, cli.output.as_deref()).map(|()| exit::OK);
    };
    if cli.inputs.is_empty() {
        return Err(Failure::usage("--out-dir needs input files"));
    }
    let extension = match cli.format {
        Some(FormatArg::Json) => StreamFormat::Json.extension(),
        Some(FormatArg::Csv) => StreamFormat::Csv.extension(),
        Some(f) => f
            .rig_target()
            .map_or(StreamFormat::Fap.extension(), Target::extension),
        None => StreamFormat::Fap.extension(),
    };
    let jobs = fap_tools::batch::plan(&cli.inputs, dir, |_| extension)?;
    let mut tally = fap_tools::batch::Tally::default();
    for job in &jobs {
        tally.record(
            "fap-gen",
            generate_one(cli, &model, Some(&job.input), Some(&job.output)),
        );
    }
    if !cli.quiet || tally.exit_code() != exit::OK {
        eprintln!("fap-gen: {}", tally.summary("generated"));
    }
    Ok(tally.exit_code())
}

fn gen_options(cli: &Cli) -> GenOptions {
    GenOptions::default()
        .fps(cli.fps.get())
        .mode(match cli.mode {
            ModeArg::Paper => BlendMode::Paper,
            ModeArg::Layered => BlendMode::Layered,
        })
        .seed(cli.seed)
        .blinks(!cli.no_blink)
        .head_motion(cli.head_motion)
}

/// `--stream`: standard input to standard output, live.
fn run_live(cli: &Cli, model: Model) -> Result<u8, Failure> {
    match cli.inputs.as_slice() {
        [] => {}
        [one] if one.as_os_str() == "-" => {}
        _ => {
            return Err(Failure::usage(
                "--stream reads standard input (give no INPUT, or -)",
            ));
        }
    }
    let format = match cli.format {
        None | Some(FormatArg::Jsonl) => fap_format::fap::live::LiveFormat::Jsonl,
        Some(FormatArg::XfaceFrames) => fap_format::fap::live::LiveFormat::XfaceFrames,
        Some(other) => {
            return Err(Failure::usage(format!(
                "--stream writes jsonl or xface-frames, not {}{}",
                other
                    .to_possible_value()
                    .map_or_else(String::new, |v| v.get_name().to_owned()),
                if other.rig_target().is_some() {
                    " (live lines carry rig weights with --rig arkit,oculus,vrm)"
                } else {
                    ""
                }
            )));
        }
    };
    if cli.rig.is_some() && format != fap_format::fap::live::LiveFormat::Jsonl {
        return Err(Failure::usage(
            "--rig needs --format jsonl (xface-frames has no place for rig weights)",
        ));
    }
    if cli.stream_trace && format != fap_format::fap::live::LiveFormat::Jsonl {
        return Err(Failure::usage(
            "--stream-trace needs --format jsonl (xface-frames has no place for events)",
        ));
    }
    if !(cli.lead.is_finite() && (0.0..=10.0).contains(&cli.lead)) {
        return Err(Failure::usage(format!(
            "--lead {} is not a number of seconds from 0 to 10",
            cli.lead
        )));
    }
    let args = fap_tools::live_generation::LiveArgs {
        live: fap_blend::live::LiveOptions::default()
            .generation(gen_options(cli))
            .read(TextOptions::pinyin(cli.pinyin))
            .realtime(cli.realtime)
            .lead_s(cli.lead)
            .events(cli.stream_trace),
        format,
        encoding: cli.encoding,
        quiet: cli.quiet,
        rig: cli.rig.unwrap_or_default(),
    };
    fap_tools::input::stdin_is_open()
        .map_err(|e| Failure::Io(anyhow::Error::from(e).context("cannot read standard input")))?;
    fap_tools::output::stdout_is_open().map_err(|e| {
        Failure::Io(anyhow::Error::from(e).context("cannot write to standard output"))
    })?;
    let input = Box::new(std::io::BufReader::new(std::io::stdin()));
    let mut stdout = std::io::stdout().lock();
    fap_tools::live_generation::run(model, args, input, &mut stdout)
}

/// Generates the stream of `input` (or `--text`, or `--timing` alone) into `output`
/// (standard output for `None`).
fn generate_one(
    cli: &Cli,
    model: &Model,
    input: Option<&Path>,
    output: Option<&Path>,
) -> Result<(), Failure> {
    // The trace is kept only when something is written from it.
    let opts = gen_options(cli).keep_trace(cli.trace.is_some() || cli.timing_out.is_some());
    let rig_target = cli.format.and_then(FormatArg::rig_target);

    let mut files: Vec<(&str, &Path)> = Vec::new();
    if let Some(p) = input {
        files.push(("the input", p));
    }
    if let Some(p) = &cli.timing {
        files.push(("--timing", p));
    }
    if let Some(p) = output {
        files.push(("-o", p));
    }
    for (flag, p) in [
        ("--trace", &cli.trace),
        ("--audio", &cli.audio),
        ("--timing-out", &cli.timing_out),
        ("--align", &cli.align),
    ] {
        if let Some(p) = p {
            files.push((flag, p));
        }
    }
    fap_tools::output::check_distinct(&files).map_err(Failure::usage)?;
    let text = match (&cli.text, input) {
        (Some(t), _) => Some(("--text".to_owned(), t.clone())),
        (None, Some(p)) => {
            let (name, bytes) = input::read_all(p, MAX_INPUT_BYTES).map_err(Failure::Io)?;
            let (t, fallback) = text_encoding::decode_noting(&bytes, cli.encoding)
                .map_err(|e| Failure::invalid(format!("{name}:{e}")))?;
            if let Some(f) = fallback {
                eprintln!(
                    "fap-gen: {name}:{}:{}: warning: the text is not UTF-8 from here on (byte {}), so all of it was read as GB18030; give --encoding utf-8 or gb18030 to choose",
                    f.line, f.column, f.offset
                );
            }
            Some((name, t))
        }
        (None, None) => None,
    };
    if text.is_none() && cli.timing.is_none() {
        return Err(Failure::usage(
            "give a text file (or - for standard input), --text, or --timing",
        ));
    }
    let script = match text {
        Some((name, t)) => {
            let s = ssml::parse(&t, TextOptions::pinyin(cli.pinyin))
                .map_err(|e| Failure::invalid(format!("{name}:{e}")))?;
            // Warnings are shown with -q too: it hides the summary only.
            for w in &s.warnings {
                eprintln!("fap-gen: {name}:{}: warning: {}", w.pos, w.message);
            }
            Some((name, s))
        }
        None => None,
    };

    // The speech's syllables feed the generator; its track is written once the length is
    // known.
    let (speech, track) = match (&cli.audio, &script) {
        (Some(_), Some((name, s))) => {
            let sp = synthesize(cli, name, s)?;
            let track = (sp.track, sp.engine_s);
            (Some((name.as_str(), sp.items)), Some(track))
        }
        (Some(_), None) => return Err(Failure::usage("--audio needs a text")),
        (None, _) => (None, None),
    };
    let aligned = match (&cli.align, &script) {
        (Some(p), Some((name, s))) => Some((name.as_str(), align_speech(cli, name, s, p)?)),
        (Some(_), None) => return Err(Failure::io("--align needs a text")),
        (None, _) => None,
    };
    let feed = match (&speech, &aligned) {
        (Some((name, items)), _) => (name.to_string(), Feed::Sounded(items)),
        (None, Some((name, a))) => (
            name.to_string(),
            Feed::Recorded {
                items: &a.items,
                recording_s: a.recording_s,
            },
        ),
        (None, None) => prepare(cli, script.as_ref())?,
    };
    // Two passes, so that a stream of any length takes constant memory: one that only times
    // the input gives the frame count the header needs, then the frames are written as they
    // become final.
    let keeps_cues = matches!(
        rig_target,
        Some(Target::TalkingheadJson | Target::RhubarbJson)
    );
    let mut timer =
        Generator::timing_only(model, opts.keep_visemes(keeps_cues)).map_err(Failure::io)?;
    let syllables = push_all(&mut timer, &feed, &mut |_| Ok(()))?;
    timer.end_input();
    let frames = timer.frame_count().unwrap_or(0);
    let mut audio = None;
    if let (Some(path), Some((mut track, engine_s))) = (&cli.audio, track) {
        // As long as the video of the stream: `frames` frames of 1/fps each.
        track.set_length(f64::from(frames) / cli.fps.get());
        track.normalise();
        let wav = track
            .to_wav()
            .map_err(|e| Failure::io(format!("cannot encode the audio: {e}")))?;
        let mut out = OutputSink::create(Some(path)).map_err(Failure::Io)?;
        out.write_all(&wav)
            .map_err(|e| Failure::io(format!("cannot write {}: {e}", path.display())))?;
        audio = Some((out, engine_s, track.seconds()));
    }
    let header = fap_format::fap::Header::new(STREAM_NAME, cli.fps.get(), u64::from(frames));
    let target = match cli.format {
        Some(FormatArg::Json) => Target::Json,
        Some(FormatArg::Csv) => Target::Csv,
        Some(f) => f.rig_target().unwrap_or(Target::Xface),
        None => Target::Xface,
    };
    let mut out = OutputSink::create(output).map_err(Failure::Io)?;
    let mut sink = start_sink(target, &mut out, &header, fap_write_options(target))
        .map_err(|e| Failure::Io(e.context("cannot write the stream")))?;
    if let FrameSink::Rig(rig) = &mut sink {
        if keeps_cues {
            rig.set_track(Box::new(fap_blend::cues::SyllableTrack {
                placed: timer.placed_syllables().to_vec(),
            }));
        }
        if let Some(audio) = &cli.audio {
            rig.set_sound_file(&audio.to_string_lossy());
        }
        if let Some(m) = cli.model.as_ref().map(|_| model) {
            let reader = fap_blend::emotion::ExpressionReader::new(m)
                .map_err(|e| Failure::invalid(format!("--model: {e}")))?;
            rig.set_expressions(Box::new(reader));
        }
    }
    // Frames are planned in order on this thread, computed and formatted on `--jobs`
    // threads, and written in order by another: memory stays bounded, and the bytes are
    // the same for any number of threads.
    let planned = frame_pipeline::run(sink, ordered_parallel::threads(cli.jobs), |planner| {
        let mut g = Generator::new(model, opts).map_err(Failure::io)?;
        push_all(&mut g, &feed, &mut |g| plan_final(g, planner))?;
        g.end_input();
        plan_final(&mut g, planner)?;
        Ok(g)
    });
    let g = match planned {
        Ok((g, _)) => g,
        Err(RunError::Plan(f)) => return Err(f),
        Err(RunError::Write(e)) => return Err(Failure::Io(e.context("cannot write the stream"))),
    };
    debug_assert_eq!(g.frame_count(), Some(frames), "both passes time alike");
    let duration_s = g.duration_s().unwrap_or(0.0);
    let trace = g.into_trace();
    if let Some(p) = &cli.trace {
        let json = serde_json::to_vec_pretty(&trace)
            .map_err(|e| Failure::io(format!("cannot write the trace: {e}")))?;
        write_atomic(p, &json).map_err(Failure::Io)?;
    }
    if let Some(p) = &cli.timing_out {
        let tsv = timing::write_tsv(
            trace
                .syllables
                .iter()
                .map(|s| (s.start, s.end, s.syllable.as_str())),
        );
        write_atomic(p, tsv.as_bytes()).map_err(Failure::Io)?;
    }
    let audio_note = match audio {
        Some((wav, engine_s, seconds)) => {
            wav.commit().map_err(Failure::Io)?;
            format!(
                "; {seconds:.2} s of audio in {} (eSpeak NG {engine_s:.2} s)",
                cli.audio
                    .as_deref()
                    .map_or(String::new(), |p| p.display().to_string())
            )
        }
        None => match &aligned {
            Some((_, a)) => format!(
                "; aligned to {} (confidence {:.2}; eSpeak NG {:.2} s)",
                cli.align
                    .as_deref()
                    .map_or(String::new(), |p| p.display().to_string()),
                a.confidence.overall,
                a.engine_s
            ),
            None => String::new(),
        },
    };
    out.commit().map_err(Failure::Io)?;
    if !cli.quiet {
        eprintln!(
            "fap-gen: {syllables} syllables, {duration_s:.2} s, {frames} frames at {} fps{}{audio_note}",
            cli.fps,
            output.map_or(String::new(), |p| format!(" -> {}", p.display()))
        );
    }
    Ok(())
}

/// Plans every frame that is final into the planner's batches.
fn plan_final<'m>(
    g: &mut Generator<'m>,
    planner: &mut frame_pipeline::Planner<'_>,
) -> Result<(), Failure> {
    loop {
        let room = frame_pipeline::BATCH_FRAMES - planner.batch().len();
        let planned = g.plan_frames(planner.batch(), room);
        planner
            .send_if_full()
            .map_err(|stopped| Failure::Io(stopped.into()))?;
        if planned < room {
            return Ok(());
        }
    }
}

/// Says the script with eSpeak NG.
fn synthesize(cli: &Cli, name: &str, script: &Script) -> Result<speech::Speech, Failure> {
    let engine = speech::Espeak::find(cli.espeak.as_deref()).map_err(Failure::io)?;
    let dir = tempfile::Builder::new()
        .prefix("fap-gen-audio-")
        .tempdir()
        .map_err(|e| Failure::io(speech::EspeakError::Temp(e)))?;
    fap_tools::signals::register(dir.path());
    let jobs = std::thread::available_parallelism().map_or(2, |n| n.get().clamp(1, 8));
    let said = speech::speak(script, &engine, dir.path(), jobs);
    fap_tools::signals::unregister(dir.path());
    let speech = said.map_err(Failure::io)?;
    for (pos, w) in &speech.warnings {
        eprintln!("fap-gen: {name}:{pos}: warning: {w}");
    }
    Ok(speech)
}

/// Aligns the recording at `path` to the script.
fn align_speech(
    cli: &Cli,
    name: &str,
    script: &Script,
    path: &Path,
) -> Result<fap_tools::align::Alignment, Failure> {
    use fap_tools::align::AlignError;
    if !(0.0..=1.0).contains(&cli.min_confidence) {
        return Err(Failure::io(format!(
            "--min-confidence {} is not a number from 0 to 1",
            cli.min_confidence
        )));
    }
    let engine = speech::Espeak::find(cli.espeak.as_deref()).map_err(Failure::io)?;
    let dir = tempfile::Builder::new()
        .prefix("fap-gen-align-")
        .tempdir()
        .map_err(|e| Failure::io(speech::EspeakError::Temp(e)))?;
    fap_tools::signals::register(dir.path());
    let jobs = std::thread::available_parallelism().map_or(2, |n| n.get().clamp(1, 8));
    let aligned =
        fap_tools::align::align(script, path, &engine, dir.path(), jobs, cli.min_confidence);
    fap_tools::signals::unregister(dir.path());
    let a = aligned.map_err(|e| match e {
        AlignError::Io { .. } | AlignError::NeedsFfmpeg { .. } | AlignError::Espeak(_) => {
            Failure::io(e)
        }
        AlignError::NoSyllables => Failure::invalid(format!("{name}: {e}")),
        _ => Failure::invalid(e),
    })?;
    if !cli.quiet {
        for (pos, w) in &a.warnings {
            eprintln!("fap-gen: {name}:{pos}: warning: {w}");
        }
    }
    Ok(a)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    exit::run_main("fap-gen", || {
        if cli.docs.handle(Cli::command)? {
            return Ok(exit::OK);
        }
        run(&cli)
    })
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
