//! What `fap-validate` checks for each kind of file: `.fap` streams, `.fdp` face
//! definitions (optionally against their meshes), and `.wrl`/`.obj` meshes.

use std::io::BufRead;
use std::path::{Path, PathBuf};

use fap_format::fap::{self, Dialect, ReadMode, ReadOptions};
use fap_format::fdp::{self, Document};
use fap_format::{Diagnostic, Pos, Severity, StreamFormat};

use crate::input;

/// What a file is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A FAP stream.
    Fap,
    /// A face definition.
    Fdp,
    /// A mesh.
    Mesh,
    /// A binary FBA stream.
    Fba,
}

impl Kind {
    /// The kind by extension (`.fdp`, `.xml`, `.wrl`, `.obj`, `.fba`; anything else is a
    /// `.fap` stream).
    pub fn of(path: &Path) -> Kind {
        if StreamFormat::from_path(path) == Some(StreamFormat::Fba) {
            return Kind::Fba;
        }
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("fdp" | "xml") => Kind::Fdp,
            Some("wrl" | "vrml" | "obj") => Kind::Mesh,
            _ => Kind::Fap,
        }
    }

    /// The name shown in reports.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Fap => "fap",
            Kind::Fdp => "fdp",
            Kind::Mesh => "mesh",
            Kind::Fba => "fba",
        }
    }
}

/// How to check.
#[derive(Clone, Debug, Default)]
pub struct CheckOptions {
    /// The `.fap` dialect (`None` detects it).
    pub dialect: Option<Dialect>,
    /// Stop at the first error.
    pub strict: bool,
    /// Check `.fdp` files against their meshes, read from this folder.
    pub mesh_dir: Option<PathBuf>,
}

/// The outcome for one file.
#[derive(Debug, serde::Serialize)]
pub struct FileReport {
    /// The path as given (`<stdin>` for `-`).
    pub path: String,
    /// `valid`, `invalid` or `unreadable`.
    pub status: &'static str,
    /// `fap`, `fdp`, `mesh` or `fba`.
    pub kind: &'static str,
    /// The `.fap` dialect read.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dialect: Option<&'static str>,
    /// What the file holds, for the summary line (`108 frames`, `53 feature points`).
    pub content: String,
    /// `.fap` frames read.
    pub frames: usize,
    /// Errors found.
    pub errors: usize,
    /// Warnings found.
    pub warnings: usize,
}

fn plural(n: usize, what: &str) -> String {
    match (n, what) {
        (1, _) => format!("1 {what}"),
        (_, "mesh") => format!("{n} meshes"),
        _ => crate::diag::count(n, what),
    }
}

fn io_error(message: String) -> Diagnostic {
    Diagnostic {
        severity: Severity::Error,
        pos: Pos::default(),
        code: "io",
        message,
    }
}

