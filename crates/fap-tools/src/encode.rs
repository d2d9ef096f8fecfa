//! Writing rendered frames: PNG stills, animated GIF and APNG, Y4M, MP4 through ffmpeg,
//! and folders of numbered PNGs.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::Context;
use tiny_skia::Pixmap;

use crate::output::{Destination, OutputSink, destination, parent_of, temp_builder};

/// Output kinds, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// One image (a frame or a sheet).
    Png,
    /// Animated GIF.
    Gif,
    /// Animated PNG.
    Apng,
    /// YUV4MPEG2 (4:4:4).
    Y4m,
    /// H.264 MP4 through ffmpeg.
    Mp4,
    /// A folder of numbered PNGs.
    Dir,
    /// One frame's deformed meshes as Wavefront OBJ (+ MTL and PNG textures beside it).
    Obj,
}

impl Kind {
    /// The kind for an output path: by extension; a path without one (or ending in `/`) is
    /// a folder.
    pub fn of(path: &Path) -> Option<Kind> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Some(Kind::Png),
            Some("gif") => Some(Kind::Gif),
            Some("apng") => Some(Kind::Apng),
            Some("y4m") => Some(Kind::Y4m),
            Some("mp4") => Some(Kind::Mp4),
            Some("obj") => Some(Kind::Obj),
            None => Some(Kind::Dir),
            Some(_) if path.is_dir() => Some(Kind::Dir),
            Some(_) => None,
        }
    }

    /// Whether the kind holds many frames.
    pub fn animated(self) -> bool {
        !matches!(self, Kind::Png | Kind::Obj)
    }
}

/// Opaque RGB bytes of a pixmap (the renderer's background is opaque).
fn rgb(p: &Pixmap) -> Vec<u8> {
    p.pixels()
        .iter()
        .flat_map(|c| {
            let c = c.demultiply();
            [c.red(), c.green(), c.blue()]
        })
        .collect()
}

/// The picture as three full-size planes Y, U, V: BT.601 limited range, in the usual 8-bit
/// fixed-point form (coefficients × 256, rounded), which is within one level of the exact
/// formula and four times cheaper than it in floating point.
pub(crate) fn yuv444(p: &Pixmap) -> Vec<u8> {
    let n = p.pixels().len();
    let mut planes = vec![0u8; n * 3];
    let (ys, rest) = planes.split_at_mut(n);
    let (us, vs) = rest.split_at_mut(n);
    // Opaque pixels (all of them on a background) need no demultiplying; a picture with
    // any other is demultiplied into a copy first.
    let demultiplied;
    let rgba: &[u8] = if p.pixels().iter().all(|c| c.alpha() == 255) {
        p.data()
    } else {
        demultiplied = p
            .pixels()
            .iter()
            .flat_map(|c| {
                let c = c.demultiply();
                [c.red(), c.green(), c.blue(), c.alpha()]
            })
            .collect::<Vec<u8>>();
        &demultiplied
    };
    // One plane at a time: a plain multiply-add over the pixels. Each sum is within
    // 0..=255 for any 8-bit r, g, b.
    let (pixels, _) = rgba.as_chunks::<4>();
    let plane = |out: &mut [u8], k: [i32; 3], offset: i32| {
        for (o, c) in out.iter_mut().zip(pixels) {
            let (r, g, b) = (i32::from(c[0]), i32::from(c[1]), i32::from(c[2]));
            *o = (((k[0] * r + k[1] * g + k[2] * b + 128) >> 8) + offset) as u8;
        }
    };
    plane(ys, [66, 129, 25], 16);
    plane(us, [-38, -74, 112], 128);
    plane(vs, [112, -94, -18], 128);
    planes
}

/// A PNG of one image.
///
/// # Errors
/// Encoding fails.
pub fn png(p: &Pixmap) -> anyhow::Result<Vec<u8>> {
    p.encode_png().context("cannot encode the PNG")
}

