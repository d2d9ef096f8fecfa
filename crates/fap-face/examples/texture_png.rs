//! Decodes a texture (TGA, BMP, PNG) and writes it as PNG, top row first:
//! `cargo run -p fap-face --example texture_png -- IN.tga OUT.png`.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        eprintln!("usage: texture_png IN.tga OUT.png");
        std::process::exit(2);
    };
    let t = fap_face::texture::load(input.as_ref(), fap_face::MeshLimits::default())?;
    let mut p = tiny_skia::Pixmap::new(t.width, t.height).ok_or("the image has no pixels")?;
    p.data_mut().copy_from_slice(&t.rgba);
    p.save_png(output)?;
    Ok(())
}
