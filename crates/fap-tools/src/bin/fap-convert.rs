//! `fap-convert`: rewrites a FAP stream in another dialect or format, optionally resampled,
//! cut to a frame range, or with missing symmetric FAPs filled in.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory as _, Parser, ValueEnum as _};
use fap_format::fap::Dialect;
use fap_format::fap::Frame;
use fap_tools::cli::{DialectArg, parse_frame_range};
use fap_tools::convert::{FillArg, Plan, Report, Target, ValuesArg, read_input_at};
use fap_tools::exit::Failure;
use fap_tools::manual::DocArgs;
use fap_tools::output::OutputSink;
use fap_tools::{batch, convert, exit, input};

/// Convert a FAP stream (.fap in any supported dialect, or this toolchain's JSON) to
/// another form, or rewrite an .fdp face definition.
///
/// An .fdp input is written back unchanged (byte for byte) or, with --canonical, in the
/// layout of Xface 1.0's XFaceEd.
///
/// .fap outputs other than xface-exact are normalised so that every reader loads them the
/// same way: frames sorted and renumbered from 0, gaps filled with empty (neutral) frames.
/// With -o the output is written to a temporary file and renamed into place only when the
/// conversion succeeded.
#[derive(Parser, Debug)]
#[command(name = "fap-convert", version, after_help = exit::HELP)]
struct Cli {
    /// The input: .fap, .json, .fba, .fdp, a Live Link Face CSV or arkit-json (ARKit
    /// weights, read into FAPs); `-` reads standard input. Several inputs need --out-dir.
    #[arg(value_name = "INPUT", required = true)]
    inputs: Vec<PathBuf>,

    /// Write here instead of standard output.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,

    /// Convert every input into DIR (created if missing), each to `<input's stem>.<form's
    /// extension>`: .fap, .json, .csv, or .fdp for .fdp inputs. A bad input is reported and
    /// the others still converted; the exit status is the worst outcome.
    #[arg(long, value_name = "DIR", conflicts_with = "output")]
    out_dir: Option<PathBuf>,

    /// The stream name written in the output's header. By default the input's, with white
    /// space replaced by `_` (and a warning) for forms other than Greta, whose readers split
    /// the header at white space.
    #[arg(long, value_name = "NAME", value_parser = parse_name, help_heading = "Output")]
    name: Option<String>,

    /// Output form (default: from the -o extension: .json, .csv, .fba, otherwise xface).
    #[arg(long, value_enum, value_name = "FORM", help_heading = "Output")]
    to: Option<Target>,

    /// How .fap values are written.
    #[arg(
        long,
        value_enum,
        default_value = "auto",
        value_name = "HOW",
        help_heading = "Output"
    )]
    values: ValuesArg,

    /// Leave FAP 1 (viseme) and FAP 2 (expression) out of the output.
    #[arg(long, help_heading = "Output")]
    drop_high_level: bool,

    /// Keep `#` comment lines in .fap output (Xface 1.0 rejects them after the header).
    #[arg(long, help_heading = "Output")]
    comments: bool,

    /// The input's .fap dialect.
    #[arg(
        long,
        value_enum,
        default_value = "auto",
        value_name = "DIALECT",
        help_heading = "Input"
    )]
    dialect: DialectArg,

    /// Keep only input frames A..B (both included; A.. and ..B are open).
    #[arg(long, value_parser = parse_frame_range, value_name = "A..B", help_heading = "Editing")]
    frames: Option<std::ops::RangeInclusive<u32>>,

    /// Resample to this frame rate, 0.001 to 1000 (linear; FAP 1/2: nearest frame).
    #[arg(long, value_name = "FPS", help_heading = "Editing")]
    fps: Option<fap_format::FrameRate>,

    /// Re-express the values for another face: with --scale-to, each value is scaled by
    /// the ratio of the two faces' FAPU so the motion keeps its size in model units.
    #[arg(
        long,
        value_name = "FDP",
        requires = "scale_to",
        help_heading = "Editing"
    )]
    scale_from: Option<PathBuf>,

    /// The face to re-express the values for (see --scale-from).
    #[arg(
        long,
        value_name = "FDP",
        requires = "scale_from",
        help_heading = "Editing"
    )]
    scale_to: Option<PathBuf>,

    /// For .fba output: fap_quant, 1 to 31 (each FAP's step is its QP times this).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=31), help_heading = "Output")]
    quant: Option<u8>,

    /// For .fba output: an intra plane at least every N frames (default: only where needed).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..), help_heading = "Output")]
    intra_every: Option<u32>,

    /// For .fba output: code every FAP, also those a decoder copies from an identical
    /// left/right or inner/outer counterpart (by default they are left out, mask type 2).
    #[arg(long, help_heading = "Output")]
    no_interpolation: bool,

    /// For .fdp input: write the canonical (XFaceEd) layout instead of the input's own.
    #[arg(long, help_heading = "Output")]
    canonical: bool,

    /// Fill in missing left/right and inner/outer FAPs from their counterparts.
    #[arg(long, value_enum, num_args = 0..=1, default_missing_value = "standard", value_name = "RULES", help_heading = "Editing")]
    fill: Option<FillArg>,

    #[command(flatten)]
    docs: DocArgs,
}

