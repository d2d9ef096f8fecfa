//! Texture images: TGA (either origin), BMP and PNG, decoded to RGBA with the first row at
//! the top.

use std::path::Path;

use crate::error::Error;
use crate::limits::MeshLimits;

/// An RGBA image, rows top to bottom, 4 bytes per pixel (not premultiplied).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Texture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub rgba: Vec<u8>,
}

impl Texture {
    /// The colour at texture coordinates (s, t) as Xface maps them: (0, 0) is the
    /// top-left corner of the image (Xface hands the rows to OpenGL top row first). This is
    /// the opposite of the VRML97 specification's lower-left origin, and it is what faces
    /// made for Xface are authored for: the Song head's lips and eyes land on its lips and
    /// eyes this way only. Coordinates wrap; nearest pixel.
    pub fn sample(&self, s: f32, t: f32) -> [u8; 4] {
        let (w, h) = (self.width.max(1), self.height.max(1));
        let wrap = |v: f32| if v.is_finite() { v - v.floor() } else { 0.0 };
        let x = ((wrap(s) * w as f32) as u32).min(w - 1);
        let y = ((wrap(t) * h as f32) as u32).min(h - 1);
        let i = ((y * w + x) * 4) as usize;
        match self.rgba.get(i..i + 4) {
            Some(p) => [p[0], p[1], p[2], p[3]],
            None => [255, 0, 255, 255],
        }
    }
}

/// Decodes an image file (format by content: TGA, BMP or PNG).
///
/// # Errors
/// I/O errors, an undecodable image, or a side longer than the limit.
#[cfg(feature = "textures")]
pub fn load(path: &Path, limits: MeshLimits) -> Result<Texture, Error> {
    let mut image_limits = image::Limits::default();
    image_limits.max_image_width = Some(limits.max_texture_side);
    image_limits.max_image_height = Some(limits.max_texture_side);
    let mut reader = image::ImageReader::open(path)?;
    reader.limits(image_limits);
    // TGA has no magic number: guess from content, and fall back on the extension.
    let mut reader = reader.with_guessed_format()?;
    if reader.format().is_none() {
        reader.set_format(
            image::ImageFormat::from_path(path).map_err(|e| Error::Texture(e.to_string()))?,
        );
    }
    let img = reader
        .decode()
        .map_err(|e| Error::Texture(format!("cannot decode the image: {e}")))?;
    let rgba = img.to_rgba8();
    Ok(Texture {
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
    })
}

/// Without the `textures` feature no image can be decoded.
///
/// # Errors
/// Always.
#[cfg(not(feature = "textures"))]
pub fn load(_path: &Path, _limits: MeshLimits) -> Result<Texture, Error> {
    Err(Error::Texture(
        "texture support is not built in (the `textures` feature is off)".to_owned(),
    ))
}
