//! `fap-view`'s window: a stream played in real time, or a live stream shown as it arrives,
//! drawn by the CPU renderer into a window (X11 or Wayland through minifb; no GPU).
//!
//! Keys: space pauses and resumes, ← and → step one frame, Home restarts, `l` toggles
//! loop, `q` or Esc quits. The title shows the frame number and time. A resized window is
//! rendered at its new size. When rendering falls behind the clock, the frames in between
//! are skipped, never queued.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, TryRecvError};
use std::time::{Duration, Instant};

use fap_format::fap::Frame;
use minifb::{InputCallback, Key, WindowOptions};
use std::cell::RefCell;
use std::rc::Rc;
use tiny_skia::Pixmap;

/// The window cannot be opened.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    /// Neither `DISPLAY` nor `WAYLAND_DISPLAY` is set.
    #[error(
        "no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); give -o OUT to render to a file (.png, .gif, .mp4, ...)"
    )]
    NoDisplay,
    /// The display refused.
    #[error("cannot open a window: {0}; give -o OUT to render to a file instead")]
    Open(String),
    /// Drawing failed.
    #[error("cannot draw in the window: {0}")]
    Draw(String),
}

/// Whether a display is named in the environment.
pub(crate) fn display_available() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

/// What a key asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyCommand {
    /// Space.
    TogglePause,
    /// ← (−1) or → (+1).
    Step(i64),
    /// Home.
    Restart,
    /// `l`.
    ToggleLoop,
    /// `q` or Esc.
    Quit,
}

/// The command of a key, if it has one.
pub fn command(key: Key) -> Option<KeyCommand> {
    Some(match key {
        Key::Space => KeyCommand::TogglePause,
        Key::Left => KeyCommand::Step(-1),
        Key::Right => KeyCommand::Step(1),
        Key::Home => KeyCommand::Restart,
        Key::L => KeyCommand::ToggleLoop,
        Key::Q | Key::Escape => KeyCommand::Quit,
        _ => return None,
    })
}

/// Every key press, in order: a press and its release that arrive between two updates
/// (a quick tap, or a tap while a frame is being drawn) still count.
#[derive(Clone, Default)]
struct Presses(Rc<RefCell<Vec<Key>>>);

impl InputCallback for Presses {
    fn add_char(&mut self, _: u32) {}

    fn set_key_state(&mut self, key: Key, down: bool) {
        if down {
            self.0.borrow_mut().push(key);
        }
    }
}

/// An open window.
pub struct Window {
    inner: minifb::Window,
    buf: Vec<u32>,
    presses: Presses,
}

impl Window {
    /// Opens a resizable window of `width × height`.
    ///
    /// # Errors
    /// No display, or the display refuses.
    pub fn open(title: &str, (width, height): (u32, u32)) -> Result<Window, WindowError> {
        if !display_available() {
            return Err(WindowError::NoDisplay);
        }
        let opts = WindowOptions {
            resize: true,
            ..WindowOptions::default()
        };
        let mut inner = minifb::Window::new(title, width as usize, height as usize, opts)
            .map_err(|e| WindowError::Open(e.to_string()))?;
        let presses = Presses::default();
        inner.set_input_callback(Box::new(presses.clone()));
        Ok(Window {
            inner,
            buf: Vec::new(),
            presses,
        })
    }

    /// Whether the window is still open (not closed by its close button).
    pub(crate) fn is_open(&self) -> bool {
        self.inner.is_open()
    }

    /// The drawable size now, at least 1 × 1.
    pub fn size(&self) -> (u32, u32) {
        let (w, h) = self.inner.get_size();
        (w.clamp(1, 8192) as u32, h.clamp(1, 8192) as u32)
    }

    /// Shows a picture (and handles the window's events).
    ///
    /// # Errors
    /// The display fails.
    pub(crate) fn show(&mut self, p: &Pixmap) -> Result<(), WindowError> {
        self.buf.clear();
        self.buf.extend(p.pixels().iter().map(|c| {
            let c = c.demultiply();
            (u32::from(c.red()) << 16) | (u32::from(c.green()) << 8) | u32::from(c.blue())
        }));
        self.inner
            .update_with_buffer(&self.buf, p.width() as usize, p.height() as usize)
            .map_err(|e| WindowError::Draw(e.to_string()))
    }

    /// Handles the window's events without drawing.
    pub(crate) fn idle(&mut self) {
        self.inner.update();
    }

    /// The commands of the keys pressed since the last call (auto-repeat included).
    pub fn commands(&self) -> Vec<KeyCommand> {
        self.presses
            .0
            .borrow_mut()
            .drain(..)
            .filter_map(command)
            .collect()
    }