/// Streams frames into an animated output. In-file kinds (GIF, APNG, Y4M) write into the
/// caller's [`OutputSink`] (a temporary file, renamed into place on commit); MP4 goes through
/// ffmpeg into a registered temporary file; a folder is filled as a temporary folder and
/// renamed into place at the end. Nothing half-written is ever left under the target name.
pub enum Animation<'a> {
    /// GIF encoder and frame delay (1/100 s).
    Gif(Box<gif::Encoder<&'a mut OutputSink>>, u16),
    /// APNG writer (the frame count is declared up front).
    Apng(png::Writer<&'a mut OutputSink>),
    /// Y4M.
    Y4m(&'a mut OutputSink),
    /// ffmpeg reading raw RGB on its standard input.
    Mp4(Box<Ffmpeg>),
    /// The temporary folder, the target folder, the next frame number.
    Dir(tempfile::TempDir, PathBuf, u32),
}

/// A running ffmpeg: its input written on a thread, its standard error read on another,
/// its temporary output and the target.
pub struct Ffmpeg {
    child: std::process::Child,
    feed: Option<crate::program::Feeder>,
    stderr: Option<crate::program::Stderr>,
    temp: PathBuf,
    target: Destination,
}

/// How long ffmpeg may take to read one frame, or to end after its last frame (unless
/// [`crate::program::TIME_LIMIT_ENV`] says otherwise).
pub(crate) const FFMPEG_TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(120);

impl Ffmpeg {
    fn limit() -> std::time::Duration {
        crate::program::time_limit(FFMPEG_TIME_LIMIT)
    }

    /// Prints what ffmpeg said on standard error (escaped), if anything.
    fn report_stderr(&mut self) {
        if let Some(err) = self.stderr.take() {
            let text = err.take(crate::program::STDERR_GRACE);
            let text = crate::program::escape_controls(String::from_utf8_lossy(&text).trim_end());
            for line in text.lines().filter(|l| !l.trim().is_empty()) {
                eprintln!("ffmpeg: {line}");
            }
        }
    }

    /// Stops ffmpeg after a failure and removes its temporary file.
    fn stop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_file(&self.temp);
        crate::signals::unregister(&self.temp);
    }

    /// The error for a write that failed: the time limit, or how ffmpeg ended.
    fn feed_failure(&mut self, e: crate::program::FeedError) -> anyhow::Error {
        let timed_out = matches!(e, crate::program::FeedError::TimedOut(_));
        let status = if timed_out {
            self.stop();
            "it was stopped".to_owned()
        } else {
            match crate::program::wait_for(&mut self.child, Ffmpeg::limit()) {
                Ok(Some(s)) => format!("it ended with {s}"),
                Ok(None) => "it was stopped".to_owned(),
                Err(w) => w.to_string(),
            }
        };
        self.report_stderr();
        if timed_out {
            anyhow::anyhow!(
                "ffmpeg stopped reading frames ({e}, the time limit; {} sets another); {status}",
                crate::program::TIME_LIMIT_ENV
            )
        } else {
            // Not our reader going away: ffmpeg failed. Say how, without the broken pipe
            // (which the programs treat as success).
            anyhow::anyhow!(
                "ffmpeg stopped reading frames ({e}); {status} (its message, if any, is above)"
            )
        }
    }
}

/// Whether `ffmpeg` can be run (it must say its version within the time limit).
pub fn have_ffmpeg() -> bool {
    ffmpeg_answers().is_ok()
}

/// Runs `ffmpeg -version`; why it cannot be used, if it cannot.
fn ffmpeg_answers() -> Result<(), String> {
    let mut child = Command::new("ffmpeg")
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|_| {
            "MP4 output needs ffmpeg, which is not installed (Debian: apt-get install ffmpeg); .gif, .apng, .y4m and PNG folders need nothing".to_owned()
        })?;
    let limit = Ffmpeg::limit();
    match crate::program::wait_for(&mut child, limit) {
        Ok(Some(s)) if s.success() => Ok(()),
        Ok(Some(s)) => Err(format!(
            "ffmpeg -version failed ({s}); MP4 output needs a working ffmpeg"
        )),
        Ok(None) => Err(format!(
            "ffmpeg did not say its version within {limit:.0?} (the time limit; {} sets another); it was stopped",
            crate::program::TIME_LIMIT_ENV
        )),
        Err(e) => Err(format!("cannot run ffmpeg: {e}")),
    }
}

