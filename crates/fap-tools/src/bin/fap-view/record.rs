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
    let mut push = |f: &Frame, anim: &mut Animation<'_>| -> Result<(), Failure> {
        view::render(&mut scene, f, f64::from(f.number) / fps, &look)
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
