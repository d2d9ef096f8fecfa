//! Renders a face at rest, or one frame of a FAP stream on it:
//! `cargo run -p fap-face --example render_frame -- FACE.fdp OUT.png [STREAM.fap FRAME] [--yaw DEG]`.
use fap_face::deform::{DeformOptions, Deformer};
use fap_face::mesh::vertex_normals;
use fap_face::render::{Projection, Renderer, View};
use fap_face::{Face, LoadOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let yaw = match args.iter().position(|a| a == "--yaw") {
        Some(i) if i + 1 < args.len() => {
            let y: f32 = args[i + 1].parse()?;
            args.drain(i..i + 2);
            y
        }
        _ => 0.0,
    };
    if args.len() != 2 && args.len() != 4 {
        eprintln!("usage: render_frame FACE.fdp OUT.png [STREAM.fap FRAME] [--yaw DEG]");
        std::process::exit(2);
    }
    let face = if args[0] == "builtin" {
        fap_face::builtin::face()?
    } else {
        Face::load(&args[0], LoadOptions::default())?
    };
    for d in &face.diagnostics {
        eprintln!("{}: {}", d.pos, d.message);
    }
    let frame = match args.get(2) {
        Some(path) => {
            let stream = fap_format::fap::Stream::open(path)?;
            let n: usize = args[3].parse()?;
            stream.frames.get(n).cloned().ok_or("no such frame")?
        }
        None => fap_format::fap::Frame::new(0),
    };
    let mut frame = frame;
    if let Ok(spec) = std::env::var("FAPS") {
        for kv in spec.split(',') {
            if let Some((k, v)) = kv.split_once('=')
                && let (Ok(k), Ok(v)) = (k.parse::<u8>(), v.parse::<f32>())
                && let Some(f) = fap_format::FapId::new(k)
            {
                frame.set(f, v);
            }
        }
    }
    let deformer = Deformer::new(&face, DeformOptions::default());
    let bounds = face.bounds().ok_or("the face has no vertices")?;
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
        deformer.apply(&frame, k, m.positions(), &mut positions);
        let normals = vertex_normals(&positions, m.triangles());
        r.draw(m, &positions, &normals, t.as_ref(), &proj);
    }
    r.pixmap().save_png(&args[1])?;
    println!("{}: {:?}", args[1], r.stats);
    Ok(())
}
