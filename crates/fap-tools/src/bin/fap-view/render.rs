//! Rendering a whole stream, or the frames chosen from it, into a file or standard output.

use super::*;
use fap_tools::ordered_parallel;
use fap_tools::output::FileSet;

/// The kind of output `out` is: `--to`, or its extension.
pub(crate) fn output_kind(cli: &Cli, out: &Path) -> Result<Kind, Failure> {
    let stdout = out.as_os_str() == "-";
    let kind = match cli.to {
        Some(ToArg::Png) => Kind::Png,
        Some(ToArg::Gif) => Kind::Gif,
        Some(ToArg::Apng) => Kind::Apng,
        Some(ToArg::Y4m) => Kind::Y4m,
        Some(ToArg::Mp4) => Kind::Mp4,
        None if stdout => {
            return Err(Failure::usage(
                "-o - writes standard output: say in what form with --to png, gif, apng or y4m",
            ));
        }
        None => Kind::of(out).ok_or_else(|| {
            Failure::usage(format!(
                "{}: unknown output kind (use .png, .gif, .apng, .y4m, .mp4, .obj, .glb or a folder)",
                out.display()
            ))
        })?,
    };
    if !stdout
        && out.extension().is_some()
        && let Some(named) = Kind::of(out)
        && named != kind
    {
        return Err(Failure::usage(format!(
            "-o {} names another form than --to: make them agree",
            out.display()
        )));
    }
    if stdout && !matches!(kind, Kind::Png | Kind::Gif | Kind::Apng | Kind::Y4m) {
        return Err(Failure::usage(
            "an MP4 needs a file: give -o FILE.mp4, or pipe --to y4m into an encoder",
        ));
    }
    Ok(kind)
}

/// A progress bar on standard error when it is a terminal and not `--quiet`; hidden
/// otherwise (piped, redirected, or one frame).
pub(crate) fn progress_bar(total: usize, quiet: bool) -> indicatif::ProgressBar {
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
pub(crate) fn chosen_frames<'s>(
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

/// `--plot` and `--plot-dominance`: the chosen FAPs over the chosen frames (and the
/// trace's dominance functions), as a PNG.
pub(crate) fn plot(cli: &Cli, frames: &[Frame], fps: f64, out: &Path) -> Result<(), Failure> {
    let to_png = match cli.to {
        Some(to) => to == ToArg::Png,
        None => out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png")),
    };
    if !to_png {
        return Err(Failure::usage(format!(
            "a plot is a PNG: give -o a .png path, not {}",
            out.display()
        )));
    }
    let mut faps: Vec<FapId> = Vec::new();
    for &n in &cli.plot {
        let fap = FapId::new(n).filter(|f| f.number() >= 3).ok_or_else(|| {
            Failure::usage(format!("--plot {n}: not a low-level FAP number (3 to 68)"))
        })?;
        // Each FAP once, in the order first given (at most the 66 there are).
        if !faps.contains(&fap) {
            faps.push(fap);
        }
    }
    let curves = |faps| plot::Curves { frames, fps, faps };
    let pm = match &cli.plot_dominance {
        None => {
            let (w, h) = cli.size.unwrap_or((900, 360));
            plot::fap_curves(&curves(&faps), w, h).map_err(Failure::Io)?
        }
        Some(path) => {
            let trace = read_trace(path)?;
            if faps.is_empty() {
                faps.push(FapId::OPEN_JAW);
            }
            if !plot::same_rate(trace.fps, fps) {
                return Err(Failure::invalid(format!(
                    "{}: the trace is for {} fps and the stream is {fps} fps: they are not from one run",
                    path.display(),
                    trace.fps
                )));
            }
            let (w, h) = cli.size.unwrap_or((900, 640));
            plot::dominance_figure(&curves(&faps), &trace, w, h).map_err(Failure::Io)?
        }
    };
    let png = encode::png(&pm).map_err(Failure::Io)?;
    write_atomic(out, &png).map_err(Failure::Io)
}

/// The largest trace `--plot-dominance` reads.
const MAX_TRACE_BYTES: u64 = 256 << 20;

/// Reads a `fap-gen --trace` file; what is not one is reported with its line and column.
fn read_trace(path: &Path) -> Result<fap_blend::Trace, Failure> {
    let name = path.display();
    let file = std::fs::File::open(path).map_err(|e| Failure::io(format!("{name}: {e}")))?;
    let mut text = String::new();
    let read = std::io::Read::read_to_string(
        &mut std::io::Read::take(file, MAX_TRACE_BYTES + 1),
        &mut text,
    );
    match read {
        Ok(n) if n as u64 > MAX_TRACE_BYTES => {
            return Err(Failure::invalid(format!(
                "{name}: a trace larger than {} MiB is not read",
                MAX_TRACE_BYTES >> 20
            )));
        }
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            return Err(Failure::invalid(format!(
                "{name}: not a trace from fap-gen --trace (not UTF-8 text)"
            )));
        }
        Err(e) => return Err(Failure::io(format!("{name}: {e}"))),
    }
    serde_json::from_str(&text).map_err(|e| {
        let full = e.to_string();
        let what = full
            .strip_suffix(&format!(" at line {} column {}", e.line(), e.column()))
            .unwrap_or(&full);
        Failure::invalid(format!(
            "{name}:{}:{}: not a trace from fap-gen --trace: {what}",
            e.line(),
            e.column()
        ))
    })
}

