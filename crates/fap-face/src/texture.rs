//! Texture images: TGA (either origin), BMP and PNG, decoded to RGBA with the first row at
//! the top.

use std::path::Path;
use std::sync::Arc;

use crate::error::Error;
use crate::limits::MeshLimits;

/// Texels whose alpha is below this are holes: the rasteriser draws nothing there (alpha
/// testing, as cut-out textures such as eyelash and hair cards are authored for).
pub const ALPHA_CUTOFF: u8 = 128;

/// An RGBA image, rows top to bottom, 4 bytes per pixel (not premultiplied). Its texels are
/// shared: a clone (a texture that several meshes use) costs no copy.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Texture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes (whether it has holes is found once, by [`Texture::new`]).
    pub rgba: Arc<[u8]>,
    /// Whether some texel's alpha is below [`ALPHA_CUTOFF`] (found by [`Texture::new`]).
    cutout: bool,
}

impl Texture {
    /// A texture of `width × height` texels from `rgba` (4 bytes a texel, rows top to
    /// bottom). Notes whether it has holes (texels with alpha below [`ALPHA_CUTOFF`]).
    pub fn new(width: u32, height: u32, rgba: Vec<u8>) -> Texture {
        let cutout = rgba.chunks_exact(4).any(|p| p[3] < ALPHA_CUTOFF);
        Texture {
            width,
            height,
            rgba: rgba.into(),
            cutout,
        }
    }

    /// Whether the texture has holes: texels with alpha below [`ALPHA_CUTOFF`], where the
    /// rasteriser draws nothing.
    pub fn has_holes(&self) -> bool {
        self.cutout
    }

    /// The colour at texture coordinates (s, t) as Xface maps them: (0, 0) is the
    /// top-left corner of the image (Xface hands the rows to OpenGL top row first). This is
    /// the opposite of the VRML97 specification's lower-left origin, and it is what faces
    /// made for Xface are authored for: the Song head's lips and eyes land on its lips and
    /// eyes this way only. Coordinates wrap; nearest pixel.
    pub fn sample(&self, s: f32, t: f32) -> [u8; 4] {
        let i = self.offset(s, t);
        match self.rgba.get(i..i + 4) {
            Some(p) => [p[0], p[1], p[2], p[3]],
            None => [255, 0, 255, 255],
        }
    }

    /// [`Texture::sample`]'s colour without alpha, for the rasteriser's inner loop.
    #[inline]
    pub fn texel(&self, s: f32, t: f32) -> [u8; 3] {
        let i = self.offset(s, t);
        match self.rgba.get(i..i + 3) {
            Some(p) => [p[0], p[1], p[2]],
            None => [255, 0, 255],
        }
    }

    /// The byte offset of the texel at (s, t).
    #[inline]
    fn offset(&self, s: f32, t: f32) -> usize {
        let (w, h) = (self.width.max(1), self.height.max(1));
        let x = ((wrap(s) * w as f32) as u32).min(w - 1);
        let y = ((wrap(t) * h as f32) as u32).min(h - 1);
        (y as usize * w as usize + x as usize) * 4
    }
}

/// `v` wrapped into [0, 1) (0 when not finite). The floor is taken by truncation, which
/// compiles to one instruction on every x86-64 (a `floor` call does not).
#[inline]
fn wrap(v: f32) -> f32 {
    if (0.0..1.0).contains(&v) {
        return v;
    }
    if !v.is_finite() {
        return 0.0;
    }
    if v.abs() >= 8_388_608.0 {
        // 2^23 and beyond, every f32 is an integer.
        return 0.0;
    }
    let i = v as i32 as f32;
    let floor = if i > v { i - 1.0 } else { i };
    v - floor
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
            image::ImageFormat::from_path(path).map_err(|e| Error::texture_caused("", e))?,
        );
    }
    let img = reader
        .decode()
        .map_err(|e| Error::texture_caused("cannot decode the image: ", e))?;
    let rgba = img.to_rgba8();
    Ok(Texture::new(rgba.width(), rgba.height(), rgba.into_raw()))
}

/// Without the `textures` feature no image can be decoded.
///
/// # Errors
/// Always.
#[cfg(not(feature = "textures"))]
pub fn load(_path: &Path, _limits: MeshLimits) -> Result<Texture, Error> {
    Err(Error::texture(
        "texture support is not built in (the `textures` feature is off)",
    ))
}

#[cfg(all(test, feature = "textures"))]
mod tests {
    use super::*;

    #[test]
    fn an_undecodable_image_keeps_the_decoder_s_error_as_its_source() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("skin.png");
        std::fs::write(&path, b"\x89PNG\r\n\x1a\nnot a png at all").expect("write");
        let err = load(&path, MeshLimits::default()).expect_err("not an image");
        let Error::Texture { message, source } = &err else {
            panic!("{err:?}");
        };
        let source = source.as_ref().expect("a source");
        assert!(
            source.downcast_ref::<image::ImageError>().is_some(),
            "{source:?}"
        );
        // The message ends with the cause's, as the programs print it.
        assert_eq!(*message, format!("cannot decode the image: {source}"));
        assert!(std::error::Error::source(&err).is_some());
    }
}
