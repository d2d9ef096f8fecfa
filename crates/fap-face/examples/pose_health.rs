//! Counts folded and stretched triangles over every frame of FAP streams on a face
//! (`fap_face::inspect`): `cargo run -p fap-face --example pose_health -- FACE.fdp|builtin STREAM.fap...`.
//!
//! Prints one line per stream: frames, folded triangles in all and in the worst frame, the
//! largest stretch and how many triangles went past the smear limit, and the meshes that fold.
use fap_face::deform::DeformOptions;
use fap_face::inspect::{SurfaceReport, surface};
use fap_face::render::Scene;
use fap_face::{Face, LoadOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: pose_health FACE.fdp|builtin STREAM.fap...");
        std::process::exit(2);
    }
    let face = if args[0] == "builtin" {
        fap_face::builtin::face()?
    } else {
        Face::load(&args[0], LoadOptions::default())?
    };
    let names: Vec<String> = face.meshes.iter().map(|m| m.name().to_owned()).collect();
    let rest: Vec<Vec<[f32; 3]>> = face.meshes.iter().map(|m| m.positions().to_vec()).collect();
    let triangles: Vec<Vec<[u32; 3]>> =
        face.meshes.iter().map(|m| m.triangles().to_vec()).collect();
    let mut scene = Scene::new(face, DeformOptions::default())?;
    println!("stream\tframes\tfolded\tworst_frame\tmax_stretch\tsmeared\tfolding_meshes");
    for path in &args[1..] {
        let stream = fap_format::fap::Stream::open(path)?;
        let mut all = SurfaceReport::default();
        let mut worst = (0, 0);
        let mut by_mesh = vec![0usize; names.len()];
        for frame in &stream.frames {
            let posed = scene.pose(frame);
            let mut this = 0;
            for (m, positions) in posed.iter().enumerate() {
                let r = surface(&rest[m], positions, &triangles[m]);
                this += r.folded;
                by_mesh[m] += r.folded;
                all.add(&r);
            }
            if this > worst.1 {
                worst = (frame.number, this);
            }
        }
        let folding: Vec<String> = names
            .iter()
            .zip(&by_mesh)
            .filter(|(_, n)| **n > 0)
            .map(|(name, n)| format!("{name}:{n}"))
            .collect();
        println!(
            "{path}\t{}\t{}\t{} (frame {})\t{:.2}\t{}\t{}",
            stream.frames.len(),
            all.folded,
            worst.1,
            worst.0,
            all.max_stretch,
            all.stretched,
            folding.join(" ")
        );
    }
    Ok(())
}