    /// Sets the title.
    pub(crate) fn set_title(&mut self, title: &str) {
        self.inner.set_title(title);
    }
}

/// Sound played beside the window, by `ffplay` (Debian package `ffmpeg`) as a separate
/// process, restarted at the right offset after a pause or a step. Without `ffplay`, or
/// when it cannot play (no audio device), a warning is printed and the window plays
/// silent.
pub struct Sound {
    wav: PathBuf,
    /// The sound's length, seconds.
    length_s: f64,
    child: Option<Child>,
    /// When the player was started, and from where in the sound.
    started: Option<(Instant, f64)>,
    disabled: bool,
}

impl Sound {
    /// Sound from `wav`, `length_s` seconds long.
    pub fn new(wav: &Path, length_s: f64) -> Sound {
        Sound {
            wav: wav.to_path_buf(),
            length_s,
            child: None,
            started: None,
            disabled: false,
        }
    }

    fn warn(&mut self, why: &str) {
        // A warning is shown with -q too (it hides progress only).
        eprintln!("fap-view: warning: {why}; playing silent");
        self.disabled = true;
    }

    /// Plays from `at_s` seconds.
    pub(crate) fn play_from(&mut self, at_s: f64) {
        self.stop();
        if self.disabled {
            return;
        }
        let spawned = Command::new("ffplay")
            .args(["-nodisp", "-autoexit", "-loglevel", "error", "-ss"])
            .arg(format!("{:.3}", at_s.max(0.0)))
            .arg(&self.wav)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn();
        match spawned {
            Ok(c) => {
                self.child = Some(c);
                self.started = Some((Instant::now(), at_s.max(0.0)));
            }
            Err(e) => self.warn(&format!(
                "cannot run ffplay for --audio ({e}; Debian package ffmpeg)"
            )),
        }
    }

    /// Stops the sound.
    pub fn stop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    /// Notices a player that failed (checked every tick): one that ends with an error, or
    /// well before the sound does (ffplay exits 0 when it finds no audio device).
    pub fn check(&mut self) {
        let Some(c) = &mut self.child else { return };
        if let Ok(Some(status)) = c.try_wait() {
            self.child = None;
            let (played, left) = self.started.map_or((0.0, 0.0), |(t, from)| {
                (t.elapsed().as_secs_f64(), self.length_s - from)
            });
            if !status.success() || played + 0.5 < left {
                self.warn(&format!(
                    "ffplay stopped after {played:.1} s of {left:.1} s of audio (no audio device?)"
                ));
            }
        }
    }
}

impl Drop for Sound {
    fn drop(&mut self) {
        self.stop();
    }
}

/// A stream to play: its frames, frame rate, and the name and first index to show.
pub struct Clip<'a> {
    /// The frames.
    pub frames: &'a [Frame],
    /// Frames per second.
    pub fps: f64,
    /// The input's name, for the title.
    pub name: &'a str,
    /// The index in the stream of `frames[0]`.
    pub first: u32,
}

