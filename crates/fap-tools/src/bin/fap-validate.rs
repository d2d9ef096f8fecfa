//! `fap-validate`: checks FAP streams, face definitions and meshes, and reports every
//! problem with its line and column.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::{CommandFactory as _, Parser, ValueEnum};
use fap_format::{Diagnostic, Severity};
use fap_tools::cli::DialectArg;
use fap_tools::manual::DocArgs;
use fap_tools::validate::{CheckOptions, FileReport, check};
use fap_tools::{diag, exit};

/// Check .fap streams (Xface, older Xface/Crystal, Greta, VREng dialects), binary .fba
/// streams, .fdp face definitions and .wrl/.obj meshes.
///
/// Prints `file:line:col: error|warning: message` for each finding and one summary line
/// per file. Warnings are valid input that another reader may treat differently (e.g. a
/// `#` line that Xface 1.0 rejects); .fba errors give their bit offset. Files are recognised
/// by extension: .fdp (and .xml), .wrl, .obj and .fba; anything else is read as a .fap
/// stream, or as .fba when it starts with the FBA start code.
#[derive(Parser, Debug)]
#[command(name = "fap-validate", version, after_help = exit::HELP)]
struct Cli {
    /// Files to check; `-` reads a .fap stream from standard input.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,

    /// The .fap dialect to check against.
    #[arg(long, value_enum, default_value = "auto", value_name = "DIALECT")]
    dialect: DialectArg,

    /// Check .fdp files against their meshes, read from DIR (e.g. the .fdp's folder).
    #[arg(long, value_name = "DIR")]
    mesh: Option<PathBuf>,

    /// Stop at the first error in each .fap file (by default every error is reported).
    #[arg(long)]
    strict: bool,

    /// Output format.
    #[arg(long, value_enum, default_value = "text", value_name = "FORMAT")]
    format: Format,

    /// Print only errors and the summary lines, not warnings.
    #[arg(short, long)]
    quiet: bool,

    #[command(flatten)]
    docs: DocArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Lines for people and editors.
    Text,
    /// One JSON document for scripts.
    Json,
}

#[derive(serde::Serialize)]
struct DiagJson<'a> {
    severity: Severity,
    line: u32,
    column: u32,
    code: &'static str,
    message: &'a str,
}

#[derive(serde::Serialize)]
struct FileJson<'a> {
    #[serde(flatten)]
    report: &'a FileReport,
    diagnostics: Vec<DiagJson<'a>>,
}

fn summary(r: &FileReport) -> String {
    match r.status {
        "valid" => format!(
            "{}: valid ({}, {})",
            r.path,
            r.content,
            diag::count(r.warnings, "warning")
        ),
        "invalid" => format!(
            "{}: invalid ({}, {})",
            r.path,
            diag::count(r.errors, "error"),
            diag::count(r.warnings, "warning")
        ),
        _ => format!("{}: unreadable", r.path),
    }
}

fn run(cli: &Cli) -> anyhow::Result<u8> {
    let opts = CheckOptions {
        dialect: cli.dialect.dialect(),
        strict: cli.strict,
        mesh_dir: cli.mesh.clone(),
    };
    fap_tools::output::stdout_is_open().context("cannot write to standard output")?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let mut worst = exit::OK;
    let mut results: Vec<(FileReport, Vec<Diagnostic>)> = Vec::new();
    for path in &cli.files {
        let (report, diags) = check(path, &opts);
        worst = worst.max(match report.status {
            "valid" => exit::OK,
            "invalid" => exit::INVALID,
            _ => exit::USAGE_OR_IO,
        });
        if cli.format == Format::Text {
            for d in diags
                .iter()
                .filter(|d| !(cli.quiet && d.severity == Severity::Warning))
            {
                diag::print(&mut out, &report.path, d)?;
            }
            writeln!(out, "{}", summary(&report))?;
        } else {
            results.push((report, diags));
        }
    }
    if cli.format == Format::Json {
        #[derive(serde::Serialize)]
        struct Doc<'a> {
            files: Vec<FileJson<'a>>,
        }
        let files = results
            .iter()
            .map(|(report, diags)| FileJson {
                report,
                diagnostics: diags
                    .iter()
                    .map(|d| DiagJson {
                        severity: d.severity,
                        line: d.pos.line,
                        column: d.pos.column,
                        code: d.code,
                        message: &d.message,
                    })
                    .collect(),
            })
            .collect();
        serde_json::to_writer_pretty(&mut out, &Doc { files })?;
        writeln!(out)?;
    }
    out.flush()?;
    Ok(worst)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Every failure left at this level is I/O (unreadable files are reported per file).
    exit::run_main("fap-validate", || {
        if cli.docs.handle(Cli::command)? {
            return Ok(exit::OK);
        }
        run(&cli).map_err(exit::Failure::Io)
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
        let cli = Cli::try_parse_from(["fap-validate", "--mesh", "faces/song", "song.fdp"])
            .expect("valid");
        assert_eq!(
            cli.mesh.as_deref(),
            Some(std::path::Path::new("faces/song"))
        );
        assert!(
            Cli::try_parse_from(["fap-validate"]).is_err(),
            "a file is required"
        );
        assert!(Cli::try_parse_from(["fap-validate", "--dialect", "mpeg", "a.fap"]).is_err());
    }
}
