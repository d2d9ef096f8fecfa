//! Decodes a texture (TGA, BMP, PNG) and writes it as PNG, top row first.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let t = fap_face::texture::load(args[1].as_ref(), fap_face::MeshLimits::default())?;
    let mut p = tiny_skia::Pixmap::new(t.width, t.height).ok_or("size")?;
    p.data_mut().copy_from_slice(&t.rgba);
    p.save_png(&args[2])?;
    Ok(())
}
