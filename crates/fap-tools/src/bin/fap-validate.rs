//! `fap-validate`: checks .fap files and reports every problem with its line and column.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, ValueEnum};
use fap_format::fap::{self, Diagnostic, Mode, ReadOptions, Severity};
use fap_tools::cli::DialectArg;
use fap_tools::{diag, exit, input};

/// Check .fap streams (Xface, older Xface/Crystal, Greta, VREng dialects).
///
/// Prints `file:line:col: error|warning: message` for each finding and one summary line
/// per file. Warnings are valid input that another reader may treat differently (e.g. a
/// `#` line that Xface 1.0 rejects).
#[derive(Parser, Debug)]
#[command(version, after_help = exit::HELP)]
struct Cli {
    /// Files to check; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,

    /// The dialect to check against.
    #[arg(long, value_enum, default_value = "auto", value_name = "DIALECT")]
    dialect: DialectArg,

    /// Stop at the first error in each file (by default every error is reported).
    #[arg(long)]
    strict: bool,

    /// Output format.
    #[arg(long, value_enum, default_value = "text", value_name = "FORMAT")]
    format: Format,

    /// Print only errors and the summary lines, not warnings.
    #[arg(short, long)]
    quiet: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Lines for people and editors.
    Text,
    /// One JSON document for scripts.
    Json,
}

/// The outcome for one file.
#[derive(serde::Serialize)]
struct FileReport {
    path: String,
    status: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    dialect: Option<&'static str>,
    frames: usize,
    errors: usize,
    warnings: usize,
    diagnostics: Vec<DiagJson>,
}

#[derive(serde::Serialize)]
struct DiagJson {
    severity: Severity,
    line: u32,
    column: u32,
    code: &'static str,
    message: String,
}

impl From<&Diagnostic> for DiagJson {
    fn from(d: &Diagnostic) -> Self {
        DiagJson {
            severity: d.severity,
            line: d.pos.line,
            column: d.pos.column,
            code: d.code,
            message: d.message.clone(),
        }
    }
}

fn check(path: &std::path::Path, cli: &Cli) -> (FileReport, Vec<Diagnostic>) {
    let mut report = FileReport {
        path: path.display().to_string(),
        status: "valid",
        dialect: None,
        frames: 0,
        errors: 0,
        warnings: 0,
        diagnostics: Vec::new(),
    };
    if path.as_os_str() == "-" {
        report.path = "<stdin>".to_owned();
    }
    let mut diags = Vec::new();
    let opened = match input::open(path) {
        Ok(i) => i,
        Err(e) => {
            report.status = "unreadable";
            diags.push(Diagnostic {
                severity: Severity::Error,
                pos: Default::default(),
                code: "io",
                message: format!("cannot read: {e}"),
            });
            return (report, diags);
        }
    };
    let mode = if cli.strict {
        Mode::Strict
    } else {
        Mode::Lenient
    };
    let opts = ReadOptions::default()
        .dialect(cli.dialect.dialect())
        .mode(mode);
    match fap::Reader::with_options(opened.reader, opts) {
        Err(e) => {
            report.status = if matches!(e, fap::Error::Io(_)) {
                "unreadable"
            } else {
                "invalid"
            };
            diags.push(e.to_diagnostic());
        }
        Ok(mut reader) => {
            let mut frame = fap::Frame::new(0);
            loop {
                match reader.read_frame_into(&mut frame) {
                    Ok(true) => report.frames += 1,
                    Ok(false) => break,
                    Err(e) => {
                        diags.extend(reader.take_diagnostics());
                        if matches!(e, fap::Error::Io(_)) {
                            report.status = "unreadable";
                        }
                        diags.push(e.to_diagnostic());
                        break;
                    }
                }
            }
            diags.extend(reader.take_diagnostics());
            report.dialect = Some(reader.dialect().name());
        }
    }
    diags.sort_by_key(|d| (d.pos.line, d.pos.column));
    report.errors = diags
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .count();
    report.warnings = diags.len() - report.errors;
    if report.errors > 0 && report.status == "valid" {
        report.status = "invalid";
    }
    (report, diags)
}

fn run(cli: &Cli) -> anyhow::Result<u8> {
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut worst = exit::OK;
    let mut reports = Vec::new();
    for path in &cli.files {
        let (mut report, diags) = check(path, cli);
        worst = worst.max(match report.status {
            "valid" => exit::OK,
            "invalid" => exit::INVALID,
            _ => exit::USAGE_OR_IO,
        });
        match cli.format {
            Format::Text => {
                for d in diags
                    .iter()
                    .filter(|d| !(cli.quiet && d.severity == Severity::Warning))
                {
                    diag::print(&mut out, &report.path, d)?;
                }
                let summary = match report.status {
                    "valid" => format!(
                        "{}: valid ({} dialect, {}, {})",
                        report.path,
                        report.dialect.unwrap_or("?"),
                        diag::count(report.frames, "frame"),
                        diag::count(report.warnings, "warning")
                    ),
                    "invalid" => format!(
                        "{}: invalid ({}, {})",
                        report.path,
                        diag::count(report.errors, "error"),
                        diag::count(report.warnings, "warning")
                    ),
                    _ => format!("{}: unreadable", report.path),
                };
                writeln!(out, "{summary}")?;
            }
            Format::Json => {
                report.diagnostics = diags.iter().map(DiagJson::from).collect();
                reports.push(report);
            }
        }
    }
    if cli.format == Format::Json {
        #[derive(serde::Serialize)]
        struct Doc {
            files: Vec<FileReport>,
        }
        serde_json::to_writer_pretty(&mut out, &Doc { files: reports })?;
        writeln!(out)?;
    }
    out.flush()?;
    Ok(worst)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(code) => exit::code(code),
        Err(e) if exit::is_broken_pipe(&e) => exit::code(exit::OK),
        Err(e) => {
            eprintln!("fap-validate: {e:#}");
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

    #[test]
    fn parses_flags() {
        let cli = Cli::try_parse_from([
            "fap-validate",
            "--strict",
            "--dialect",
            "greta",
            "--format",
            "json",
            "a.fap",
            "-",
        ])
        .expect("valid");
        assert!(cli.strict);
        assert_eq!(cli.dialect, DialectArg::Greta);
        assert_eq!(cli.format, Format::Json);
        assert_eq!(cli.files.len(), 2);
        assert!(
            Cli::try_parse_from(["fap-validate"]).is_err(),
            "a file is required"
        );
        assert!(Cli::try_parse_from(["fap-validate", "--dialect", "mpeg", "a.fap"]).is_err());
    }
}
