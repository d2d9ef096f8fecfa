//! Counts folded and stretched triangles and lost contacts over every frame of FAP streams on
//! a face (`fap_face::inspect`):
//! `cargo run -p fap-face --example pose_health -- FACE.fdp|builtin STREAM.fap...`.
//!
//! Prints one line per stream: frames, folded triangles in all and in the worst frame, the
//! largest stretch and how many triangles went past the smear limit, the meshes that fold;
//! then lid vertices inside the eyeballs (summed over frames) and the deepest in eyeball
//! radii, the smallest left and right brow-to-upper-lid gap as a fraction of the rest gap
//! (negative: crossed), and lip points behind the teeth (summed over frames) and the deepest
//! as a fraction of the mouth width. `-` where the face lacks the part.
use fap_face::deform::DeformOptions;
use fap_face::inspect::contacts::{ContactReport, Contacts};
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
    let contacts = Contacts::new(&face);
    let mut scene = Scene::new(face, DeformOptions::default())?;
    println!(
        "stream\tframes\tfolded\tworst_frame\tmax_stretch\tsmeared\tfolding_meshes\t\
         lids_inside\tlid_depth\tbrow_gap_l\tbrow_gap_r\tlips_behind\tlip_depth"
    );
    for path in &args[1..] {
        let stream = fap_format::fap::Stream::open(path)?;
        let mut all = SurfaceReport::default();
        let mut worst = (0, 0);
        let mut by_mesh = vec![0usize; names.len()];
        let mut touching = ContactReport::default();
        for frame in &stream.frames {
            let posed = scene.pose(frame);
            touching.add(&contacts.measure(posed));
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
        let gap = |g: Option<f32>| g.map_or("-".to_owned(), |g| format!("{g:.2}"));
        let (lids, lips) = (touching.lids, touching.lips);
        println!(
            "{path}\t{}\t{}\t{} (frame {})\t{:.2}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            stream.frames.len(),
            all.folded,
            worst.1,
            worst.0,
            all.max_stretch,
            all.stretched,
            folding.join(" "),
            if contacts.eyeballs() > 0 {
                lids.inside.to_string()
            } else {
                "-".into()
            },
            if contacts.eyeballs() > 0 {
                format!("{:.3}", lids.worst_depth)
            } else {
                "-".into()
            },
            gap(touching.brow_gap[0]),
            gap(touching.brow_gap[1]),
            if lips.points > 0 {
                lips.behind.to_string()
            } else {
                "-".into()
            },
            if lips.points > 0 {
                format!("{:.3}", lips.worst_depth)
            } else {
                "-".into()
            },
        );
    }
    Ok(())
}