fn parse_name(text: &str) -> Result<String, String> {
    if text.is_empty() || text.trim() != text {
        return Err("a stream name must not be empty or start or end with white space".into());
    }
    if text.chars().any(char::is_control) {
        return Err("a stream name must not contain control characters or line breaks".into());
    }
    if text.len() > fap_format::fap::Limits::default().max_name_len {
        return Err(format!(
            "a stream name is at most {} bytes (Xface's header buffer)",
            fap_format::fap::Limits::default().max_name_len
        ));
    }
    Ok(text.to_owned())
}

/// The largest input read into memory.
const MAX_INPUT_BYTES: u64 = 1 << 30;

/// The stream-only flags given on the command line, by name.
fn stream_flags(cli: &Cli) -> Vec<&'static str> {
    let given = [
        ("--to", cli.to.is_some()),
        ("--values", cli.values != ValuesArg::Auto),
        ("--drop-high-level", cli.drop_high_level),
        ("--comments", cli.comments),
        ("--dialect", cli.dialect != DialectArg::Auto),
        ("--frames", cli.frames.is_some()),
        ("--fps", cli.fps.is_some()),
        ("--scale-from", cli.scale_from.is_some()),
        ("--fill", cli.fill.is_some()),
        ("--quant", cli.quant.is_some()),
        ("--intra-every", cli.intra_every.is_some()),
        ("--no-interpolation", cli.no_interpolation),
    ];
    given
        .iter()
        .filter(|(_, on)| *on)
        .map(|(name, _)| *name)
        .collect()
}

fn run(cli: &Cli) -> Result<u8, Failure> {
    for p in cli
        .inputs
        .iter()
        .chain(&cli.scale_from)
        .chain(&cli.scale_to)
    {
        fap_tools::output::protect_input(p);
    }
    let target = cli
        .to
        .or_else(|| cli.output.as_deref().and_then(Target::from_extension))
        .unwrap_or(Target::Xface);
    if let Some(name) = &cli.name
        && name.contains(char::is_whitespace)
        && target.dialect().is_some_and(|d| d != Dialect::Greta)
    {
        return Err(Failure::usage(format!(
            "--name `{name}` contains white space, which only the Greta form allows in a header"
        )));
    }
    let fba_flags = [
        ("--quant", cli.quant.is_some()),
        ("--intra-every", cli.intra_every.is_some()),
        ("--no-interpolation", cli.no_interpolation),
    ];
    let text_flags = [
        ("--values", cli.values != ValuesArg::Auto),
        ("--comments", cli.comments),
        ("--name", cli.name.is_some()),
    ];
    if target.format().is_rig() {
        let fap_only = [
            ("--values", cli.values != ValuesArg::Auto),
            ("--comments", cli.comments),
            ("--name", cli.name.is_some()),
            ("--drop-high-level", cli.drop_high_level),
            ("--fill", cli.fill.is_some()),
        ];
        if let Some((flag, _)) = fap_only.iter().chain(&fba_flags).find(|(_, on)| *on) {
            return Err(Failure::usage(format!(
                "{flag} does not apply to the rig form {} (see docs/rigs.md)",
                target
                    .to_possible_value()
                    .map_or_else(String::new, |v| v.get_name().to_owned())
            )));
        }
    }
    let misplaced = if target == Target::Fba {
        text_flags.iter().find(|(_, on)| *on)
    } else {
        fba_flags.iter().find(|(_, on)| *on)
    };
    if let Some((flag, _)) = misplaced {
        return Err(Failure::usage(if target == Target::Fba {
            format!("{flag} applies to text output, not to .fba")
        } else {
            format!("{flag} applies to .fba output (--to fba or -o X.fba)")
        }));
    }
    let Some(dir) = &cli.out_dir else {
        let [input] = cli.inputs.as_slice() else {
            return Err(Failure::usage(
                "several inputs need --out-dir DIR (one output each, named after its input)",
            ));
        };
        return convert_one(cli, target, input, cli.output.as_deref()).map(|()| exit::OK);
    };
    let extension = |input: &Path| {
        if input
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("fdp"))
        {
            "fdp"
        } else {
            target.extension()
        }
    };
    let jobs = batch::plan(&cli.inputs, dir, extension)?;
    let mut tally = batch::Tally::default();
    for job in &jobs {
        tally.record(
            "fap-convert",
            convert_one(cli, target, &job.input, Some(&job.output)),
        );
    }
    eprintln!("fap-convert: {}", tally.summary("converted"));
    Ok(tally.exit_code())
}