/// Plays `clip` at its frame rate until the window is closed or `q` is pressed. `render`
/// draws frame k of the clip at a size.
///
/// # Errors
/// Rendering or drawing fails.
pub fn play(
    window: &mut Window,
    clip: &Clip<'_>,
    mut sound: Option<Sound>,
    start_looping: bool,
    mut render: impl FnMut(usize, (u32, u32)) -> anyhow::Result<Pixmap>,
) -> anyhow::Result<()> {
    let n = clip.frames.len();
    let last = n.saturating_sub(1);
    let mut origin = Instant::now();
    let mut origin_frame = 0.0f64;
    let mut paused = false;
    let mut looping = start_looping;
    let mut shown: Option<(usize, (u32, u32))> = None;
    let mut title = String::new();
    let time = |k: usize| (f64::from(clip.first) + k as f64) / clip.fps;
    if let Some(s) = &mut sound {
        s.play_from(time(0));
    }
    while window.is_open() {
        let now_pos = |origin: Instant, origin_frame: f64| {
            origin_frame + origin.elapsed().as_secs_f64() * clip.fps
        };
        let mut pos = if paused {
            origin_frame
        } else {
            now_pos(origin, origin_frame)
        };
        for c in window.commands() {
            match c {
                KeyCommand::Quit => return Ok(()),
                KeyCommand::TogglePause => {
                    paused = !paused;
                    if paused {
                        origin_frame = pos.min(last as f64);
                        pos = origin_frame;
                        if let Some(s) = &mut sound {
                            s.stop();
                        }
                    } else {
                        if pos >= last as f64 {
                            pos = 0.0; // at the end, play again from the start
                        }
                        origin = Instant::now();
                        origin_frame = pos;
                        if let Some(s) = &mut sound {
                            s.play_from(time(pos as usize));
                        }
                    }
                }
                KeyCommand::Step(d) => {
                    paused = true;
                    if let Some(s) = &mut sound {
                        s.stop();
                    }
                    let k = (pos.floor() as i64 + d).clamp(0, last as i64);
                    origin_frame = k as f64;
                    pos = origin_frame;
                }
                KeyCommand::Restart => {
                    origin = Instant::now();
                    origin_frame = 0.0;
                    pos = 0.0;
                    if !paused && let Some(s) = &mut sound {
                        s.play_from(time(0));
                    }
                }
                KeyCommand::ToggleLoop => looping = !looping,
            }
        }
        if !paused && pos > last as f64 + 0.999 {
            if looping {
                origin = Instant::now();
                origin_frame = 0.0;
                pos = 0.0;
                if let Some(s) = &mut sound {
                    s.play_from(time(0));
                }
            } else {
                // Hold the last frame, paused at the end.
                paused = true;
                origin_frame = last as f64;
                pos = origin_frame;
            }
        }
        if let Some(s) = &mut sound {
            s.check();
        }
        let k = (pos.max(0.0) as usize).min(last);
        let size = window.size();
        let t = format!(
            "fap-view: {} - frame {}/{} - {:.2} s{}{}",
            clip.name,
            clip.first as usize + k,
            clip.first as usize + last,
            time(k),
            if paused { " - paused" } else { "" },
            if looping { " - loop" } else { "" }
        );
        if t != title {
            window.set_title(&t);
            title = t;
        }
        if shown != Some((k, size)) {
            let p = render(k, size)?;
            window.show(&p)?;
            shown = Some((k, size));
        } else {
            window.idle();
            std::thread::sleep(Duration::from_millis(4));
        }
    }
    Ok(())
}

/// What the reader of a live stream sends the window.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)] // frames are nearly every message
pub enum LiveMsg {
    /// A frame arrived, with the stream's frame rate as known so far.
    Frame(Frame, f64),
    /// The stream ended.
    End,
    /// The stream could not be read (the message names the place).
    Error(String),
}

/// Shows a live stream: each frame as it arrives, the latest one when frames come faster
/// than they can be drawn. Space freezes the picture (frames still arrive). After the
/// stream ends the last frame stays until `q`. Returns the reader's error, if any.
///
/// # Errors
/// Rendering or drawing fails.
pub fn play_live(
    window: &mut Window,
    name: &str,
    frames: &Receiver<LiveMsg>,
    mut render: impl FnMut(&Frame, f64, (u32, u32)) -> anyhow::Result<Pixmap>,
) -> anyhow::Result<Option<String>> {
    // The face at rest until the first frame comes.
    let mut latest = Frame::new(0);
    let mut fps = 25.0;
    let mut ended = false;
    let mut error: Option<String> = None;
    let mut frozen = false;
    let mut shown: Option<(u32, (u32, u32))> = None;
    let mut title = String::new();
    while window.is_open() {
        loop {
            match frames.try_recv() {
                Ok(LiveMsg::Frame(f, rate)) => {
                    latest = f;
                    fps = rate;
                }
                Ok(LiveMsg::End) | Err(TryRecvError::Disconnected) => {
                    ended = true;
                    break;
                }
                Ok(LiveMsg::Error(e)) => {
                    ended = true;
                    error = Some(e);
                    break;
                }
                Err(TryRecvError::Empty) => break,
            }
        }
        for c in window.commands() {
            match c {
                KeyCommand::Quit => return Ok(error),
                KeyCommand::TogglePause => frozen = !frozen,
                _ => {}
            }
        }
        let size = window.size();
        let number = latest.number;
        let t = format!(
            "fap-view: {name} (live) - frame {number} - {:.2} s{}{}",
            f64::from(number) / fps,
            if frozen { " - frozen" } else { "" },
            if ended { " - ended" } else { "" }
        );
        if t != title {
            window.set_title(&t);
            title = t;
        }
        if !frozen && shown != Some((number, size)) {
            let p = render(&latest, f64::from(number) / fps, size)?;
            window.show(&p)?;
            shown = Some((number, size));
        } else {
            window.idle();
            std::thread::sleep(Duration::from_millis(4));
        }
    }
    Ok(error)
}
