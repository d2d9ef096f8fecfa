//! Renders a face at rest: `cargo run -p fap-face --example render_face -- FACE.fdp OUT.png [yaw]`.
use fap_face::render::{Projection, Renderer, View};
use fap_face::{Face, LoadOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(fdp), Some(out)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: render_face FACE.fdp OUT.png [YAW_DEGREES]");
        std::process::exit(2);
    };
    let yaw: f32 = args.get(3).and_then(|y| y.parse().ok()).unwrap_or(0.0);
    let face = Face::load(fdp, LoadOptions::default())?;
    let bounds = face
        .meshes
        .iter()
        .filter_map(|m| m.bounds())
        .reduce(|(a, b), (c, d)| {
            (
                [a[0].min(c[0]), a[1].min(c[1]), a[2].min(c[2])],
                [b[0].max(d[0]), b[1].max(d[1]), b[2].max(d[2])],
            )
        })
        .ok_or("the face has no vertices")?;
    let (w, h) = (512, 512);
    let mut r = Renderer::new(w, h)?;
    r.clear([40, 44, 52]);
    let proj = Projection::fit(
        bounds,
        View {
            yaw_deg: yaw,
            pitch_deg: 0.0,
        },
        w,
        h,
        0.05,
    );
    for (m, t) in face.meshes.iter().zip(&face.textures) {
        r.draw(m, m.positions(), m.normals(), t.as_ref(), &proj);
    }
    r.pixmap().save_png(out)?;
    println!("{out}: {:?}", r.stats);
    Ok(())
}