/// Converts `input` to `output` (standard output for `None`).
fn convert_one(
    cli: &Cli,
    target: Target,
    input: &Path,
    output: Option<&Path>,
) -> Result<(), Failure> {
    let plan = Plan {
        dialect: cli.dialect.dialect(),
        target,
        frames: cli.frames.clone(),
        fps: cli.fps,
        fill: cli.fill,
        values: cli.values,
        drop_high_level: cli.drop_high_level,
        comments: cli.comments,
        retarget: None,
        name: cli.name.clone(),
        fba: fap_format::fba::EncodeOptions::default()
            .fap_quant(cli.quant.unwrap_or(1))
            .intra_every(cli.intra_every.unwrap_or(0))
            .interpolate(!cli.no_interpolation),
    };
    let retarget = match (&cli.scale_from, &cli.scale_to) {
        (Some(a), Some(b)) if !cli.canonical => Some((face_fapu(a)?, face_fapu(b)?)),
        _ => None,
    };
    let plan = Plan { retarget, ..plan };
    if plan.is_per_frame()
        && !cli.canonical
        && let Some(form) = fap_tools::frames::frame_by_frame_form(input)
        && let Some((report, in_fps)) = convert_frame_by_frame(&plan, input, form, output)?
    {
        return notes(&input.display().to_string(), &report, Some(in_fps));
    }
    let (name, bytes) = input::read_all(input, MAX_INPUT_BYTES).map_err(Failure::Io)?;
    if fap_format::fdp::looks_like_fdp(&bytes) {
        if let [first, ..] = stream_flags(cli).as_slice() {
            return Err(Failure::Usage(anyhow::anyhow!(
                "{first} applies to FAP streams, but {} is a face definition (.fdp)",
                name
            )));
        }
        if cli.name.is_some() {
            return Err(Failure::usage(format!(
                "--name applies to FAP streams, but {name} is a face definition (.fdp)"
            )));
        }
        return run_fdp(cli, &name, &bytes, output);
    }
    if cli.canonical {
        return Err(Failure::Usage(anyhow::anyhow!(
            "--canonical applies to face definitions (.fdp), but {} is a FAP stream",
            name
        )));
    }
    let mut stream =
        if convert::input_format(input, &bytes).is_some_and(fap_format::StreamFormat::is_rig) {
            let (stream, notes) =
                fap_tools::rig_in::read_stream(&bytes).map_err(|e| read_failure(&name, e))?;
            for n in notes {
                eprintln!("fap-convert: {name}: note: {n}");
            }
            stream
        } else {
            read_input_at(input, &bytes, plan.dialect).map_err(|e| read_failure(&name, e))?
        };
    let mut report = plan
        .edit(&mut stream)
        .map_err(|e| Failure::Invalid(anyhow::anyhow!("{name}: {e}")))?;
    warn_renamed(&name, &plan, &report);
    if output.is_none_or(|o| o.as_os_str() == "-") {
        // Standard output cannot be taken back: find what the form cannot hold first.
        plan.write(&stream, &mut std::io::sink(), &mut Report::default())
            .map_err(|e| write_failure(&name, e))?;
    }
    let mut out = OutputSink::create(output).map_err(Failure::Io)?;
    plan.write(&stream, &mut out, &mut report)
        .map_err(|e| write_failure(&name, e))?;
    out.commit().map_err(Failure::Io)?;
    notes(&name, &report, Some(stream.header.fps))
}

