//! `fap-view`: shows what a FAP stream does to a face — a still, a sheet, an animation,
//! a video with sound, or a plot of FAP curves — on the CPU, without a GPU.

use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory as _, Parser, ValueEnum};
use fap_face::deform::{DeformMode, DeformOptions, Falloff};
use fap_face::render::Scene;
use fap_face::{Face, LoadOptions};
use fap_format::FapId;
use fap_format::fap::live::Item;
use fap_format::fap::{Frame, Stream};
use fap_tools::cli::parse_frame_range;
use fap_tools::encode::{self, Animation, Kind};
use fap_tools::exit::Failure;
use fap_tools::live_input::Opened;
use fap_tools::manual::DocArgs;
use fap_tools::output::{OutputSink, write_atomic};
use fap_tools::plot;
use fap_tools::view::{self, Look, OverlayArg, ViewArg};
use fap_tools::{convert, exit};

mod glb;
mod glb_face;
mod record;
mod render;
mod watch;

use record::record_live;
#[cfg(test)]
use render::texture_files;
use render::{read_chosen, render_frames, render_to};
use watch::{watch, watch_live};

/// Render a FAP stream on a face (the built-in one unless --face is given).
///
/// Without -o, the stream plays in a window at its frame rate (keys: space pause, left and
/// right step, Home restart, l loop, q or Esc quit). A live stream (`fap-gen --stream`,
/// jsonl or xface-frames) is shown as it arrives, or recorded with --live.
///
/// OUT by extension: .png (one frame, or a sheet with --sheet), .gif and .apng (animation
/// at the stream's frame rate), .y4m, .mp4 (through ffmpeg, with --audio muxed in), .obj
/// (the frame's deformed meshes), .glb (the face as a glTF avatar with the stream baked
/// into its animation; with --face HEAD.glb, that head's own file with the stream as one
/// animation more), or a folder (numbered PNGs). With --plot, OUT is a PNG of
/// the chosen FAPs over time; with --plot-dominance, the paper's Fig. 6.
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
    #[arg(long, value_name = "OUT", conflicts_with_all = ["output", "plot", "plot_dominance", "sheet", "frame", "frames", "audio"])]
    live: Option<PathBuf>,

    /// Threads rendering an animation (default: every core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=256))]
    jobs: Option<u16>,

    /// In the window, start with loop on (`l` toggles it).
    #[arg(long = "loop", conflicts_with_all = ["output", "live"])]
    looping: bool,

    /// A face definition (.fdp) with its meshes, or a glTF head (.glb) with morph targets
    /// named for ARKit, Oculus visemes or VRM; default: the built-in face.
    #[arg(long, value_name = "FACE")]
    face: Option<PathBuf>,

    /// Write the face as OUT.glb, or the built-in face into the folder OUT.
    ///
    /// OUT.glb is a glTF 2.0 avatar of the --face (default: the built-in one): its meshes,
    /// materials and PNG textures, eye and head nodes at their pivots, and morph targets
    /// named for the 52 ARKit shapes and the 15 Oculus visemes (see --morphs). Any other
    /// OUT is a folder that gets builtin.fdp + builtin.obj (+ .mtl, textures).
    #[arg(long, value_name = "OUT")]
    export_face: Option<PathBuf>,

    /// The morph targets of a GLB: `rig` (ARKit and Oculus, the default of
    /// --export-face) or `fap` (those and one per translational FAP, which a baked
    /// -o OUT.glb always has).
    #[arg(long, value_enum, value_name = "SET")]
    morphs: Option<MorphsArg>,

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

    /// Anti-aliasing: render each picture at N times its size and average it down (1 to
    /// 4; 1 is none). Default 2 for a PNG picture or sheet, 1 for animations, frame
    /// folders and the window, where speed counts. Lowered where the rendered size would
    /// pass 8192
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4))]
    supersample: Option<u32>,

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

    /// Draw the paper's Fig. 6 from this trace (written by `fap-gen --trace` with the
    /// stream): each segment's dominance for the first --plot FAP (default 3, open_jaw)
    /// above, the blended values of the --plot FAPs below.
    #[arg(long, value_name = "TRACE.json", conflicts_with_all = ["sheet", "frame"])]
    plot_dominance: Option<PathBuf>,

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

/// `--morphs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MorphsArg {
    /// The 52 ARKit shapes and the 15 Oculus visemes.
    Rig,
    /// Those, and one target per translational FAP.
    Fap,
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