impl<'a> Animation<'a> {
    /// Starts an animation of `frames` frames of `width × height` at `fps` into `target`.
    /// `out` is where the in-file kinds write (required for them); `audio` is muxed into MP4.
    ///
    /// # Errors
    /// ffmpeg is missing (MP4); the target folder exists and is not empty, or a temporary
    /// folder cannot be made (Dir); a size the format cannot hold; `out` missing.
    pub fn start(
        kind: Kind,
        (width, height): (u32, u32),
        fps: f64,
        frames: u32,
        target: &Path,
        out: Option<&'a mut OutputSink>,
        audio: Option<&Path>,
    ) -> anyhow::Result<Animation<'a>> {
        let need_out = |out: Option<&'a mut OutputSink>| {
            out.ok_or_else(|| anyhow::anyhow!("internal: no output for {}", target.display()))
        };
        fap_format::FrameRate::new(fps)?;
        Ok(match kind {
            Kind::Png => anyhow::bail!("a .png holds one image, not an animation"),
            Kind::Obj => anyhow::bail!("an .obj holds one pose, not an animation"),
            Kind::Gif => {
                let w = u16::try_from(width).context("GIF frames are at most 65535 pixels wide")?;
                let h =
                    u16::try_from(height).context("GIF frames are at most 65535 pixels high")?;
                let mut enc = gif::Encoder::new(need_out(out)?, w, h, &[]).context("GIF")?;
                enc.set_repeat(gif::Repeat::Infinite).context("GIF")?;
                let delay = (100.0 / fps).round().clamp(1.0, 65535.0) as u16;
                Animation::Gif(Box::new(enc), delay)
            }
            Kind::Apng => {
                let mut enc = png::Encoder::new(need_out(out)?, width, height);
                enc.set_color(png::ColorType::Rgb);
                enc.set_depth(png::BitDepth::Eight);
                enc.set_animated(frames.max(1), 0).context("APNG")?;
                let (num, den) = fps_fraction(fps);
                enc.set_frame_delay(
                    den.min(u32::from(u16::MAX)) as u16,
                    num.min(u32::from(u16::MAX)) as u16,
                )
                .context("APNG")?;
                Animation::Apng(enc.write_header().context("APNG")?)
            }
            Kind::Y4m => {
                let out = need_out(out)?;
                let (num, den) = fps_fraction(fps);
                writeln!(
                    out,
                    "YUV4MPEG2 W{width} H{height} F{num}:{den} Ip A1:1 C444"
                )
                .context("Y4M")?;
                Animation::Y4m(out)
            }
            Kind::Mp4 => {
                ffmpeg_answers().map_err(anyhow::Error::msg)?;
                crate::output::check_output(target)?;
                let dest = destination(target)
                    .with_context(|| format!("cannot write {}", target.display()))?;
                let temp_dir = match &dest {
                    Destination::File(p) => parent_of(p),
                    // A device or FIFO gets the finished file's bytes at the end.
                    Destination::Special(_) => std::env::temp_dir(),
                };
                let temp = temp_builder(false)
                    .suffix(".mp4")
                    .tempfile_in(temp_dir)
                    .context("cannot create a temporary file beside the output")?
                    .into_temp_path()
                    .keep()
                    .context("cannot keep the temporary file")?;
                crate::signals::register(&temp);
                let mut cmd = Command::new("ffmpeg");
                cmd.args([
                    "-loglevel",
                    "error",
                    "-y",
                    "-f",
                    "rawvideo",
                    "-pix_fmt",
                    "rgb24",
                ])
                .args(["-s", &format!("{width}x{height}")])
                .args(["-r", &format!("{fps}")])
                .args(["-i", "-"]);
                if let Some(a) = audio {
                    cmd.arg("-i").arg(a);
                }
                cmd.args(["-c:v", "libx264", "-pix_fmt", "yuv420p"]);
                if audio.is_some() {
                    // As long as the video, exactly: a longer sound is cut at its last
                    // frame, a shorter one leaves the rest silent. (`-shortest` cuts
                    // neither predictably: ffmpeg 5.1 kept 2.8 s of a 3 s video for 1 s of
                    // sound, and closed its input early for 0.5 s.)
                    cmd.args(["-c:a", "aac"]);
                    if frames > 0 {
                        cmd.args(["-t", &format!("{}", f64::from(frames) / fps)]);
                    }
                }
                cmd.args(["-f", "mp4"]).arg(&temp);
                let mut child = match cmd
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                {
                    Ok(c) => c,
                    Err(e) => {
                        let _ = std::fs::remove_file(&temp);
                        crate::signals::unregister(&temp);
                        return Err(anyhow::Error::from(e).context("cannot start ffmpeg"));
                    }
                };
                let stderr = child.stderr.take().map(crate::program::Stderr::read);
                let feed = child.stdin.take().map(crate::program::Feeder::new);
                let mut run = Box::new(Ffmpeg {
                    child,
                    feed: None,
                    stderr,
                    temp,
                    target: dest,
                });
                match feed {
                    Some(Ok(f)) => run.feed = Some(f),
                    Some(Err(e)) => {
                        run.stop();
                        return Err(anyhow::Error::from(e).context("cannot feed ffmpeg"));
                    }
                    None => {}
                }
                Animation::Mp4(run)
            }
            Kind::Dir => {
                if target.exists()
                    && (!target.is_dir()
                        || std::fs::read_dir(target)
                            .with_context(|| format!("cannot read {}", target.display()))?
                            .next()
                            .is_some())
                {
                    anyhow::bail!(
                        "{} exists and is not an empty folder; frames go into a new or empty folder",
                        target.display()
                    );
                }
                let target = &match destination(target)
                    .with_context(|| format!("cannot write {}", target.display()))?
                {
                    Destination::File(p) | Destination::Special(p) => p,
                };
                let dir = temp_builder(true)
                    .tempdir_in(parent_of(target))
                    .with_context(|| {
                        format!("cannot create a folder beside {}", target.display())
                    })?;
                crate::signals::register(dir.path());
                Animation::Dir(dir, target.to_path_buf(), 0)
            }
        })
    }

    /// Adds a frame.
    ///
    /// # Errors
    /// Encoding or writing fails.
    pub fn push(&mut self, p: &Pixmap) -> anyhow::Result<()> {
        match self {
            Animation::Gif(enc, delay) => {
                let mut rgba: Vec<u8> = p
                    .pixels()
                    .iter()
                    .flat_map(|c| {
                        let c = c.demultiply();
                        [c.red(), c.green(), c.blue(), 255]
                    })
                    .collect();
                let (w, h) = (p.width() as u16, p.height() as u16);
                let mut frame = gif::Frame::from_rgba_speed(w, h, &mut rgba, 10);
                frame.delay = *delay;
                enc.write_frame(&frame)
                    .context("cannot encode a GIF frame")?;
            }
            Animation::Apng(w) => w.write_image_data(&rgb(p)).context("APNG frame")?,
            Animation::Y4m(out) => {
                let planes = yuv444(p);
                out.write_all(b"FRAME\n").context("Y4M")?;
                out.write_all(&planes).context("Y4M")?;
            }
            Animation::Mp4(run) => {
                let feed = run
                    .feed
                    .as_mut()
                    .ok_or_else(|| anyhow::anyhow!("ffmpeg's input is closed"))?;
                if let Err(e) = feed.write(rgb(p), Ffmpeg::limit()) {
                    run.feed = None;
                    return Err(run.feed_failure(e));
                }
            }
            Animation::Dir(dir, _, n) => {
                let path = dir.path().join(format!("frame_{n:05}.png"));
                std::fs::write(&path, png(p)?)
                    .with_context(|| format!("cannot write {}", path.display()))?;
                *n += 1;
            }
        }
        Ok(())
    }

    /// Finishes: ends the in-file formats (the caller then commits its [`OutputSink`]), waits
    /// for ffmpeg and renames its file into place, or renames the folder into place.
    ///
    /// # Errors
    /// Encoding fails, ffmpeg fails, or the rename fails.
    pub fn finish(self) -> anyhow::Result<()> {
        match self {
            Animation::Gif(enc, _) => {
                enc.into_inner().context("GIF")?;
            }
            Animation::Apng(w) => w.finish().context("APNG")?,
            Animation::Y4m(_) => {}
            Animation::Mp4(mut run) => {
                if let Some(feed) = run.feed.take()
                    && let Err(e) = feed.close(Ffmpeg::limit())
                {
                    return Err(run.feed_failure(e));
                }
                let limit = Ffmpeg::limit();
                let waited = crate::program::wait_for(&mut run.child, limit);
                run.report_stderr();
                let Ffmpeg { temp, target, .. } = *run;
                let done = match waited {
                    Ok(None) => Err(anyhow::anyhow!(
                        "ffmpeg did not end within {limit:.0?} of its last frame (the time limit; {} sets another); it was stopped",
                        crate::program::TIME_LIMIT_ENV
                    )),
                    Ok(Some(s)) if s.success() => match &target {
                        Destination::File(t) => std::fs::rename(&temp, t)
                            .with_context(|| format!("cannot write {}", t.display())),
                        Destination::Special(d) => std::fs::read(&temp)
                            .context("cannot read ffmpeg's output")
                            .and_then(|bytes| crate::output::write_special(d, &bytes))
                            .map(|()| {
                                let _ = std::fs::remove_file(&temp);
                            }),
                    },
                    Ok(Some(s)) => Err(anyhow::anyhow!(
                        "ffmpeg failed ({s}); its message, if any, is above"
                    )),
                    Err(e) => Err(anyhow::Error::from(e).context("ffmpeg")),
                };
                if done.is_err() {
                    let _ = std::fs::remove_file(&temp);
                }
                crate::signals::unregister(&temp);
                done?;
            }
            Animation::Dir(dir, target, _) => {
                crate::signals::unregister(dir.path());
                if target.is_dir() {
                    // Checked empty at the start.
                    std::fs::remove_dir(&target)
                        .with_context(|| format!("cannot replace {}", target.display()))?;
                }
                let path = dir.keep();
                if let Err(e) = std::fs::rename(&path, &target) {
                    let _ = std::fs::remove_dir_all(&path);
                    return Err(anyhow::Error::from(e)
                        .context(format!("cannot write {}", target.display())));
                }
            }
        }
        Ok(())
    }

    /// Abandons the animation, removing anything half-written (the caller drops its
    /// [`OutputSink`], which removes the in-file kinds' temporary file).
    pub fn abort(self) {
        match self {
            Animation::Mp4(mut run) => {
                run.feed = None;
                run.stop();
                run.report_stderr();
            }
            Animation::Dir(dir, ..) => crate::signals::unregister(dir.path()),
            _ => {}
        }
    }
}

