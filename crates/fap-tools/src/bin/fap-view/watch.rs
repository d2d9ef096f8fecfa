//! Playing a stream, or showing a live one, in a window.

#[cfg(feature = "window")]
use super::render::{check_audio, chosen_frames};
use super::*;

/// Plays a whole stream in a window.
#[cfg(feature = "window")]
pub(crate) fn watch(cli: &Cli, name: &str, stream: &Stream) -> Result<(), Failure> {
    use fap_tools::window::{self, Clip, Sound, Window};
    if cli.plotting() || cli.sheet.is_some() {
        return Err(Failure::usage(
            "--plot, --plot-dominance and --sheet make a picture: give -o OUT.png",
        ));
    }
    let fps = stream.header.fps;
    let (first, frames) = chosen_frames(cli, stream, name)?;
    check_fps(name, fps)?;
    let sound = match cli.audio.as_deref() {
        Some(a) => {
            let (length_s, warning) = check_audio(a, frames.len() as f64 / fps, fps, false)?;
            if let Some(w) = warning {
                eprintln!("{w}");
            }
            Some(Sound::new(a, length_s))
        }
        None => None,
    };
    let mut scene = make_scene(cli)?;
    let size = cli.size.unwrap_or((512, 512));
    let mut win = Window::open(&format!("fap-view: {name}"), size).map_err(Failure::io)?;
    let clip = Clip {
        frames,
        fps,
        name,
        first,
    };
    let mut look = make_look(cli, size);
    window::play(&mut win, &clip, sound, cli.looping, |k, (w, h)| {
        look.width = w;
        look.height = h;
        view::render(
            &mut scene,
            &frames[k],
            (f64::from(first) + k as f64) / fps,
            &look,
        )
    })
    .map_err(Failure::Io)?;
    note_bad_vertices(cli, &scene);
    Ok(())
}

/// Shows a live stream in a window as it arrives.
#[cfg(feature = "window")]
pub(crate) fn watch_live(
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
    // Numbers that jump or run backwards are shown as they come, and said when the window
    // closes (as a recording says them when it ends).
    let numbering = std::sync::Arc::new(std::sync::Mutex::new(
        fap_tools::live_input::Numbering::default(),
    ));
    let seen = std::sync::Arc::clone(&numbering);
    std::thread::spawn(move || {
        let mut reader = reader;
        while let Some(item) = reader.next() {
            let msg = match item {
                Ok(Item::Frame(f)) => {
                    if let Ok(mut n) = seen.lock() {
                        n.see(f.number);
                    }
                    LiveMsg::Frame(f, reader.fps().unwrap_or(25.0))
                }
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
        view::render(&mut scene, f, t, &look)
    })
    .map_err(Failure::Io)?;
    note_bad_vertices(cli, &scene);
    if let Some(w) = numbering
        .lock()
        .ok()
        .and_then(|n| n.warning(name, "shown one after the other"))
    {
        eprintln!("fap-view: {w}");
    }
    match error {
        Some(e) => Err(Failure::invalid(e)),
        None => Ok(()),
    }
}

#[cfg(not(feature = "window"))]
pub(crate) fn watch(_: &Cli, _: &str, _: &Stream) -> Result<(), Failure> {
    Err(Failure::usage(
        "this fap-view was built without its window (feature `window`): give -o OUT",
    ))
}

#[cfg(not(feature = "window"))]
pub(crate) fn watch_live(
    _: &Cli,
    _: &str,
    _: fap_format::fap::live::LiveReader<fap_tools::live_input::SendRead>,
) -> Result<(), Failure> {
    Err(Failure::usage(
        "this fap-view was built without its window (feature `window`): record with --live OUT",
    ))
}
