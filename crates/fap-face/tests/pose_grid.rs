//! The pose grid on the built-in face and on Song (skipped, with a note, when the
//! third-party files are absent): every expression at intensity 1 and the neutral face,
//! each with every viseme at its target time, and each with a blink closing the lids
//! (`fap_blend::pose::Pose::grid`, the generator's layered blend), deformed and measured by
//! `fap_face::inspect::pose`.
//!
//! The goal for every pose: no folded triangle on the skin, lids or lips; no lid vertex
//! inside an eyeball; the brows above the upper lids (gap > 0); no lip point behind the
//! teeth; no triangle stretched past `SurfaceReport::STRETCH_LIMIT`. The faces do not all
//! meet it yet: where a face fails a check today, the bound asserted is its worst value
//! measured today (so that any pose getting worse fails), to be tightened to the goal as
//! the faces are fixed. `docs/deformation.md` ("How a pose holds together") has the figures
//! and the poses that give them.

mod common;

use fap_blend::pose::Pose;
use fap_blend::{BlendMode, model::Model};
use fap_face::deform::DeformOptions;
use fap_face::inspect::pose::{Inspector, Part, Worst};
use fap_face::{Face, LoadOptions};

/// The bounds every pose of the grid must keep on one face.
struct Bounds {
    /// The most folded triangles of each part, by `Part::index` (goal 0).
    folded: [usize; 3],
    /// The largest stretch (goal `SurfaceReport::STRETCH_LIMIT`).
    stretch: f32,
    /// The most lid vertices inside the eyeballs (goal 0).
    lids_inside: usize,
    /// The deepest a lid vertex may go, in eyeball radii (goal 0).
    lid_depth: f32,
    /// The smallest brow gap, a fraction of the rest gap (goal: above 0).
    brow_gap_above: f32,
    /// The most lip points behind the teeth (goal 0).
    lips_behind: usize,
    /// The furthest a lip point may go behind them, in mouth widths (goal 0).
    lip_depth: f32,
}

/// Measures every pose of the grid on `face` and checks each against `bounds`; fails
/// naming every pose and check out of bounds, with the worst of each check.
fn grid_holds(label: &str, face: &Face, bounds: &Bounds) {
    let mut inspector = Inspector::new(face, DeformOptions::default());
    let mut worst = Worst::default();
    let mut failures = Vec::new();
    for (n, pose) in Pose::grid().iter().enumerate() {
        let frame = pose.frame(Model::builtin(), BlendMode::Layered, n as u32);
        let r = inspector.measure(&frame);
        worst.add(n, &r);
        let mut fail = |check: &str, value: String, bound: String| {
            failures.push(format!("{pose}: {check} {value}, bound {bound}"));
        };
        for part in Part::ALL {
            let (folded, most) = (r.folded(part), bounds.folded[part.index()]);
            if folded > most {
                fail(
                    &format!("{} folds", part.name()),
                    folded.to_string(),
                    most.to_string(),
                );
            }
        }
        if r.max_stretch() > bounds.stretch {
            fail(
                "stretch",
                r.max_stretch().to_string(),
                bounds.stretch.to_string(),
            );
        }
        let (lids, lips) = (r.contacts.lids, r.contacts.lips);
        if lids.inside > bounds.lids_inside || lids.worst_depth > bounds.lid_depth {
            fail(
                "lids inside",
                format!("{lids:?}"),
                format!("{} / {}", bounds.lids_inside, bounds.lid_depth),
            );
        }
        match r.brow_gap() {
            Some(gap) if gap > bounds.brow_gap_above => {}
            gap => fail(
                "brow gap",
                format!("{gap:?}"),
                format!("> {}", bounds.brow_gap_above),
            ),
        }
        if lips.behind > bounds.lips_behind || lips.worst_depth > bounds.lip_depth {
            fail(
                "lips behind",
                format!("{lips:?}"),
                format!("{} / {}", bounds.lips_behind, bounds.lip_depth),
            );
        }
    }
    assert!(
        failures.is_empty(),
        "{label}: {} out of bounds:\n{}\nworst: {worst:?}",
        failures.len(),
        failures.join("\n")
    );
    // The grid reaches each part (a face whose parts were not found would pass anything).
    for part in Part::ALL {
        assert!(
            inspector.triangles(part) > 0,
            "{label}: no {} triangles",
            part.name()
        );
    }
    assert!(inspector.contacts().lid_vertices() > 0 && inspector.contacts().lip_points() > 0);
    eprintln!("{label}: {worst:?}");
}

#[test]
fn the_builtin_face_holds_together_over_the_pose_grid() {
    let face = fap_face::builtin::face().expect("the built-in face");
    grid_holds(
        "built-in",
        &face,
        &Bounds {
            // Goal 0 each. Measured today: skin 6 (joy i: under the outer corners of the
            // eyes; none in silence), lids 28 (a blink, the upper sheets; 4 in fear), lips
            // 30 (disgust a).
            folded: [6, 28, 30],
            // Goal SurfaceReport::STRETCH_LIMIT (3). Measured today: 6.56 (surprise a).
            stretch: 6.57,
            // The goal, met today.
            lids_inside: 0,
            lid_depth: 0.0,
            // The goal, met today (the smallest gap is 0.51, anger b: the brows sit 20
            // units above the eyes' centres).
            brow_gap_above: 0.0,
            // Goal 0. Measured today: 1 point, 0.036 mouth widths (anger f).
            lips_behind: 1,
            lip_depth: 0.037,
        },
    );
}

#[test]
fn song_holds_together_over_the_pose_grid() {
    let Some(path) = common::song() else { return };
    let face = Face::load(&path, LoadOptions::default()).expect("loads");
    grid_holds(
        "Song",
        &face,
        &Bounds {
            // Goal 0 each. Measured today: skin 15 (surprise a), lids 17 (anger b: the
            // lowered brows over the upper lids), lips 56 (disgust ai).
            folded: [15, 17, 56],
            // Goal SurfaceReport::STRETCH_LIMIT (3). Measured today: 17.96 (sadness i, the
            // mouth's corners, which Song's lower corners lower apart).
            stretch: 17.97,
            // The goal, met today (the lids slide over the eyeballs).
            lids_inside: 0,
            lid_depth: 0.0,
            // The goal, met today (the smallest gap is 0.35, anger b).
            brow_gap_above: 0.0,
            // Goal 0. Measured today: 6 points, 0.085 mouth widths (neutral u).
            lips_behind: 6,
            lip_depth: 0.085,
        },
    );
}