/// Checks one file; `-` reads a `.fap` stream from standard input.
pub fn check(path: &Path, opts: &CheckOptions) -> (FileReport, Vec<Diagnostic>) {
    let name = if path.as_os_str() == "-" {
        "<stdin>".to_owned()
    } else {
        path.display().to_string()
    };
    let kind = if path.as_os_str() == "-" {
        Kind::Fap
    } else {
        Kind::of(path)
    };
    let mut report = FileReport {
        path: name,
        status: "valid",
        kind: kind.name(),
        dialect: None,
        content: String::new(),
        frames: 0,
        errors: 0,
        warnings: 0,
    };
    let mut diags = match kind {
        Kind::Fap | Kind::Fba => check_stream(path, kind, opts, &mut report),
        Kind::Fdp => check_fdp(path, opts, &mut report),
        Kind::Mesh => check_mesh(path, &mut report),
    };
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

/// A `.fap` or `.fba` stream: `.fba` by extension or by its start code.
fn check_stream(
    path: &Path,
    kind: Kind,
    opts: &CheckOptions,
    report: &mut FileReport,
) -> Vec<Diagnostic> {
    let mut opened = match input::open(path) {
        Ok(i) => i,
        Err(e) => {
            report.status = "unreadable";
            return vec![io_error(format!("cannot read: {e}"))];
        }
    };
    let starts_fba = opened
        .reader
        .fill_buf()
        .is_ok_and(|b| StreamFormat::from_bytes(b) == Some(StreamFormat::Fba));
    if kind == Kind::Fba || starts_fba {
        report.kind = Kind::Fba.name();
        return check_fba(opened, report);
    }
    // The JSON export, or a live stream (`fap-gen --stream`), by its first line.
    let first_line: Vec<u8> = opened.reader.fill_buf().map_or(Vec::new(), |b| {
        let end = b
            .iter()
            .position(|&c| c == b'\n')
            .map_or(b.len(), |i| i + 1);
        b[..end].to_vec()
    });
    if let Some(form) = crate::live_input::live_format_of(&first_line) {
        report.kind = "live";
        return check_live(opened, form, report);
    }
    if matches!(
        StreamFormat::from_bytes(&first_line),
        Some(StreamFormat::Json | StreamFormat::ArkitJson)
    ) {
        report.kind = "json";
        return check_json(opened, report);
    }
    check_fap(opened, opts, report)
}

/// The JSON export, frame by frame.
fn check_json(opened: input::Input, report: &mut FileReport) -> Vec<Diagnostic> {
    let mut frames = 0usize;
    let result = fap::json::for_each_frame(opened.reader, &mut |_| {
        frames += 1;
        true
    });
    report.frames = frames;
    match result {
        Ok(outline) => {
            let fps = outline.header.map_or(0.0, |h| h.fps);
            report.content = format!("JSON stream at {fps} fps, {}", plural(frames, "frame"));
            Vec::new()
        }
        Err(e) => {
            if e.line == 0 {
                report.status = "unreadable";
                return vec![io_error(format!("cannot read: {}", e.message))];
            }
            vec![Diagnostic {
                severity: Severity::Error,
                pos: Pos::new(e.line as u32, e.column.max(1) as u32, 0),
                code: "json",
                message: e.message,
            }]
        }
    }
}

/// A live stream (jsonl or xface-frames), line by line.
fn check_live(
    opened: input::Input,
    form: fap::live::LiveFormat,
    report: &mut FileReport,
) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    for item in fap::live::LiveReader::with_format(opened.reader, form) {
        match item {
            Ok(fap::live::Item::Frame(_)) => report.frames += 1,
            Ok(fap::live::Item::Event(_)) => {}
            Err(fap::live::LiveError::Io(e)) => {
                report.status = "unreadable";
                diags.push(io_error(format!("cannot read: {e}")));
            }
            Err(fap::live::LiveError::Syntax {
                line,
                column,
                message,
            }) => diags.push(Diagnostic {
                severity: Severity::Error,
                pos: Pos::new(line as u32, column.max(1) as u32, 0),
                code: "live",
                message,
            }),
        }
    }
    report.content = format!(
        "live {} stream, {}",
        form.name(),
        plural(report.frames, "frame")
    );
    diags
}

/// Decodes an `.fba` stream frame by frame; an error names its bit offset.
fn check_fba(opened: input::Input, report: &mut FileReport) -> Vec<Diagnostic> {
    use fap_format::fba::{DecodeError, Decoder};
    let to_diag = |e: DecodeError, report: &mut FileReport| match e {
        DecodeError::Io(io) => {
            report.status = "unreadable";
            io_error(format!("cannot read: {io}"))
        }
        DecodeError::Invalid { bit, problem } => Diagnostic {
            severity: Severity::Error,
            pos: Pos::default(),
            code: problem.code(),
            message: format!("bit {bit} (byte {}): {problem}", bit / 8),
        },
    };
    let mut decoder = match Decoder::new(opened.reader) {
        Ok(d) => d,
        Err(e) => return vec![to_diag(e, report)],
    };
    let mut diags = Vec::new();
    // The rate each intra plane may set again: a stream plays at one.
    let mut rate: Option<f64> = None;
    let mut changes: Vec<(usize, u64, f64, f64)> = Vec::new();
    loop {
        match decoder.next_frame() {
            Ok(Some(_)) => {
                if let (Some(was), Some(now)) = (rate, decoder.fps())
                    && now != was
                {
                    changes.push((report.frames, decoder.position(), was, now));
                }
                rate = decoder.fps().or(rate);
                report.frames += 1;
            }
            Ok(None) => break,
            Err(e) => {
                diags.push(to_diag(e, report));
                break;
            }
        }
    }
    if let Some(&(frame, bit, was, now)) = changes.first() {
        diags.push(Diagnostic {
            severity: Severity::Warning,
            pos: Pos::default(),
            code: "fba-rate-change",
            message: format!(
                "frame {frame} (by bit {bit}): the frame rate changes from {was} to {now} fps ({} change(s) in all); readers play a stream at one rate",
                changes.len()
            ),
        });
    }
    report.content = match decoder.fps() {
        Some(fps) => format!(
            "FBA stream at {fps} fps, {}",
            plural(report.frames, "frame")
        ),
        None => format!("FBA stream, {}", plural(report.frames, "frame")),
    };
    diags
}