/// Checks the `--audio` file with hound before it is muxed (`muxed`) or played beside the
/// window; returns its length and, when its length and the video's differ by more than a
/// frame, the warning that says what happens to the difference there (the MP4 lasts as
/// long as the video: a longer sound is cut at the last frame, a shorter one leaves the
/// video's end silent). The caller prints it once the MP4 is written (it describes that
/// file), or at once for the window.
pub(crate) fn check_audio(
    path: &Path,
    video_s: f64,
    fps: f64,
    muxed: bool,
) -> Result<(f64, Option<String>), Failure> {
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
    // The header's length is data: the samples must be in the file.
    let claimed = u64::from(reader.duration())
        * u64::from(spec.channels)
        * u64::from(spec.bits_per_sample).div_ceil(8);
    let file_bytes = std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
    if claimed > file_bytes {
        return Err(Failure::invalid(format!(
            "{}: the WAV's data chunk claims {claimed} bytes of samples, but the file has {file_bytes} bytes in all",
            path.display()
        )));
    }
    let audio_s = f64::from(reader.duration()) / f64::from(spec.sample_rate);
    let gap = audio_s - video_s;
    // A warning, shown with -q too (it hides progress only).
    let mut warning = None;
    if gap.abs() > 1.0 / fps {
        // The MP4 (ffmpeg -t, the video's length) keeps every frame; the window plays both
        // from the start and cuts nothing.
        let cut = match (muxed, gap > 0.0) {
            (true, true) => format!(
                "the MP4 lasts as long as the video, and the audio's last {gap:.2} s is cut"
            ),
            (true, false) => format!(
                "the MP4 keeps all of the video, and its last {:.2} s is silent",
                -gap
            ),
            (false, true) => format!("the sound goes on {gap:.2} s after the last frame"),
            (false, false) => format!("the last {:.2} s of the video is silent", -gap),
        };
        warning = Some(format!(
            "fap-view: warning: {} lasts {audio_s:.2} s and the video {video_s:.2} s; {cut}",
            path.display()
        ));
    }
    Ok((audio_s, warning))
}

/// The flags that only some outputs take, checked before anything is rendered.
pub(crate) fn check_output(
    cli: &Cli,
    kind: Kind,
    (width, height): (u32, u32),
    frames: usize,
) -> Result<(), Failure> {
    if let Some((cols, rows)) = cli.sheet {
        if kind != Kind::Png {
            return Err(Failure::usage("--sheet makes one image: use a .png output"));
        }
        let area = u64::from(width * cols) * u64::from(height * rows);
        if area > MAX_SHEET_AREA {
            return Err(Failure::usage(format!(
                "a {cols}x{rows} sheet of {width}x{height} images is {} pixels, more than one sheet holds ({MAX_SHEET_AREA}, 8192x8192): use smaller images or fewer tiles",
                area
            )));
        }
        if width * cols > MAX_SHEET_PIXELS || height * rows > MAX_SHEET_PIXELS {
            return Err(Failure::usage(format!(
                "a {cols}x{rows} sheet of {width}x{height} images is larger than {MAX_SHEET_PIXELS} pixels a side"
            )));
        }
    }
    if kind == Kind::Obj && (!cli.overlay.is_empty() || cli.size.is_some()) {
        return Err(Failure::usage(
            "an .obj output is a pose, not a picture: --overlay and --size do not apply",
        ));
    }
    if cli.audio.is_some() && kind != Kind::Mp4 {
        return Err(Failure::usage("--audio needs .mp4 output"));
    }
    if frames > MAX_RENDERED_FRAMES {
        return Err(Failure::usage(format!(
            "{frames} frames is more than one run renders ({MAX_RENDERED_FRAMES}); use --frames"
        )));
    }
    Ok(())
}