fn warn_renamed(name: &str, plan: &Plan, report: &Report) {
    if let Some((old, new)) = &report.renamed {
        eprintln!(
            "fap-convert: {name}: warning: the stream name `{old}` has white space, which {} readers split; written as `{new}` (choose another with --name)",
            target_label(plan.target)
        );
    }
}

/// A failure while writing `name`'s stream: I/O (exit 2), or content the form cannot hold
/// (exit 1, named by the input it came from).
fn write_failure(name: &str, e: anyhow::Error) -> Failure {
    if e.chain()
        .any(|c| c.downcast_ref::<std::io::Error>().is_some())
        || e.downcast_ref::<fap_format::fap::Error>()
            .is_some_and(|e| matches!(e, fap_format::fap::Error::Io(_)))
        || e.downcast_ref::<fap_format::SinkError>()
            .is_some_and(fap_format::SinkError::is_io)
    {
        Failure::Io(e.context("cannot write the output"))
    } else {
        Failure::Invalid(e.context(format!("{name}: cannot convert")))
    }
}

/// A failure while reading `name`.
fn read_failure(name: &str, e: anyhow::Error) -> Failure {
    if e.downcast_ref::<fap_format::fap::Error>()
        .is_some_and(|e| matches!(e, fap_format::fap::Error::Io(_)))
        || e.downcast_ref::<convert::FbaInputError>()
            .is_some_and(convert::FbaInputError::is_io)
    {
        Failure::Io(anyhow::anyhow!("{}: {e}", name))
    } else {
        Failure::Invalid(anyhow::anyhow!("{}:{e}", name))
    }
}

/// Converts a file a frame at a time, in two passes (the first finds the frame count and
/// whether every value is whole, which the header and the value format need), in constant
/// memory. `None` when the frames are out of order and must be sorted whole.
fn convert_frame_by_frame(
    plan: &Plan,
    input: &Path,
    form: fap_format::StreamFormat,
    output: Option<&Path>,
) -> Result<Option<(Report, f64)>, Failure> {
    use fap_tools::frames::for_each_frame;
    let name = input.display().to_string();
    let keep = |f: &Frame| plan.frames.as_ref().is_none_or(|r| r.contains(&f.number));
    // Pass 1: count, check the order, and see whether every value is whole.
    let mut scratch = Report::default();
    let mut renumber = convert::Renumber::default();
    let (mut count, mut integral, mut sorted) = (0usize, true, true);
    let mut numbers = convert::NumberSpan::default();
    let outline = for_each_frame(input, form, plan.dialect, &mut |mut f| {
        numbers.add(f.number);
        if !keep(&f) {
            return Ok(true);
        }
        plan.edit_frame(&mut f, &mut scratch);
        integral &= f.is_integral();
        if plan.normalizes() {
            match renumber.push(f) {
                Some(out) => count += out.len(),
                None => sorted = false,
            }
        } else {
            count += 1;
        }
        Ok(sorted)
    })
    .map_err(|e| read_failure(&name, e))?;
    if !sorted {
        return Ok(None);
    }
    for n in &outline.notes {
        eprintln!("fap-convert: {name}: note: {n}");
    }
    if count == 0 {
        numbers
            .check_selection(plan.frames.as_ref())
            .map_err(|e| Failure::invalid(format!("{name}: {e}")))?;
    }
    // Pass 2: write. Standard output cannot be taken back, so before it a pass writes
    // nowhere, to find a frame the form cannot hold (FAP 1/2 in Greta, say).
    let mut report = Report::default();
    let mut header = outline.header;
    plan.edit_header(&mut header, &mut report);
    if plan.normalizes() {
        header.declared_frames = count as u64;
    }
    warn_renamed(&name, plan, &report);
    let pass = Pass {
        plan,
        input,
        form,
        header: &header,
        integral,
        count,
        name: &name,
    };
    if output.is_none_or(|o| o.as_os_str() == "-") {
        pass.write(&mut std::io::sink(), &mut Report::default())?;
    }
    let mut out = OutputSink::create(output).map_err(Failure::Io)?;
    pass.write(&mut out, &mut report)?;
    out.commit().map_err(Failure::Io)?;
    report.frames = count;
    Ok(Some((report, header.fps)))
}

