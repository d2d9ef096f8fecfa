//! Recording a live stream as it arrives (`--live OUT`).

use super::*;

/// The next frame of a live stream (events skipped), or `None` at its end.
pub(crate) fn next_live_frame(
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
pub(crate) fn record_live(
    cli: &Cli,
    name: &str,
    mut reader: fap_format::fap::live::LiveReader<fap_tools::live_input::SendRead>,
    out: &Path,
) -> Result<(), Failure> {
    let kind = Kind::of(out)
        .filter(|k| matches!(k, Kind::Y4m | Kind::Mp4 | Kind::Gif | Kind::Dir))
        .ok_or_else(|| {
            Failure::usage(format!(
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
        Kind::Gif | Kind::Y4m => Some(OutputSink::create(Some(out)).map_err(Failure::Io)?),
        _ => None,
    };
    let mut anim =
        Animation::start(kind, size, fps, 0, out, file.as_mut(), None).map_err(Failure::Io)?;
    // Frames are recorded one after the other: a number that jumps or runs backwards is
    // counted and said at the end.
    let mut numbering = fap_tools::live_input::Numbering::default();
    let mut push = |f: &Frame, anim: &mut Animation<'_>| -> Result<(), Failure> {
        numbering.see(f.number);
        view::render(&mut scene, f, f64::from(f.number) / fps, &look)
            .and_then(|pm| anim.push(&pm))
            .map_err(Failure::Io)
    };
    let mut result = pending.iter().try_for_each(|f| push(f, &mut anim));
    let mut recorded = pending.len();
    // A line that is not valid (often the last, cut off by a producer that died in the
    // middle of writing it) ends the recording there: what came before it is kept.
    let mut bad_line = None;
    if result.is_ok() && !ended {
        result = (|| {
            loop {
                match next_live_frame(&mut reader, name) {
                    Ok(Some(f)) => push(&f, &mut anim)?,
                    Ok(None) => return Ok(()),
                    Err(Failure::Invalid(e)) => {
                        bad_line = Some(e);
                        return Ok(());
                    }
                    Err(e) => return Err(e),
                }
                recorded += 1;
            }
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
    if let Some(w) = numbering.warning(name, "recorded one after the other") {
        eprintln!("fap-view: {w}");
    }
    match bad_line {
        Some(e) => Err(Failure::invalid(format!(
            "{e:#}; the recording ends before it: {} holds the {recorded} frames that came first",
            out.display()
        ))),
        None => Ok(()),
    }
}