/// A frame rate as a fraction (25 -> 25/1, 29.97 -> 2997/100).
fn fps_fraction(fps: f64) -> (u32, u32) {
    if (fps - fps.round()).abs() < 1e-9 {
        (fps.round() as u32, 1)
    } else {
        ((fps * 1000.0).round() as u32, 1000)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_point_yuv_is_within_a_level_of_the_exact_formula() {
        let mut p = Pixmap::new(52, 52 * 52).expect("pixmap");
        let levels: Vec<u8> = (0..=255).step_by(5).collect();
        let mut k = 0;
        for &r in &levels {
            for &g in &levels {
                for &b in &levels {
                    p.pixels_mut()[k] = tiny_skia::ColorU8::from_rgba(r, g, b, 255).premultiply();
                    k += 1;
                }
            }
        }
        let planes = yuv444(&p);
        let n = p.pixels().len();
        for (i, c) in p.pixels().iter().take(k).enumerate() {
            let c = c.demultiply();
            let (r, g, b) = (
                f64::from(c.red()),
                f64::from(c.green()),
                f64::from(c.blue()),
            );
            let exact = [
                16.0 + 0.257 * r + 0.504 * g + 0.098 * b,
                128.0 - 0.148 * r - 0.291 * g + 0.439 * b,
                128.0 + 0.439 * r - 0.368 * g - 0.071 * b,
            ];
            for (plane, want) in exact.iter().enumerate() {
                let got = f64::from(planes[plane * n + i]);
                assert!(
                    (got - want).abs() <= 1.0,
                    "{r} {g} {b}: plane {plane} {got} vs {want}"
                );
            }
        }
    }
}