/// The writing pass of [`convert_frame_by_frame`].
struct Pass<'a> {
    plan: &'a Plan,
    input: &'a Path,
    form: fap_format::StreamFormat,
    header: &'a fap_format::fap::Header,
    integral: bool,
    count: usize,
    name: &'a str,
}

impl Pass<'_> {
    /// Reads the input again and writes it, edited, into `out`.
    fn write(&self, out: &mut dyn std::io::Write, report: &mut Report) -> Result<(), Failure> {
        let plan = self.plan;
        let name = self.name;
        let keep = |f: &Frame| plan.frames.as_ref().is_none_or(|r| r.contains(&f.number));
        let mut sink = plan
            .sink(out, self.header, self.integral, report)
            .map_err(|e| write_failure(name, e))?;
        let mut renumber = convert::Renumber::default();
        let mut write_error: Option<anyhow::Error> = None;
        let mut written = 0usize;
        let mut filled = 0usize;
        let read =
            fap_tools::frames::for_each_frame(self.input, self.form, plan.dialect, &mut |mut f| {
                if !keep(&f) {
                    return Ok(true);
                }
                let mut r = Report::default();
                plan.edit_frame(&mut f, &mut r);
                filled += r.filled;
                let frames = if plan.normalizes() {
                    renumber
                        .push(f)
                        .ok_or_else(|| anyhow::anyhow!("the input changed between two reads"))?
                } else {
                    convert::Renumbered {
                        gap: 0..0,
                        frame: f,
                    }
                };
                if let Err(e) = frames.for_each(&mut |f| sink.write_frame(f)) {
                    write_error = Some(anyhow::Error::new(e));
                    return Ok(false);
                }
                written += frames.len();
                Ok(true)
            });
        if let Some(e) = write_error {
            return Err(write_failure(name, e));
        }
        let read = read.map_err(|e| read_failure(name, e))?;
        if written != self.count {
            return Err(Failure::io(format!(
                "{name}: the input changed while it was converted ({} frames, then {written})",
                self.count
            )));
        }
        sink.finish(&read.trailing_comments)
            .map_err(|e| write_failure(name, e.into()))?;
        report.filled += filled;
        report.gap_frames = renumber.inserted;
        report.closed_gaps = renumber.closed_gaps;
        Ok(())
    }
}

/// The notes after a conversion.
fn notes(name: &str, report: &Report, in_fps: Option<f64>) -> Result<(), Failure> {
    if report.wrote_fractions {
        eprintln!(
            "fap-convert: {name}: note: some values are not whole numbers and were written exactly; Greta reads integers only (use --values int to round)"
        );
    }
    if let (Some(fps), Some(in_fps)) = (report.fba_fps, in_fps)
        && (fps - in_fps).abs() > 1e-9
    {
        eprintln!(
            "fap-convert: {name}: note: the frame rate {in_fps} is written as {fps:.4}, the nearest an .fba stream carries"
        );
    }
    if report.gap_frames > 0 {
        eprintln!(
            "fap-convert: {name}: note: {} empty frames were inserted where frame numbers had gaps",
            report.gap_frames
        );
    }
    if report.closed_gaps > 0 {
        eprintln!(
            "fap-convert: {name}: warning: {} gaps between frame numbers were longer than {} frames and were closed up, not filled: the frames after them play earlier than numbered",
            report.closed_gaps,
            convert::MAX_GAP_FILL
        );
    }
    Ok(())
}

/// The readers a .fap target is meant for, for messages.
fn target_label(target: Target) -> &'static str {
    match target {
        Target::Vreng => "VREng's",
        Target::XfaceOld => "older Xface and Crystal TTVS",
        _ => "Xface's and VREng's",
    }
}

