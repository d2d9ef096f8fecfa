//! `fap-view`: shows what a FAP stream does to a face — a still, a sheet, an animation,
//! a video with sound, or a plot of FAP curves — on the CPU, without a GPU.

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory as _, Parser, ValueEnum};
use fap_face::deform::{DeformMode, DeformOptions, Falloff};
use fap_face::{Face, LoadOptions};
use fap_format::FapId;
use fap_format::fap::live::Item;
use fap_format::fap::{Frame, Stream};
use fap_tools::cli::parse_frame_range;
use fap_tools::encode::{self, Animation, Kind};
use fap_tools::exit::Failure;
use fap_tools::live_input::Opened;
use fap_tools::manual::DocArgs;
use fap_tools::output::{Output, write_atomic};
use fap_tools::view::{self, Look, OverlayArg, Scene, ViewArg};
use fap_tools::{convert, exit};

/// Render a FAP stream on a face (the built-in one unless --face is given).
///
/// Without -o, the stream plays in a window at its frame rate (keys: space pause, left and
/// right step, Home restart, l loop, q or Esc quit). A live stream (`fap-gen --stream`,
/// jsonl or xface-frames) is shown as it arrives, or recorded with --live.
///
/// OUT by extension: .png (one frame, or a sheet with --sheet), .gif and .apng (animation
/// at the stream's frame rate), .y4m, .mp4 (through ffmpeg, with --audio muxed in), .obj
/// (the frame's deformed meshes), or a folder (numbered PNGs). With --plot, OUT is a PNG of
/// the chosen FAPs over time.
#[derive(Parser, Debug)]
#[command(name = "fap-view", version, after_help = exit::HELP)]
struct Cli {
    /// The FAP stream (.fap in any dialect, JSON, or .fba); `-` reads standard input. Optional
    /// with --export-face.
    #[arg(value_name = "IN")]
    input: Option<PathBuf>,

    /// The output file or folder; without it, the stream plays in a window.
    #[arg(short, long, value_name = "OUT")]
    output: Option<PathBuf>,

    /// The output's form, whatever its name says: needed for `-o -` (standard output:
    /// png, gif, apng or y4m).
    #[arg(long, value_enum, value_name = "FORM")]
    to: Option<ToArg>,

    /// Record a live stream (jsonl or xface-frames, as `fap-gen --stream` writes it) into
    /// OUT as it arrives: .y4m, .mp4 (through ffmpeg), .gif or a folder of PNGs. The
    /// recording is complete when the stream ends.
    #[arg(long, value_name = "OUT", conflicts_with_all = ["output", "plot", "sheet", "frame", "frames", "audio"])]
    live: Option<PathBuf>,

    /// In the window, start with loop on (`l` toggles it).
    #[arg(long = "loop", conflicts_with_all = ["output", "live"])]
    looping: bool,

    /// A face definition (.fdp) with its meshes; default: the built-in face.
    #[arg(long, value_name = "FDP")]
    face: Option<PathBuf>,

    /// Write the built-in face as builtin.fdp + builtin.obj (+ .mtl, textures) into DIR.
    #[arg(long, value_name = "DIR")]
    export_face: Option<PathBuf>,

    /// Render this frame (index in the stream, from 0).
    #[arg(long, value_name = "N", conflicts_with = "frames")]
    frame: Option<u32>,

    /// Render frames A..B (indices, both included).
    #[arg(long, value_parser = parse_frame_range, value_name = "A..B")]
    frames: Option<std::ops::RangeInclusive<u32>>,

    /// Image size (default 512x512; 900x360 for --plot).
    #[arg(long, value_parser = parse_size, value_name = "WxH")]
    size: Option<(u32, u32)>,

    /// Camera.
    #[arg(long, value_enum, default_value = "front")]
    view: ViewArg,

    /// A sheet of COLSxROWS frames (each at most 20) spread evenly over the chosen range,
    /// in one PNG.
    #[arg(long, value_parser = parse_grid, value_name = "COLSxROWS")]
    sheet: Option<(u32, u32)>,

    /// Draw over the face (repeatable, or comma-separated).
    #[arg(long, value_enum, value_delimiter = ',')]
    overlay: Vec<OverlayArg>,

    /// Plot these FAPs (numbers, comma-separated) over time instead of rendering.
    #[arg(long, value_delimiter = ',', value_name = "FAP,FAP,...")]
    plot: Vec<u8>,

    /// A WAV file muxed into .mp4 output, or played with the window (by ffplay).
    #[arg(long, value_name = "WAV")]
    audio: Option<PathBuf>,

    /// Background colour, as RRGGBB hex.
    #[arg(long, default_value = "282c34", value_parser = parse_colour, value_name = "RRGGBB")]
    background: [u8; 3],

    /// Do not fill missing left/right and inner/outer FAPs before deforming.
    #[arg(long)]
    no_fill: bool,

