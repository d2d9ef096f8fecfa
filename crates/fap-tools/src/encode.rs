//! Writing rendered frames: PNG stills, animated GIF and APNG, Y4M, MP4 through ffmpeg,
//! and folders of numbered PNGs.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use anyhow::Context;
use tiny_skia::Pixmap;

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
            None => Some(Kind::Dir),
            Some(_) if path.is_dir() => Some(Kind::Dir),
            Some(_) => None,
        }
    }

    /// Whether the kind holds many frames.
    pub fn animated(self) -> bool {
        !matches!(self, Kind::Png)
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

/// A PNG of one image.
///
/// # Errors
/// Encoding fails.
pub fn png(p: &Pixmap) -> anyhow::Result<Vec<u8>> {
    p.encode_png().context("cannot encode the PNG")
}

/// Streams frames into an animated file.
pub enum Animation {
    /// GIF encoder.
    Gif(Box<gif::Encoder<Vec<u8>>>, u16),
    /// APNG: frames kept until the count is known.
    Apng(Vec<Vec<u8>>, u32, u32, f64),
    /// Y4M bytes.
    Y4m(Vec<u8>),
    /// ffmpeg reading raw RGB on its standard input.
    Mp4(std::process::Child, PathBuf),
    /// A folder and the next frame number.
    Dir(PathBuf, u32),
}

/// Whether `ffmpeg` can be run.
pub fn have_ffmpeg() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

impl Animation {
    /// Starts an animation of `width × height` frames at `fps`. For MP4, `out` is the
    /// final file (ffmpeg writes a temporary beside it) and `audio` is muxed in.
    ///
    /// # Errors
    /// ffmpeg is missing (MP4), the folder cannot be created (Dir).
    pub fn start(
        kind: Kind,
        width: u32,
        height: u32,
        fps: f64,
        out: &Path,
        audio: Option<&Path>,
    ) -> anyhow::Result<Animation> {
        Ok(match kind {
            Kind::Gif | Kind::Png => {
                let w = u16::try_from(width).context("GIF frames are at most 65535 pixels wide")?;
                let h =
                    u16::try_from(height).context("GIF frames are at most 65535 pixels high")?;
                let mut enc = gif::Encoder::new(Vec::new(), w, h, &[]).context("GIF")?;
                enc.set_repeat(gif::Repeat::Infinite).context("GIF")?;
                let delay = (100.0 / fps).round().clamp(1.0, 65535.0) as u16;
                Animation::Gif(Box::new(enc), delay)
            }
            Kind::Apng => Animation::Apng(Vec::new(), width, height, fps),
            Kind::Y4m => {
                let (num, den) = fps_fraction(fps);
                let head = format!("YUV4MPEG2 W{width} H{height} F{num}:{den} Ip A1:1 C444\n");
                Animation::Y4m(head.into_bytes())
            }
            Kind::Mp4 => {
                if !have_ffmpeg() {
                    anyhow::bail!(
                        "MP4 output needs ffmpeg, which is not installed (Debian: apt-get install ffmpeg); .gif, .apng, .y4m and PNG folders need nothing"
                    );
                }
                let temp = out.with_extension("partial.mp4");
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
                    cmd.args(["-c:a", "aac", "-shortest"]);
                }
                cmd.args(["-f", "mp4"]).arg(&temp);
                let child = cmd
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::inherit())
                    .spawn()
                    .context("cannot start ffmpeg")?;
                Animation::Mp4(child, temp)
            }
            Kind::Dir => {
                std::fs::create_dir_all(out)
                    .with_context(|| format!("cannot create the folder {}", out.display()))?;
                Animation::Dir(out.to_path_buf(), 0)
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
            Animation::Apng(frames, ..) => frames.push(rgb(p)),
            Animation::Y4m(out) => {
                out.extend_from_slice(b"FRAME\n");
                let px = rgb(p);
                let n = px.len() / 3;
                let mut planes = vec![0u8; n * 3];
                for i in 0..n {
                    let (r, g, b) = (
                        f32::from(px[3 * i]),
                        f32::from(px[3 * i + 1]),
                        f32::from(px[3 * i + 2]),
                    );
                    // BT.601 limited range.
                    let y = 16.0 + 0.257 * r + 0.504 * g + 0.098 * b;
                    let u = 128.0 - 0.148 * r - 0.291 * g + 0.439 * b;
                    let v = 128.0 + 0.439 * r - 0.368 * g - 0.071 * b;
                    planes[i] = y.round().clamp(0.0, 255.0) as u8;
                    planes[n + i] = u.round().clamp(0.0, 255.0) as u8;
                    planes[2 * n + i] = v.round().clamp(0.0, 255.0) as u8;
                }
                out.extend_from_slice(&planes);
            }
            Animation::Mp4(child, _) => {
                let stdin = child
                    .stdin
                    .as_mut()
                    .ok_or_else(|| anyhow::anyhow!("ffmpeg's input is closed"))?;
                stdin
                    .write_all(&rgb(p))
                    .context("ffmpeg stopped reading frames")?;
            }
            Animation::Dir(dir, n) => {
                let path = dir.join(format!("frame_{n:05}.png"));
                crate::output::write_atomic(&path, &png(p)?)?;
                *n += 1;
            }
        }
        Ok(())
    }

    /// Finishes the file; returns its bytes for in-memory kinds (written atomically by
    /// the caller), `None` for MP4 and folders (already in place).
    ///
    /// # Errors
    /// Encoding fails or ffmpeg fails.
    pub fn finish(self, target: &Path) -> anyhow::Result<Option<Vec<u8>>> {
        match self {
            Animation::Gif(enc, _) => Ok(Some(enc.into_inner().context("GIF")?)),
            Animation::Apng(frames, w, h, fps) => {
                let mut out = Vec::new();
                {
                    let mut enc = png::Encoder::new(&mut out, w, h);
                    enc.set_color(png::ColorType::Rgb);
                    enc.set_depth(png::BitDepth::Eight);
                    enc.set_animated(frames.len().max(1) as u32, 0)
                        .context("APNG")?;
                    let (num, den) = fps_fraction(fps);
                    enc.set_frame_delay(
                        den.min(u16::MAX as u32) as u16,
                        num.min(u16::MAX as u32) as u16,
                    )
                    .context("APNG")?;
                    let mut writer = enc.write_header().context("APNG")?;
                    for f in &frames {
                        writer.write_image_data(f).context("APNG frame")?;
                    }
                    writer.finish().context("APNG")?;
                }
                Ok(Some(out))
            }
            Animation::Y4m(bytes) => Ok(Some(bytes)),
            Animation::Mp4(mut child, temp) => {
                drop(child.stdin.take());
                let status = child.wait().context("ffmpeg")?;
                if !status.success() {
                    let _ = std::fs::remove_file(&temp);
                    anyhow::bail!("ffmpeg failed ({status})");
                }
                std::fs::rename(&temp, target)
                    .with_context(|| format!("cannot write {}", target.display()))?;
                Ok(None)
            }
            Animation::Dir(..) => Ok(None),
        }
    }

    /// Abandons the animation, removing anything half-written.
    pub fn abort(self) {
        if let Animation::Mp4(mut child, temp) = self {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(temp);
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
