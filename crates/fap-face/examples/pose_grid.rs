//! Measures a face over the pose grid (`fap_face::inspect::pose` on
//! `fap_blend::pose::Pose::grid`): every expression at intensity 1 and the neutral face,
//! each with every viseme at its target time, then each with the lids closed by a blink,
//! as the generator's layered blend gives them:
//! `cargo run --release -p fap-face --example pose_grid -- builtin|FACE.fdp...`.
//!
//! For each face, prints one line per pose: folded triangles on the skin, lids and lips;
//! the largest stretch; lid vertices inside the eyeballs and the deepest (eyeball radii);
//! the smaller brow-to-upper-lid gap (a fraction of the rest gap, negative: crossed); lip
//! points behind the teeth and the furthest (mouth widths). `-` where the face lacks the
//! part. Then the worst value of each check and the pose that gave it first.
use fap_blend::pose::Pose;
use fap_blend::{BlendMode, model::Model};
use fap_face::deform::DeformOptions;
use fap_face::inspect::pose::{Extreme, Inspector, Part, PoseReport, Worst};
use fap_face::{Face, LoadOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.is_empty() {
        eprintln!("usage: pose_grid builtin|FACE.fdp...");
        std::process::exit(2);
    }
    let grid = Pose::grid();
    let frames: Vec<_> = grid
        .iter()
        .enumerate()
        .map(|(n, p)| p.frame(Model::builtin(), BlendMode::Layered, n as u32))
        .collect();
    for arg in &args {
        let face = if arg == "builtin" {
            fap_face::builtin::face()?
        } else {
            Face::load(arg, LoadOptions::default())?
        };
        let mut inspector = Inspector::new(&face, DeformOptions::default());
        let has_eyes = inspector.contacts().eyeballs() > 0;
        let has_lips = inspector.contacts().lip_points() > 0;
        println!(
            "# {arg}: {} poses; triangles judged: skin {}, lids {}, lips {}",
            grid.len(),
            inspector.triangles(Part::Skin),
            inspector.triangles(Part::Lids),
            inspector.triangles(Part::Lips)
        );
        println!(
            "pose\tfolds_skin\tfolds_lids\tfolds_lips\tstretch\tlids_inside\tlid_depth\t\
             brow_gap\tlips_behind\tlip_depth"
        );
        let mut worst = Worst::default();
        for (n, (pose, frame)) in grid.iter().zip(&frames).enumerate() {
            let r = inspector.measure(frame);
            worst.add(n, &r);
            println!("{pose}\t{}", row(&r, has_eyes, has_lips));
        }
        let at = |p: Option<usize>| {
            p.and_then(|p| grid.get(p))
                .map_or("-".into(), |p| p.to_string())
        };
        let count = |e: Extreme<usize>| format!("{} ({})", e.value, at(e.pose));
        let depth = |e: Extreme<f32>| format!("{:.3} ({})", e.value, at(e.pose));
        println!("worst:");
        for part in Part::ALL {
            println!(
                "  folds {}\t{}",
                part.name(),
                count(worst.folded[part.index()])
            );
        }
        println!(
            "  stretch\t{:.2} ({})",
            worst.stretch.value,
            at(worst.stretch.pose)
        );
        if has_eyes {
            println!("  lids inside\t{}", count(worst.lids_inside));
            println!("  lid depth\t{}", depth(worst.lid_depth));
        }
        if let Some(gap) = worst.brow_gap {
            println!("  brow gap\t{:.2} ({})", gap.value, at(gap.pose));
        }
        if has_lips {
            println!("  lips behind\t{}", count(worst.lips_behind));
            println!("  lip depth\t{}", depth(worst.lip_depth));
        }
        println!();
    }
    Ok(())
}

/// One pose's figures, tab-separated.
fn row(r: &PoseReport, has_eyes: bool, has_lips: bool) -> String {
    let or_dash = |on: bool, s: String| if on { s } else { "-".into() };
    let (lids, lips) = (r.contacts.lids, r.contacts.lips);
    [
        r.folded(Part::Skin).to_string(),
        r.folded(Part::Lids).to_string(),
        r.folded(Part::Lips).to_string(),
        format!("{:.2}", r.max_stretch()),
        or_dash(has_eyes, lids.inside.to_string()),
        or_dash(has_eyes, format!("{:.3}", lids.worst_depth)),
        r.brow_gap().map_or("-".into(), |g| format!("{g:.2}")),
        or_dash(has_lips, lips.behind.to_string()),
        or_dash(has_lips, format!("{:.3}", lips.worst_depth)),
    ]
    .join("\t")
}