    /// Use Xface's raised cosine for the lip points too (instead of the paper's RBF).
    #[arg(long)]
    xface_falloff: bool,

    /// What a FAP value means to the face: `standard` moves every feature point by exactly
    /// its value in FAPU on any face; `xface` plays the .fdp's weights as Xface 1.0 does
    /// (with its raised cosine on the lips too).
    #[arg(long, value_enum, default_value_t = DeformArg::Standard, value_name = "MODE")]
    deform: DeformArg,

    /// No progress on standard error.
    #[arg(short, long)]
    quiet: bool,

    #[command(flatten)]
    docs: DocArgs,
}

/// `--to`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ToArg {
    /// One PNG image (or a sheet).
    Png,
    /// Animated GIF.
    Gif,
    /// Animated PNG.
    Apng,
    /// YUV4MPEG2 video (4:4:4), for piping into a player or encoder.
    Y4m,
    /// H.264 MP4 through ffmpeg (a file only).
    Mp4,
}

/// The kind of output `out` is: `--to`, or its extension.
fn output_kind(cli: &Cli, out: &Path) -> Result<Kind, Failure> {
    let stdout = out.as_os_str() == "-";
    let kind = match cli.to {
        Some(ToArg::Png) => Kind::Png,
        Some(ToArg::Gif) => Kind::Gif,
        Some(ToArg::Apng) => Kind::Apng,
        Some(ToArg::Y4m) => Kind::Y4m,
        Some(ToArg::Mp4) => Kind::Mp4,
        None if stdout => {
            return Err(Failure::io(
                "-o - writes standard output: say in what form with --to png, gif, apng or y4m",
            ));
        }
        None => Kind::of(out).ok_or_else(|| {
            Failure::io(format!(
                "{}: unknown output kind (use .png, .gif, .apng, .y4m, .mp4, .obj or a folder)",
                out.display()
            ))
        })?,
    };
    if !stdout
        && out.extension().is_some()
        && let Some(named) = Kind::of(out)
        && named != kind
    {
        return Err(Failure::io(format!(
            "-o {} names another form than --to: make them agree",
            out.display()
        )));
    }
    if stdout && !matches!(kind, Kind::Png | Kind::Gif | Kind::Apng | Kind::Y4m) {
        return Err(Failure::io(
            "an MP4 needs a file: give -o FILE.mp4, or pipe --to y4m into an encoder",
        ));
    }
    Ok(kind)
}

/// `--deform`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum DeformArg {
    /// Every feature point moves by exactly its FAP's value in FAPU.
    Standard,
    /// Xface 1.0's raw influence weights.
    Xface,
}