/// An `.obj`: the first chosen frame's deformed meshes, with `<stem>.mtl` and the face's
/// textures as PNG beside it, all or nothing ([`FileSet`]; the `.obj` renamed last, so
/// that it never names files that are not there). Texture coordinates as OBJ means them (t = 0 at the
/// image's bottom), for Blender and other modellers.
pub(crate) fn pose(scene: &mut Scene, frame: &Frame, out: &Path) -> Result<(), Failure> {
    let dir = out.parent().unwrap_or(Path::new(""));
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| Failure::usage(format!("{}: not a usable file name", out.display())))?;
    let mut meshes = scene.posed_meshes(frame);
    // Named but not decoded: the material keeps its colour only.
    let decoded: Vec<Option<&str>> = meshes
        .iter()
        .zip(&scene.face().textures)
        .map(|(m, t)| t.as_ref().and(m.texture.as_deref()))
        .collect();
    let files = texture_files(stem, &decoded);
    let mut set = FileSet::new();
    let mut written: Vec<&str> = Vec::new();
    for ((m, t), file) in meshes.iter_mut().zip(&scene.face().textures).zip(&files) {
        m.texture = None;
        let (Some(t), Some(file)) = (t, file) else {
            continue;
        };
        if !written.contains(&file.as_str()) {
            let png = fap_face::export::png(t)
                .map_err(|e| Failure::io(format!("cannot encode {file}: {e}")))?;
            set.add(&dir.join(file), &png).map_err(Failure::Io)?;
            written.push(file);
        }
        m.texture = Some(file.clone());
    }
    let mtl_name = format!("{stem}.mtl");
    let mtl = fap_face::export::mtl(&meshes);
    set.add(&dir.join(&mtl_name), mtl.as_bytes())
        .map_err(Failure::Io)?;
    let obj = fap_face::export::obj_with(&meshes, &mtl_name, fap_face::export::UvOrigin::Bottom);
    set.add(out, obj.as_bytes()).map_err(Failure::Io)?;
    set.commit().map_err(Failure::Io)
}

/// The PNG file each texture of a pose export goes to: `<stem>_<texture stem>.png`, so that
/// an export writes only files named after its own output, and two poses in one folder
/// do not share files; textures that are the same file share one PNG, and different files
/// with one stem (`a/skin.tga`, `b/skin.bmp`) get `_2`, `_3`, ...
pub(crate) fn texture_files(stem: &str, textures: &[Option<&str>]) -> Vec<Option<String>> {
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
pub(crate) fn still(
    cli: &Cli,
    scene: &mut Scene,
    look: &Look,
    frames: &[Frame],
    time: impl Fn(usize) -> f64 + Sync,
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
                tiles.push(view::render(scene, &frames[i], time(i), look).map_err(Failure::Io)?);
                bar.inc(1);
            }
            bar.finish_and_clear();
            view::sheet(&tiles, cols, rows, cli.background).map_err(Failure::Io)?
        }
        None => view::render(scene, &frames[0], time(0), look).map_err(Failure::Io)?,
    };
    let png = encode::png(&pm).map_err(Failure::Io)?;
    write_atomic(out, &png).map_err(Failure::Io)
}