impl Cli {
    /// `--plot` or `--plot-dominance`: a plot, not the face.
    fn plotting(&self) -> bool {
        !self.plot.is_empty() || self.plot_dominance.is_some()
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
    if let Some(p) = cli.face.as_deref().filter(|p| glb::is_gltf(p)) {
        return Err(Failure::usage(format!(
            "{}: a glTF head is its own avatar: --export-face takes a face definition (.fdp) or the built-in face",
            p.display()
        )));
    }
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
    // Shown with -q too: it hides progress only.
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
    Ok(face)
}

fn export(dir: &Path) -> Result<(), Failure> {
    let parts = fap_face::builtin::parts()
        .map_err(|e| Failure::invalid(format!("the built-in face: {e}")))?;
    let made = !dir.exists();
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::io(format!("cannot create {}: {e}", dir.display())))?;
    let written = export_files(dir, &parts);
    if written.is_err() && made {
        // Nothing was renamed into it: the folder this run made goes too.
        let _ = std::fs::remove_dir(dir);
    }
    written
}

/// The files of `--export-face`, all or nothing.
fn export_files(dir: &Path, parts: &fap_face::builtin::BuiltinParts) -> Result<(), Failure> {
    let obj = fap_face::export::obj(&parts.meshes, "builtin.mtl");
    let mtl = fap_face::export::mtl(&parts.meshes);
    // All or nothing: the textures and the .mtl before the .obj and .fdp that name them.
    let mut set = fap_tools::output::FileSet::new();
    for (m, t) in parts.meshes.iter().zip(&parts.textures) {
        if let (Some(name), Some(t)) = (&m.texture, t) {
            let png = fap_face::export::png(t)
                .map_err(|e| Failure::io(format!("cannot encode {name}: {e}")))?;
            set.add(&dir.join(name), &png).map_err(Failure::Io)?;
        }
    }
    set.add(&dir.join("builtin.mtl"), mtl.as_bytes())
        .map_err(Failure::Io)?;
    set.add(&dir.join("builtin.obj"), obj.as_bytes())
        .map_err(Failure::Io)?;
    set.add(&dir.join("builtin.fdp"), parts.fdp.as_bytes())
        .map_err(Failure::Io)?;
    set.commit().map_err(Failure::Io)
}

/// The deformation `--deform` and `--xface-falloff` choose.
fn deform_options(cli: &Cli) -> DeformOptions {
    // Xface's player uses its raised cosine everywhere: `--deform xface` is that player.
    let falloff = if cli.xface_falloff || cli.deform == DeformArg::Xface {
        Falloff::Xface
    } else {
        Falloff::Paper
    };
    DeformOptions::default()
        .falloff(falloff)
        .mode(cli.deform.into())
}

/// The face with the deformation `--deform` and `--xface-falloff` choose, or a glTF head
/// driven by its morph targets.
fn make_scene(cli: &Cli) -> Result<Scene, Failure> {
    if let Some(p) = cli.face.as_deref().filter(|p| glb::is_gltf(p)) {
        return glb_face::scene(p).map(|s| s.with_fill(!cli.no_fill));
    }
    Scene::new(load_face(cli)?, deform_options(cli))
        .map(|s| s.with_fill(!cli.no_fill))
        .map_err(|e| Failure::Invalid(e.into()))
}

fn make_look(cli: &Cli, (width, height): (u32, u32)) -> Look {
    Look {
        width,
        height,
        view: cli.view,
        overlays: cli.overlay.clone(),
        background: cli.background,
        supersample: cli.supersample.unwrap_or(1),
    }
}

fn check_fps(name: &str, fps: f64) -> Result<(), Failure> {
    fap_format::FrameRate::new(fps).map(drop).map_err(|e| {
        Failure::invalid(format!(
            "{name}: {e} (the rates played and encoded; fap-convert --fps changes it)"
        ))
    })
}