impl From<DeformArg> for DeformMode {
    fn from(a: DeformArg) -> DeformMode {
        match a {
            DeformArg::Standard => DeformMode::Standard,
            DeformArg::Xface => DeformMode::Xface,
        }
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}` is not a size such as 512x512 (each side 1 to 8192)");
    let (a, b) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
    if !(1..=8192).contains(&w) || !(1..=8192).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

fn parse_grid(s: &str) -> Result<(u32, u32), String> {
    let bad = || {
        format!(
            "`{s}` is not a grid such as 4x2 (1 to {MAX_SHEET_SIDE} columns and 1 to {MAX_SHEET_SIDE} rows)"
        )
    };
    let (a, b) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (c, r): (u32, u32) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
    if c == 0 || r == 0 {
        return Err(bad());
    }
    if c > MAX_SHEET_SIDE || r > MAX_SHEET_SIDE {
        return Err(format!(
            "`{s}`: a sheet has at most {MAX_SHEET_SIDE} columns and {MAX_SHEET_SIDE} rows"
        ));
    }
    Ok((c, r))
}

fn parse_colour(s: &str) -> Result<[u8; 3], String> {
    let t = s.trim_start_matches('#');
    let v = u32::from_str_radix(t, 16).ok().filter(|_| t.len() == 6);
    v.map(|v| [(v >> 16) as u8, (v >> 8) as u8, v as u8])
        .ok_or_else(|| format!("`{s}` is not a colour such as 282c34"))
}

const MAX_INPUT_BYTES: u64 = 1 << 30;
/// The most frames rendered in one run.
const MAX_RENDERED_FRAMES: usize = 200_000;
/// The most columns (or rows) of a sheet.
const MAX_SHEET_SIDE: u32 = 20;
/// The largest sheet image, pixels per side.
const MAX_SHEET_PIXELS: u32 = 16_384;

/// The largest sheet in all, pixels (64 Mpx, 256 MB as RGBA: the picture is held whole).
const MAX_SHEET_AREA: u64 = 8192 * 8192;

fn load_face(cli: &Cli) -> Result<Face, Failure> {
    let Some(p) = &cli.face else {
        return fap_face::builtin::face()
            .map_err(|e| Failure::invalid(format!("the built-in face: {e}")));
    };
    let face = Face::load(p, LoadOptions::default()).map_err(|e| {
        if e.is_io() {
            Failure::io(format!("{}: cannot read: {e}", p.display()))
        } else {
            Failure::invalid(format!("{}: {e}", p.display()))
        }
    })?;
    if !cli.quiet {
        for d in face
            .diagnostics
            .iter()
            .filter(|d| d.severity == fap_format::Severity::Error || d.code == "texture")
        {
            let mut line = Vec::new();
            let _ = fap_tools::diag::print(&mut line, &p.display().to_string(), d);
            let text = String::from_utf8_lossy(&line);
            if d.code == "texture" {
                eprint!(
                    "fap-view: {}",
                    text.replacen(": warning: ", ": warning: drawn untextured: ", 1)
                );
            } else {
                eprint!("fap-view: {text}");
            }
        }
    }
    Ok(face)
}

fn export(dir: &Path) -> Result<(), Failure> {
    let parts = fap_face::builtin::parts()
        .map_err(|e| Failure::invalid(format!("the built-in face: {e}")))?;
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::io(format!("cannot create {}: {e}", dir.display())))?;
    let obj = fap_face::export::obj(&parts.meshes, "builtin.mtl");
    let mtl = fap_face::export::mtl(&parts.meshes);
    write_atomic(&dir.join("builtin.obj"), obj.as_bytes()).map_err(Failure::Io)?;
    write_atomic(&dir.join("builtin.mtl"), mtl.as_bytes()).map_err(Failure::Io)?;
    write_atomic(&dir.join("builtin.fdp"), parts.fdp.as_bytes()).map_err(Failure::Io)?;
    for (m, t) in parts.meshes.iter().zip(&parts.textures) {
        if let (Some(name), Some(t)) = (&m.texture, t) {
            let png = fap_face::export::png(t)
                .map_err(|e| Failure::io(format!("cannot encode {name}: {e}")))?;
            write_atomic(&dir.join(name), &png).map_err(Failure::Io)?;
        }
    }
    Ok(())
}

/// A progress bar on standard error when it is a terminal and not `--quiet`; hidden
/// otherwise (piped, redirected, or one frame).
fn progress_bar(total: usize, quiet: bool) -> indicatif::ProgressBar {
    if quiet || total < 2 || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "fap-view {bar:40} {pos}/{len} frames, {per_sec}, {eta} left",
    ) {
        bar.set_style(style);
    }
    bar
}

/// The frames `--frame`/`--frames` choose (all by default), and the index of the first.
fn chosen_frames<'s>(
    cli: &Cli,
    stream: &'s Stream,
    name: &str,
) -> Result<(u32, &'s [Frame]), Failure> {
    let Some(last) = (stream.frames.len() as u32).checked_sub(1) else {
        return Err(Failure::invalid(format!(
            "{name}: the stream has no frames"
        )));
    };
    let range = match (&cli.frame, &cli.frames) {
        (Some(n), _) => *n..=*n,
        (None, Some(r)) => *r.start()..=(*r.end()).min(last),
        (None, None) => 0..=last,
    };
    if *range.start() > last {
        return Err(Failure::invalid(format!(
            "{name}: frame {} is past the end (the stream has {} frames)",
            range.start(),
            last + 1
        )));
    }
    let first = *range.start();
    Ok((
        first,
        &stream.frames[first as usize..=*range.end() as usize],
    ))
}

/// `--plot`: the chosen FAPs over the chosen frames, as a PNG.
fn plot(cli: &Cli, frames: &[Frame], fps: f64, out: &Path) -> Result<(), Failure> {
    let to_png = match cli.to {
        Some(to) => to == ToArg::Png,
        None => out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png")),
    };
    if !to_png {
        return Err(Failure::io(format!(
            "--plot draws a PNG: give -o a .png path, not {}",
            out.display()
        )));
    }
    let mut faps: Vec<FapId> = Vec::new();
    for &n in &cli.plot {
        let fap = FapId::new(n).filter(|f| f.number() >= 3).ok_or_else(|| {
            Failure::io(format!("--plot {n}: not a low-level FAP number (3 to 68)"))
        })?;
        // Each FAP once, in the order first given (at most the 66 there are).
        if !faps.contains(&fap) {
            faps.push(fap);
        }
    }
    let (w, h) = cli.size.unwrap_or((900, 360));
    let pm = view::plot(frames, fps, &faps, w, h).map_err(Failure::Io)?;
    let png = encode::png(&pm).map_err(Failure::Io)?;
    write_atomic(out, &png).map_err(Failure::Io)
}

/// The length of a WAV file (checked by [`check_audio`] first), seconds.
#[cfg(feature = "window")]
fn wav_seconds(path: &Path) -> Result<f64, Failure> {
    let reader = hound::WavReader::open(path).map_err(|e| {
        Failure::io(format!(
            "{}: cannot read the audio file: {e}",
            path.display()
        ))
    })?;
    let rate = f64::from(reader.spec().sample_rate.max(1));
    Ok(f64::from(reader.duration()) / rate)
}

/// Checks the `--audio` file with hound before it is muxed, and warns when its length and
/// the video's differ by more than a frame (the MP4 ends with the shorter of the two).
fn check_audio(path: &Path, video_s: f64, fps: f64, quiet: bool) -> Result<(), Failure> {
    let reader = hound::WavReader::open(path).map_err(|e| match e {
        hound::Error::IoError(io) => Failure::io(format!(
            "{}: cannot read the audio file: {io}",
            path.display()
        )),
        other => Failure::invalid(format!(
            "{}: not a WAV file that can be muxed: {other}",
            path.display()
        )),
    })?;
    let spec = reader.spec();
    if spec.sample_rate == 0 || spec.channels == 0 {
        return Err(Failure::invalid(format!(
            "{}: the WAV header gives {} channels at {} samples a second",
            path.display(),
            spec.channels,
            spec.sample_rate
        )));
    }
    let audio_s = f64::from(reader.duration()) / f64::from(spec.sample_rate);
    let gap = audio_s - video_s;
    if !quiet && gap.abs() > 1.0 / fps {
        let cut = if gap > 0.0 {
            format!("the audio's last {gap:.2} s is cut")
        } else {
            format!("the video's last {:.2} s is cut", -gap)
        };
        eprintln!(
            "fap-view: warning: {} lasts {audio_s:.2} s and the video {video_s:.2} s; {cut}",
            path.display()
        );
    }
    Ok(())
}

/// The flags that only some outputs take, checked before anything is rendered.
fn check_output(
    cli: &Cli,
    kind: Kind,
    (width, height): (u32, u32),
    frames: usize,
) -> Result<(), Failure> {
    if let Some((cols, rows)) = cli.sheet {
        if kind != Kind::Png {
            return Err(Failure::io("--sheet makes one image: use a .png output"));
        }
        let area = u64::from(width * cols) * u64::from(height * rows);
        if area > MAX_SHEET_AREA {
            return Err(Failure::io(format!(
                "a {cols}x{rows} sheet of {width}x{height} images is {} pixels, more than one sheet holds ({MAX_SHEET_AREA}, 8192x8192): use smaller images or fewer tiles",
                area
            )));
        }
        if width * cols > MAX_SHEET_PIXELS || height * rows > MAX_SHEET_PIXELS {
            return Err(Failure::io(format!(
                "a {cols}x{rows} sheet of {width}x{height} images is larger than {MAX_SHEET_PIXELS} pixels a side"
            )));
        }
    }
    if kind == Kind::Obj && (!cli.overlay.is_empty() || cli.size.is_some()) {
        return Err(Failure::io(
            "an .obj output is a pose, not a picture: --overlay and --size do not apply",
        ));
    }
    if cli.audio.is_some() && kind != Kind::Mp4 {
        return Err(Failure::io("--audio needs .mp4 output"));
    }
    if frames > MAX_RENDERED_FRAMES {
        return Err(Failure::io(format!(
            "{frames} frames is more than one run renders ({MAX_RENDERED_FRAMES}); use --frames"
        )));
    }
    Ok(())
}

/// An `.obj`: the first chosen frame's deformed meshes, with `<stem>.mtl` and the face's
/// textures as PNG beside it (each file written whole; the `.obj` last, so that it never
/// names files that are not there). Texture coordinates as OBJ means them (t = 0 at the
/// image's bottom), for Blender and other modellers.
fn pose(scene: &mut Scene, frame: &Frame, fill: bool, out: &Path) -> Result<(), Failure> {
    let dir = out.parent().unwrap_or(Path::new(""));
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| Failure::io(format!("{}: not a usable file name", out.display())))?;
    let mut meshes = scene.posed(frame, fill);
    // Named but not decoded: the material keeps its colour only.
    let decoded: Vec<Option<&str>> = meshes
        .iter()
        .zip(&scene.face().textures)
        .map(|(m, t)| t.as_ref().and(m.texture.as_deref()))
        .collect();
    let files = texture_files(stem, &decoded);
    let mut written: Vec<&str> = Vec::new();
    for ((m, t), file) in meshes.iter_mut().zip(&scene.face().textures).zip(&files) {
        m.texture = None;
        let (Some(t), Some(file)) = (t, file) else {
            continue;
        };
        if !written.contains(&file.as_str()) {
            let png = fap_face::export::png(t)
                .map_err(|e| Failure::io(format!("cannot encode {file}: {e}")))?;
            write_atomic(&dir.join(file), &png).map_err(Failure::Io)?;
            written.push(file);
        }
        m.texture = Some(file.clone());
    }
    let mtl_name = format!("{stem}.mtl");
    let mtl = fap_face::export::mtl(&meshes);
    write_atomic(&dir.join(&mtl_name), mtl.as_bytes()).map_err(Failure::Io)?;
    let obj = fap_face::export::obj_with(&meshes, &mtl_name, fap_face::export::UvOrigin::Bottom);
    write_atomic(out, obj.as_bytes()).map_err(Failure::Io)
}

/// The PNG file each texture of a pose export goes to: `<stem>_<texture stem>.png`, so that
/// an export writes only files named after its own output, and two poses in one folder
/// do not share files; textures that are the same file share one PNG, and different files
/// with one stem (`a/skin.tga`, `b/skin.bmp`) get `_2`, `_3`, ...
fn texture_files(stem: &str, textures: &[Option<&str>]) -> Vec<Option<String>> {
    let mut taken: Vec<(&str, String)> = Vec::new();
    textures
        .iter()
        .map(|t| {
            let name = (*t)?;
            if let Some((_, file)) = taken.iter().find(|(n, _)| *n == name) {
                return Some(file.clone());
            }
            let base = Path::new(name)
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("texture");
            let mut file = format!("{stem}_{base}.png");
            let mut k = 2;
            while taken.iter().any(|(_, f)| *f == file) {
                file = format!("{stem}_{base}_{k}.png");
                k += 1;
            }
            taken.push((name, file.clone()));
            Some(file)
        })
        .collect()
}

/// A `.png`: the first chosen frame, or a `--sheet` of frames spread over them.
fn still(
    cli: &Cli,
    scene: &mut Scene,
    look: &Look,
    frames: &[Frame],
    time: impl Fn(usize) -> f64,
    out: &Path,
) -> Result<(), Failure> {
    let pm = match cli.sheet {
        Some((cols, rows)) => {
            let n = (cols * rows) as usize;
            let mut tiles = Vec::with_capacity(n);
            let bar = progress_bar(n, cli.quiet);
            for k in 0..n {
                let i = if n == 1 {
                    0
                } else {
                    k * (frames.len() - 1) / (n - 1)
                };
                tiles.push(
                    scene
                        .render(&frames[i], time(i), look)
                        .map_err(Failure::Io)?,
                );
                bar.inc(1);
            }
            bar.finish_and_clear();
            view::sheet(&tiles, cols, rows, cli.background).map_err(Failure::Io)?
        }
        None => scene
            .render(&frames[0], time(0), look)
            .map_err(Failure::Io)?,
    };
    let png = encode::png(&pm).map_err(Failure::Io)?;
    write_atomic(out, &png).map_err(Failure::Io)
}

/// An animation (GIF, APNG, Y4M, MP4) or a folder of PNGs, all or nothing.
fn animate(
    cli: &Cli,
    scene: &mut Scene,
    look: &Look,
    (kind, fps): (Kind, f64),
    frames: &[Frame],
    time: impl Fn(usize) -> f64,
    out: &Path,
) -> Result<(), Failure> {
    let mut file = match kind {
        Kind::Gif | Kind::Apng | Kind::Y4m => Some(Output::create(Some(out)).map_err(Failure::Io)?),
        _ => None,
    };
    let mut anim = Animation::start(
        kind,
        (look.width, look.height),
        fps,
        frames.len() as u32,
        out,
        file.as_mut(),
        cli.audio.as_deref(),
    )
    .map_err(Failure::Io)?;
    let bar = progress_bar(frames.len(), cli.quiet);
    for (k, f) in frames.iter().enumerate() {
        if let Err(e) = scene.render(f, time(k), look).and_then(|pm| anim.push(&pm)) {
            anim.abort();
            return Err(Failure::Io(e));
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    anim.finish().map_err(Failure::Io)?;
    match file {
        Some(f) => f.commit().map_err(Failure::Io),
        None => Ok(()),
    }
}

/// The face with the deformation `--deform` and `--xface-falloff` choose.
fn make_scene(cli: &Cli) -> Result<Scene, Failure> {
    // Xface's player uses its raised cosine everywhere: `--deform xface` is that player.
    let falloff = if cli.xface_falloff || cli.deform == DeformArg::Xface {
        Falloff::Xface
    } else {
        Falloff::Paper
    };
    let opts = DeformOptions::default()
        .falloff(falloff)
        .mode(cli.deform.into());
    Scene::new(load_face(cli)?, opts).map_err(Failure::Invalid)
}

fn make_look(cli: &Cli, (width, height): (u32, u32)) -> Look {
    Look {
        width,
        height,
        view: cli.view,
        overlays: cli.overlay.clone(),
        background: cli.background,
        fill: !cli.no_fill,
    }
}

fn check_fps(name: &str, fps: f64) -> Result<(), Failure> {
    if fps.is_finite() && (encode::MIN_FPS..=encode::MAX_FPS).contains(&fps) {
        return Ok(());
    }
    Err(Failure::invalid(format!(
        "{name}: the frame rate {fps} cannot be played or encoded; it must be from {} to {} frames a second (fap-convert --fps changes it)",
        encode::MIN_FPS,
        encode::MAX_FPS
    )))
}

fn run(cli: &Cli) -> Result<(), Failure> {
    if let Some(dir) = &cli.export_face {
        export(dir)?;
        if cli.input.is_none() {
            return Ok(());
        }
    }
    let Some(input_path) = &cli.input else {
        return Err(Failure::io(
            "give a FAP stream to render (or --export-face DIR)",
        ));
    };
    if cli.to.is_some() && cli.output.is_none() {
        return Err(Failure::io("--to says the form of -o OUT: give -o too"));
    }
    // Some frames of a file: read only as far as they go, in constant memory.
    if let Some(out) = &cli.output
        && (cli.frame.is_some() || cli.frames.is_some())
        && cli.live.is_none()
        && let Some(form) = fap_tools::frames::streamable(input_path)
        && !fap_tools::live_input::is_live_file(input_path)
    {
        let name = input_path.display().to_string();
        let (header, first, frames) = read_chosen(cli, input_path, form, &name)?;
        return render_frames(cli, &name, header.fps, first, &frames, out);
    }
    match fap_tools::live_input::open(input_path, MAX_INPUT_BYTES).map_err(Failure::Io)? {
        Opened::Live { name, reader } => {
            if cli.output.is_some() || !cli.plot.is_empty() || cli.sheet.is_some() {
                return Err(Failure::io(format!(
                    "{name} is a live stream ({}): record it with --live OUT, or leave out -o to watch it",
                    reader.format().map_or("live", |f| f.name())
                )));
            }
            if cli.frame.is_some() || cli.frames.is_some() {
                return Err(Failure::io(format!(
                    "{name} is a live stream: --frame and --frames choose frames of a whole stream"
                )));
            }
            match &cli.live {
                Some(out) => record_live(cli, &name, reader, out),
                None => watch_live(cli, &name, reader),
            }
        }
        Opened::Whole { name, bytes } => {
            if cli.live.is_some() {
                return Err(Failure::io(format!(
                    "--live records a live stream (fap-gen --stream); {name} is a whole stream: give -o OUT"
                )));
            }
            let stream = convert::read_input_at(input_path, &bytes, None).map_err(|e| {
                let io = e
                    .downcast_ref::<convert::FbaInputError>()
                    .is_some_and(convert::FbaInputError::is_io);
                if io {
                    Failure::io(format!("{name}:{e}"))
                } else {
                    Failure::invalid(format!("{name}:{e}"))
                }
            })?;
            match &cli.output {
                Some(out) => render_to(cli, &name, &stream, out),
                None => watch(cli, &name, &stream),
            }
        }
    }
}

/// Renders a whole stream into `out`.
fn render_to(cli: &Cli, name: &str, stream: &Stream, out: &Path) -> Result<(), Failure> {
    let (first, frames) = chosen_frames(cli, stream, name)?;
    render_frames(cli, name, stream.header.fps, first, frames, out)
}

/// The frames `--frame`/`--frames` choose from a file read a frame at a time: only those
/// are kept, and reading stops after the last (the whole file is read only to count its
/// frames when the choice starts past its end). Returns the header, the index of the first
/// frame, and the frames.
fn read_chosen(
    cli: &Cli,
    path: &Path,
    form: fap_tools::frames::Form,
    name: &str,
) -> Result<(fap_format::fap::Header, u32, Vec<Frame>), Failure> {
    let range = match (&cli.frame, &cli.frames) {
        (Some(n), _) => *n..=*n,
        (_, Some(r)) => r.clone(),
        (None, None) => 0..=u32::MAX,
    };
    let mut frames = Vec::new();
    let mut index = 0u64;
    let outline = fap_tools::frames::for_each_frame(path, form, None, &mut |f| {
        let k = index;
        index += 1;
        if k > u64::from(*range.end()) {
            return Ok(false);
        }
        if k >= u64::from(*range.start()) {
            frames.push(f);
            // One more than a run renders is enough for check_output to refuse.
            return Ok(frames.len() <= MAX_RENDERED_FRAMES);
        }
        Ok(true)
    })
    .map_err(|e| {
        let io = e
            .downcast_ref::<fap_format::fap::Error>()
            .is_some_and(|e| matches!(e, fap_format::fap::Error::Io(_)));
        if io {
            Failure::io(format!("{name}: {e}"))
        } else {
            Failure::invalid(format!("{name}:{e}"))
        }
    })?;
    if index == 0 {
        return Err(Failure::invalid(format!(
            "{name}: the stream has no frames"
        )));
    }
    if frames.is_empty() {
        return Err(Failure::invalid(format!(
            "{name}: frame {} is past the end (the stream has {index} frames)",
            range.start()
        )));
    }
    Ok((outline.header, *range.start(), frames))
}

/// Renders the chosen frames (`frames[0]` is frame `first` of the stream) into `out`.
fn render_frames(
    cli: &Cli,
    name: &str,
    fps: f64,
    first: u32,
    frames: &[Frame],
    out: &Path,
) -> Result<(), Failure> {
    let time = |k: usize| (f64::from(first) + k as f64) / fps;
    if !cli.plot.is_empty() {
        return plot(cli, frames, fps, out);
    }
    let kind = output_kind(cli, out)?;
    let (width, height) = cli.size.unwrap_or((512, 512));
    check_output(cli, kind, (width, height), frames.len())?;
    if let Some(a) = &cli.audio {
        check_audio(a, frames.len() as f64 / fps, fps, cli.quiet)?;
    }
    let mut scene = make_scene(cli)?;
    let look = make_look(cli, (width, height));
    if kind == Kind::Png {
        still(cli, &mut scene, &look, frames, time, out)?;
    } else if kind == Kind::Obj {
        pose(&mut scene, &frames[0], look.fill, out)?;
    } else {
        check_fps(name, fps)?;
        animate(cli, &mut scene, &look, (kind, fps), frames, time, out)?;
    }
    note_bad_vertices(cli, &scene);
    Ok(())
}

fn note_bad_vertices(cli: &Cli, scene: &Scene) {
    if scene.bad_vertices > 0 && !cli.quiet {
        eprintln!(
            "fap-view: note: {} vertex positions were not finite and were drawn at rest",
            scene.bad_vertices
        );
    }
}

/// Plays a whole stream in a window.
#[cfg(feature = "window")]
fn watch(cli: &Cli, name: &str, stream: &Stream) -> Result<(), Failure> {
    use fap_tools::window::{self, Clip, Sound, Window};
    if !cli.plot.is_empty() || cli.sheet.is_some() {
        return Err(Failure::io(
            "--plot and --sheet make a picture: give -o OUT.png",
        ));
    }
    let fps = stream.header.fps;
    let (first, frames) = chosen_frames(cli, stream, name)?;
    check_fps(name, fps)?;
    if let Some(a) = &cli.audio {
        check_audio(a, frames.len() as f64 / fps, fps, cli.quiet)?;
    }
    let mut scene = make_scene(cli)?;
    let size = cli.size.unwrap_or((512, 512));
    let mut win = Window::open(&format!("fap-view: {name}"), size).map_err(Failure::io)?;
    let clip = Clip {
        frames,
        fps,
        name,
        first,
    };
    let sound = match cli.audio.as_deref() {
        Some(a) => Some(Sound::new(a, wav_seconds(a)?, cli.quiet)),
        None => None,
    };
    let mut look = make_look(cli, size);
    window::play(&mut win, &clip, sound, cli.looping, |k, (w, h)| {
        look.width = w;
        look.height = h;
        scene.render(&frames[k], (f64::from(first) + k as f64) / fps, &look)
    })
    .map_err(Failure::Io)?;
    note_bad_vertices(cli, &scene);
    Ok(())
}

/// Shows a live stream in a window as it arrives.
#[cfg(feature = "window")]
fn watch_live(
    cli: &Cli,
    name: &str,
    reader: fap_format::fap::live::LiveReader<fap_tools::live_input::SendRead>,
) -> Result<(), Failure> {
    use fap_tools::window::{self, LiveMsg, Window};
    let mut scene = make_scene(cli)?;
    let size = cli.size.unwrap_or((512, 512));
    let mut win = Window::open(&format!("fap-view: {name} (live)"), size).map_err(Failure::io)?;
    let (tx, rx) = std::sync::mpsc::channel();
    let shown = name.to_owned();
    std::thread::spawn(move || {
        let mut reader = reader;
        while let Some(item) = reader.next() {
            let msg = match item {
                Ok(Item::Frame(f)) => LiveMsg::Frame(f, reader.fps().unwrap_or(25.0)),
                Ok(Item::Event(_)) => continue,
                Err(e) => LiveMsg::Error(format!("{shown}:{e}")),
            };
            let stop = matches!(msg, LiveMsg::Error(_));
            if tx.send(msg).is_err() || stop {
                return;
            }
        }
        let _ = tx.send(LiveMsg::End);
    });
    let mut look = make_look(cli, size);
    let error = window::play_live(&mut win, name, &rx, |f, t, (w, h)| {
        look.width = w;
        look.height = h;
        scene.render(f, t, &look)
    })
    .map_err(Failure::Io)?;
    note_bad_vertices(cli, &scene);
    match error {
        Some(e) => Err(Failure::invalid(e)),
        None => Ok(()),
    }
}

#[cfg(not(feature = "window"))]
fn watch(_: &Cli, _: &str, _: &Stream) -> Result<(), Failure> {
    Err(Failure::io(
        "this fap-view was built without its window (feature `window`): give -o OUT",
    ))
}

#[cfg(not(feature = "window"))]
fn watch_live(
    _: &Cli,
    _: &str,
    _: fap_format::fap::live::LiveReader<fap_tools::live_input::SendRead>,
) -> Result<(), Failure> {
    Err(Failure::io(
        "this fap-view was built without its window (feature `window`): record with --live OUT",
    ))
}

/// The next frame of a live stream (events skipped), or `None` at its end.
fn next_live_frame(
    reader: &mut fap_format::fap::live::LiveReader<fap_tools::live_input::SendRead>,
    name: &str,
) -> Result<Option<Frame>, Failure> {
    for item in reader.by_ref() {
        match item {
            Ok(Item::Frame(f)) => return Ok(Some(f)),
            Ok(Item::Event(_)) => {}
            Err(fap_format::fap::live::LiveError::Io(io)) => {
                return Err(Failure::io(format!("{name}: cannot read: {io}")));
            }
            Err(e) => return Err(Failure::invalid(format!("{name}:{e}"))),
        }
    }
    Ok(None)
}

/// Records a live stream into `out` as it arrives (complete when the stream ends).
fn record_live(
    cli: &Cli,
    name: &str,
    mut reader: fap_format::fap::live::LiveReader<fap_tools::live_input::SendRead>,
    out: &Path,
) -> Result<(), Failure> {
    let kind = Kind::of(out)
        .filter(|k| matches!(k, Kind::Y4m | Kind::Mp4 | Kind::Gif | Kind::Dir))
        .ok_or_else(|| {
            Failure::io(format!(
                "--live {}: a live recording is .y4m, .mp4, .gif or a folder",
                out.display()
            ))
        })?;
    let size = cli.size.unwrap_or((512, 512));
    let mut scene = make_scene(cli)?;
    let look = make_look(cli, size);
    // The frame rate is known from the second jsonl frame (or at once for xface-frames).
    let mut pending: Vec<Frame> = Vec::new();
    let mut ended = false;
    while pending.len() < 2 {
        match next_live_frame(&mut reader, name)? {
            Some(f) => pending.push(f),
            None => {
                ended = true;
                break;
            }
        }
    }
    if pending.is_empty() {
        return Err(Failure::invalid(format!(
            "{name}: the live stream has no frames"
        )));
    }
    let fps = reader
        .fps()
        .unwrap_or(fap_format::fap::live::XFACE_FRAMES_FPS);
    check_fps(name, fps)?;
    let mut file = match kind {
        Kind::Gif | Kind::Y4m => Some(Output::create(Some(out)).map_err(Failure::Io)?),
        _ => None,
    };
    let mut anim =
        Animation::start(kind, size, fps, 0, out, file.as_mut(), None).map_err(Failure::Io)?;
    let mut push = |f: &Frame, anim: &mut Animation<'_>| -> Result<(), Failure> {
        scene
            .render(f, f64::from(f.number) / fps, &look)
            .and_then(|pm| anim.push(&pm))
            .map_err(Failure::Io)
    };
    let mut result = pending.iter().try_for_each(|f| push(f, &mut anim));
    if result.is_ok() && !ended {
        result = (|| {
            while let Some(f) = next_live_frame(&mut reader, name)? {
                push(&f, &mut anim)?;
            }
            Ok(())
        })();
    }
    if let Err(e) = result {
        anim.abort();
        return Err(e);
    }
    anim.finish().map_err(Failure::Io)?;
    if let Some(f) = file {
        f.commit().map_err(Failure::Io)?;
    }
    note_bad_vertices(cli, &scene);
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    exit::run_main("fap-view", || {
        if cli.docs.handle(Cli::command)? {
            return Ok(exit::OK);
        }
        run(&cli).map(|()| exit::OK)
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
    fn pose_textures_get_files_of_their_own() {
        let files = texture_files(
            "pose",
            &[
                Some("front.tga"),
                None,
                Some("a/skin.tga"),
                Some("front.tga"),
                Some("b/skin.bmp"),
            ],
        );
        assert_eq!(
            files,
            vec![
                Some("pose_front.png".to_owned()),
                None,
                Some("pose_skin.png".to_owned()),
                Some("pose_front.png".to_owned()),
                Some("pose_skin_2.png".to_owned()),
            ]
        );
    }

    #[test]
    fn sizes_and_colours() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert!(parse_size("0x10").is_err());
        assert_eq!(parse_colour("ff8000"), Ok([255, 128, 0]));
        assert!(parse_colour("fff").is_err());
    }
}