fn check_fap(
    opened: input::Input,
    opts: &CheckOptions,
    report: &mut FileReport,
) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let mode = if opts.strict {
        ReadMode::Strict
    } else {
        ReadMode::Lenient
    };
    let reader: Box<dyn BufRead> = opened.reader;
    match fap::Reader::with_options(
        reader,
        ReadOptions::default().dialect(opts.dialect).mode(mode),
    ) {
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
            report.content = format!(
                "{} dialect, {}",
                reader.dialect().name(),
                plural(report.frames, "frame")
            );
        }
    }
    diags
}

fn check_fdp(path: &Path, opts: &CheckOptions, report: &mut FileReport) -> Vec<Diagnostic> {
    let doc = match Document::open(path) {
        Ok(d) => d,
        Err(fdp::Error::Io(e)) => {
            report.status = "unreadable";
            return vec![io_error(format!("cannot read: {e}"))];
        }
        Err(e) => {
            report.status = "invalid";
            return vec![Diagnostic {
                severity: Severity::Error,
                pos: e.pos().unwrap_or_default(),
                code: e.code(),
                message: e.message(),
            }];
        }
    };
    let f = doc.fdp();
    let influences: usize = f.items.iter().map(|i| i.influences.len()).sum();
    report.content = format!(
        "face definition, {}, {}",
        plural(f.items.len(), "feature point"),
        plural(influences, "influence")
    );
    let Some(dir) = &opts.mesh_dir else {
        return fdp::validate(&doc);
    };
    // Textures too: a missing or undecodable one is a warning.
    let load = fap_face::LoadOptions::default().mesh_dir(Some(dir.clone()));
    let fdp_dir = path.parent().unwrap_or(Path::new(""));
    match fap_face::Face::from_document(doc.clone(), fdp_dir, load) {
        Ok(face) => {
            let vertices: usize = face.meshes.iter().map(|m| m.vertex_count()).sum();
            report.content.push_str(&format!(
                ", checked against {} ({vertices} vertices)",
                plural(face.meshes.len(), "mesh")
            ));
            face.diagnostics
        }
        Err(e) => {
            let io = e.is_io();
            if io {
                report.status = "unreadable";
            }
            let mut d = fdp::validate(&doc);
            d.push(Diagnostic {
                severity: Severity::Error,
                pos: e.pos().unwrap_or(f.source_pos),
                code: if io { "io" } else { "mesh" },
                message: format!("cannot check against the meshes: {e}"),
            });
            d
        }
    }
}

fn check_mesh(path: &Path, report: &mut FileReport) -> Vec<Diagnostic> {
    match fap_face::load::load(path, fap_face::MeshLimits::default()) {
        Ok(loaded) => {
            let vertices: usize = loaded.meshes.iter().map(|m| m.vertex_count()).sum();
            let triangles: usize = loaded.meshes.iter().map(|m| m.triangles().len()).sum();
            report.content = format!(
                "{}, {vertices} vertices, {}",
                plural(loaded.meshes.len(), "mesh"),
                plural(triangles, "triangle")
            );
            loaded.warnings
        }
        Err(fap_face::Error::Io(e)) => {
            report.status = "unreadable";
            vec![io_error(format!("cannot read: {e}"))]
        }
        Err(e) => {
            report.status = "invalid";
            let message = match &e {
                fap_face::Error::Syntax { message, .. }
                | fap_face::Error::Invalid { message, .. }
                | fap_face::Error::Unsupported { message, .. }
                | fap_face::Error::Limit { message, .. } => message.clone(),
                other => other.to_string(),
            };
            vec![Diagnostic {
                severity: Severity::Error,
                pos: e.pos().unwrap_or_default(),
                code: "mesh",
                message,
            }]
        }
    }
}