/// An animation (GIF, APNG, Y4M, MP4) or a folder of PNGs, all or nothing.
pub(crate) fn animate(
    cli: &Cli,
    scene: &mut Scene,
    look: &Look,
    (kind, fps): (Kind, f64),
    frames: &[Frame],
    time: impl Fn(usize) -> f64 + Sync,
    out: &Path,
) -> Result<(), Failure> {
    let mut file = match kind {
        Kind::Gif | Kind::Apng | Kind::Y4m => {
            Some(OutputSink::create(Some(out)).map_err(Failure::Io)?)
        }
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
    let jobs = ordered_parallel::threads(cli.jobs).min(frames.len().max(1));
    let result = if jobs <= 1 {
        frames.iter().enumerate().try_for_each(|(k, f)| {
            view::render(scene, f, time(k), look).and_then(|pm| anim.push(&pm))?;
            bar.inc(1);
            Ok(())
        })
    } else {
        render_parallel(scene, look, frames, &time, jobs, &mut |pm| {
            anim.push(pm)?;
            bar.inc(1);
            Ok(())
        })
    };
    if let Err(e) = result {
        anim.abort();
        return Err(Failure::Io(e));
    }
    bar.finish_and_clear();
    anim.finish().map_err(Failure::Io)?;
    match file {
        Some(f) => f.commit().map_err(Failure::Io),
        None => Ok(()),
    }
}

/// Renders `frames` on `jobs` threads, each with its own copy of the scene, and hands the
/// pictures to `push` in order on this thread ([`ordered_parallel`]: at most a few frames a
/// thread are in flight, so memory does not grow with the stream).
fn render_parallel(
    scene: &mut Scene,
    look: &Look,
    frames: &[Frame],
    time: &(dyn Fn(usize) -> f64 + Sync),
    jobs: usize,
    push: &mut dyn FnMut(&tiny_skia::Pixmap) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let mut scenes: Vec<Scene> = (0..jobs).map(|_| scene.worker()).collect();
    let result = ordered_parallel::run(
        "fap-view-render",
        &mut scenes,
        |scene, k: usize| view::render(scene, &frames[k], time(k), look),
        |picture| push(&picture),
        |mut submitter| (0..frames.len()).try_for_each(|k| submitter.submit(k)),
    );
    for s in scenes {
        scene.bad_vertices += s.bad_vertices;
    }
    match result {
        Ok(()) => Ok(()),
        Err(ordered_parallel::RunError::Work(e)) => Err(e),
        Err(ordered_parallel::RunError::Produce(stopped)) => Err(stopped.into()),
    }
}

/// Renders a whole stream into `out`.
pub(crate) fn render_to(cli: &Cli, name: &str, stream: &Stream, out: &Path) -> Result<(), Failure> {
    let (first, frames) = chosen_frames(cli, stream, name)?;
    render_frames(cli, name, stream.header.fps, first, frames, out)
}

/// The frames `--frame`/`--frames` choose from a file read a frame at a time: only those
/// are kept, and reading stops after the last (the whole file is read only to count its
/// frames when the choice starts past its end). Returns the header, the index of the first
/// frame, and the frames.
pub(crate) fn read_chosen(
    cli: &Cli,
    path: &Path,
    form: fap_format::StreamFormat,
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
            .is_some_and(|e| matches!(e, fap_format::fap::Error::Io(_)))
            || e.downcast_ref::<fap_tools::convert::FbaInputError>()
                .is_some_and(fap_tools::convert::FbaInputError::is_io);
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
pub(crate) fn render_frames(
    cli: &Cli,
    name: &str,
    fps: f64,
    first: u32,
    frames: &[Frame],
    out: &Path,
) -> Result<(), Failure> {
    let time = |k: usize| (f64::from(first) + k as f64) / fps;
    if cli.plotting() {
        return plot(cli, frames, fps, out);
    }
    if super::glb::is_glb(out) {
        return super::glb::bake(cli, name, fps, first, frames, out);
    }
    let kind = output_kind(cli, out)?;
    let (width, height) = cli.size.unwrap_or((512, 512));
    check_output(cli, kind, (width, height), frames.len())?;
    let audio_warning = match &cli.audio {
        Some(a) => check_audio(a, frames.len() as f64 / fps, fps, true)?.1,
        None => None,
    };
    let mut scene = make_scene(cli)?;
    let mut look = make_look(cli, (width, height));
    if kind == Kind::Png {
        look.supersample = cli.supersample.unwrap_or(2);
        still(cli, &mut scene, &look, frames, time, out)?;
    } else if kind == Kind::Obj {
        pose(&mut scene, &frames[0], out)?;
    } else {
        check_fps(name, fps)?;
        animate(cli, &mut scene, &look, (kind, fps), frames, time, out)?;
    }
    if let Some(w) = audio_warning {
        eprintln!("{w}");
    }
    note_bad_vertices(cli, &scene);
    Ok(())
}
