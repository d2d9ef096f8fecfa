//! Renders a face at rest, or one frame of a FAP stream on it:
//! `cargo run -p fap-face --example render_frame -- FACE.fdp OUT.png [STREAM.fap FRAME] [--yaw DEG]`.
use fap_face::deform::DeformOptions;
use fap_face::render::{Camera, Scene, View};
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
                frame.set(f, v)?;
            }
        }
    }
    let mut scene = Scene::new(face, DeformOptions::default())?;
    let camera = Camera::new(512, 512).with_view(View {
        yaw_deg: yaw,
        pitch_deg: 0.0,
    });
    scene.render(&frame, &camera)?.save_png(&args[1])?;
    println!("{}: {:?}", args[1], scene.stats());
    Ok(())
}