/// The FAPU an .fdp gives.
fn face_fapu(path: &std::path::Path) -> Result<fap_format::Fapu, Failure> {
    let doc = fap_format::fdp::Document::open(path).map_err(|e| match e {
        fap_format::fdp::Error::Io(io) => {
            Failure::Io(anyhow::anyhow!("{}: cannot read: {io}", path.display()))
        }
        other => Failure::Invalid(anyhow::anyhow!("{}:{other}", path.display())),
    })?;
    if !doc.fdp().has_fapu() {
        return Err(Failure::Invalid(anyhow::anyhow!(
            "{}: the face definition does not give all five FAPU distances",
            path.display()
        )));
    }
    let fapu = doc.fdp().fapu();
    for (name, d) in [
        ("IRISD0", fapu.irisd0),
        ("ES0", fapu.es0),
        ("ENS0", fapu.ens0),
        ("MNS0", fapu.mns0),
        ("MW0", fapu.mw0),
    ] {
        // A unit is the distance / 1024; it must stay a normal number to scale by.
        if !(d.is_finite() && d / 1024.0 >= f32::MIN_POSITIVE && d < 1e30) {
            return Err(Failure::Invalid(anyhow::anyhow!(
                "{}: the FAPU distance {name} is {d}, which values cannot be scaled by (a positive size of a face is needed)",
                path.display()
            )));
        }
    }
    Ok(fapu)
}

/// Rewrites an .fdp document.
fn run_fdp(cli: &Cli, name: &str, bytes: &[u8], output: Option<&Path>) -> Result<(), Failure> {
    if let Some(encoding) = fap_format::fdp::utf16(bytes) {
        return Err(Failure::invalid(format!(
            "{name}:1:1: the file is {encoding}; face definitions are read as UTF-8, as Xface reads them (convert it, e.g. iconv -f UTF-16 -t UTF-8)"
        )));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let (line, column) = input::utf8_position(bytes, e.valid_up_to());
        Failure::Invalid(anyhow::anyhow!(
            "{name}:{line}:{column}: the file is not valid UTF-8 (byte offset {})",
            e.valid_up_to()
        ))
    })?;
    let out_text = convert::convert_fdp(text, cli.canonical)
        .map_err(|e| Failure::Invalid(anyhow::anyhow!("{name}:{e}")))?;
    let mut out = OutputSink::create(output).map_err(Failure::Io)?;
    std::io::Write::write_all(&mut out, out_text.as_bytes())
        .map_err(|e| Failure::Io(anyhow::anyhow!("cannot write the output: {e}")))?;
    out.commit().map_err(Failure::Io)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    exit::run_main("fap-convert", || {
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

    #[test]
    fn parses_flags() {
        let cli = Cli::try_parse_from([
            "fap-convert",
            "in.fap",
            "-o",
            "out.json",
            "--fps",
            "50",
            "--fill",
            "--frames",
            "3..9",
        ])
        .expect("valid");
        assert_eq!(cli.fps.map(fap_format::FrameRate::get), Some(50.0));
        assert_eq!(cli.fill, Some(FillArg::Standard));
        assert_eq!(cli.frames, Some(3..=9));
        let cli =
            Cli::try_parse_from(["fap-convert", "in.fap", "--fill", "xface", "--to", "greta"])
                .expect("valid");
        assert_eq!(
            (cli.fill, cli.to),
            (Some(FillArg::Xface), Some(Target::Greta))
        );
        for bad in [
            ["fap-convert", "in.fap", "--fps", "0"],
            ["fap-convert", "in.fap", "--fps", "nan"],
            ["fap-convert", "in.fap", "--to", "mp4"],
        ] {
            assert!(Cli::try_parse_from(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn target_from_extension() {
        assert_eq!(
            Target::from_extension("a.JSON".as_ref()),
            Some(Target::Json)
        );
        assert_eq!(Target::from_extension("a.csv".as_ref()), Some(Target::Csv));
        assert_eq!(
            Target::from_extension("a.fap".as_ref()),
            Some(Target::Xface)
        );
        assert_eq!(Target::from_extension("a".as_ref()), None);
    }
}