fn run(cli: &Cli) -> Result<(), Failure> {
    for p in [&cli.input, &cli.face, &cli.plot_dominance, &cli.audio]
        .into_iter()
        .flatten()
    {
        fap_tools::output::protect_input(p);
    }
    let glb_out = [&cli.export_face, &cli.output]
        .into_iter()
        .flatten()
        .any(|p| glb::is_glb(p));
    if cli.morphs.is_some() && !glb_out {
        return Err(Failure::usage(
            "--morphs chooses the targets of a GLB: give --export-face OUT.glb or -o OUT.glb",
        ));
    }
    if let Some(out) = &cli.export_face {
        if glb::is_glb(out) {
            glb::export_glb(cli, out)?;
        } else {
            export(out)?;
        }
        if cli.input.is_none() {
            return Ok(());
        }
    }
    let Some(input_path) = &cli.input else {
        return Err(Failure::usage(
            "give a FAP stream to render (or --export-face OUT)",
        ));
    };
    if cli.to.is_some() && cli.output.is_none() {
        return Err(Failure::usage("--to says the form of -o OUT: give -o too"));
    }
    // Some frames of a file: read only as far as they go, in constant memory.
    if let Some(out) = &cli.output
        && (cli.frame.is_some() || cli.frames.is_some())
        && cli.live.is_none()
        && let Some(form) = fap_tools::frames::frame_by_frame_form(input_path)
        && !fap_tools::live_input::is_live_file(input_path)
    {
        let name = input_path.display().to_string();
        let (header, first, frames) = read_chosen(cli, input_path, form, &name)?;
        return render_frames(cli, &name, header.fps, first, &frames, out);
    }
    match fap_tools::live_input::open(input_path, MAX_INPUT_BYTES).map_err(Failure::Io)? {
        Opened::Live { name, reader } => {
            if cli.output.is_some() || cli.plotting() || cli.sheet.is_some() {
                return Err(Failure::usage(format!(
                    "{name} is a live stream ({}): record it with --live OUT, or leave out -o to watch it",
                    reader.format().map_or("live", |f| f.name())
                )));
            }
            if cli.frame.is_some() || cli.frames.is_some() {
                return Err(Failure::usage(format!(
                    "{name} is a live stream: --frame and --frames choose frames of a whole stream"
                )));
            }
            match &cli.live {
                Some(out) => record_live(cli, &name, reader, out),
                None => watch_live(cli, &name, reader),
            }
        }
        Opened::Whole { name, bytes } => {
            let read = convert::read_input_at(input_path, &bytes, None);
            if cli.live.is_some() {
                // Only what is a whole stream is called one: anything else is invalid
                // content, as it is with -o.
                return Err(match read {
                    Ok(_) => Failure::usage(format!(
                        "--live records a live stream (fap-gen --stream); {name} is a whole stream: give -o OUT"
                    )),
                    Err(e) => Failure::invalid(format!(
                        "{name}: neither a live stream (jsonl or xface-frames) nor a whole one:{e}"
                    )),
                });
            }
            let mut stream = read.map_err(|e| {
                let io = e
                    .downcast_ref::<convert::FbaInputError>()
                    .is_some_and(convert::FbaInputError::is_io);
                if io {
                    Failure::io(format!("{name}:{e}"))
                } else {
                    Failure::invalid(format!("{name}:{e}"))
                }
            })?;
            in_order(&name, &mut stream);
            match &cli.output {
                Some(out) => render_to(cli, &name, &stream, out),
                None => watch(cli, &name, &stream),
            }
        }
    }
}

/// Frames are shown one after the other at the stream's rate: frames out of order are put
/// in order of number, and gaps between numbers (which play as if closed up) are said.
fn in_order(name: &str, stream: &mut Stream) {
    let frames = &mut stream.frames;
    if frames.windows(2).any(|w| w[1].number < w[0].number) {
        frames.sort_by_key(|f| f.number);
        eprintln!(
            "fap-view: {name}: warning: the frames are not in order of number; they are shown in that order"
        );
    }
    let gaps: Vec<(u32, u32)> = frames
        .windows(2)
        .filter(|w| w[1].number > w[0].number.saturating_add(1))
        .map(|w| (w[0].number, w[1].number))
        .collect();
    if let Some((a, b)) = gaps.first() {
        let missing: u64 = gaps.iter().map(|(a, b)| u64::from(b - a - 1)).sum();
        eprintln!(
            "fap-view: {name}: warning: {} gap(s) in the frame numbers ({missing} frames missing, the first from {a} to {b}) are shown as if closed up; fap-convert fills them with empty frames",
            gaps.len()
        );
    }
}

fn note_bad_vertices(cli: &Cli, scene: &Scene) {
    if scene.bad_vertices > 0 && !cli.quiet {
        eprintln!(
            "fap-view: note: {} vertex positions were not finite and were drawn at rest",
            scene.bad_vertices
        );
    }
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
