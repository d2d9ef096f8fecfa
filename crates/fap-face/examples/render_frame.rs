//! Renders one frame of a FAP stream on a face:
//! `cargo run -p fap-face --example render_frame -- FACE.fdp STREAM.fap FRAME OUT.png [YAW]`.
use fap_face::deform::{DeformOptions, Deformer};
use fap_face::mesh::vertex_normals;
use fap_face::render::{Projection, Renderer, View};
use fap_face::{Face, LoadOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: render_frame FACE.fdp STREAM.fap FRAME OUT.png [YAW_DEGREES]");
        std::process::exit(2);
    }
    let face = Face::load(&args[1], LoadOptions::default())?;
    let stream = fap_format::fap::Stream::open(&args[2])?;
    let n: usize = args[3].parse()?;
    let frame = stream.frames.get(n).ok_or("no such frame")?;
    let yaw: f32 = args.get(5).and_then(|y| y.parse().ok()).unwrap_or(0.0);
    let deformer = Deformer::new(&face, DeformOptions::default());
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
    let mut positions = Vec::new();
    for (k, (m, t)) in face.meshes.iter().zip(&face.textures).enumerate() {
        deformer.apply(frame, k, m.positions(), &mut positions);
        let normals = vertex_normals(&positions, m.triangles());
        r.draw(m, &positions, &normals, t.as_ref(), &proj);
    }
    r.pixmap().save_png(&args[4])?;
    println!("{}: frame {n}: {:?}", args[4], r.stats);
    Ok(())
}
