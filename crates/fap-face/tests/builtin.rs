//! The built-in face: it binds every feature point it places, measures its FAPU, looks
//! like a face (rendered properties), opens its mouth under FAP 3 (showing its cavity, not
//! the background, when wide open) and closes its lids under FAP 19/20, and survives an
//! export to .fdp + .obj and a reload.

use fap_face::builtin;
use fap_face::deform::{DeformOptions, Deformer};
use fap_face::mesh::vertex_normals;
use fap_face::render::{Projection, Renderer, View};
use fap_face::{Face, FapuSource, LoadOptions};
use fap_format::fap::Frame;
use fap_format::{FapId, FeaturePointId, Severity};

fn render(face: &Face, frame: &Frame, view: View) -> Vec<u8> {
    let d = Deformer::new(face, DeformOptions::default());
    let mut r = Renderer::new(128, 128).expect("size");
    r.clear([0, 0, 0]);
    let proj = Projection::fit(face.bounds().expect("bounds"), view, 128, 128, 0.05);
    let mut pos = Vec::new();
    for (k, (m, t)) in face.meshes.iter().zip(&face.textures).enumerate() {
        d.apply(frame, k, m.positions(), &mut pos);
        let n = vertex_normals(&pos, m.triangles());
        r.draw(m, &pos, &n, t.as_ref(), &proj);
    }
    r.pixmap().data().to_vec()
}

fn frame(values: &[(u8, f32)]) -> Frame {
    let mut f = Frame::new(0);
    for &(n, v) in values {
        f.set(FapId::new(n).expect("fap"), v)
            .expect("a low-level FAP");
    }
    f
}

/// Pixels that differ between two renders inside a box (x0..x1, y0..y1) of 128x128.
fn changed(a: &[u8], b: &[u8], x0: usize, x1: usize, y0: usize, y1: usize) -> usize {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let i = (y * 128 + x) * 4;
            if a[i..i + 3] != b[i..i + 3] {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn every_point_binds_and_the_fapu_are_measured() {
    let face = builtin::face().expect("the built-in face builds");
    let errors: Vec<_> = face
        .diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
    let parsed =
        fap_format::fdp::Document::parse(&builtin::parts().expect("parts").fdp).expect("fdp");
    assert_eq!(face.points.len(), parsed.fdp().items.len());
    // The points every FAP of groups 2-5, 8 and 9 moves are there.
    for n in (3..=42).chain(51..=64) {
        let fap = FapId::new(n).expect("fap");
        if (23..=30).contains(&n) {
            continue; // eyeballs rotate as meshes; pupils are not modelled
        }
        if (51..=60).contains(&n) {
            continue; // outer lip FAPs act through the inner ones (fill rule)
        }
        assert!(
            face.points
                .iter()
                .any(|p| p.influences.iter().any(|i| i.fap == fap)),
            "FAP {n} moves nothing"
        );
    }
    for (g, i) in [(8, 1), (8, 3), (8, 4), (3, 5), (3, 6), (9, 15), (7, 1)] {
        assert!(
            face.feature_point_position(FeaturePointId::new(g, i).expect("fp"))
                .is_some()
        );
    }
    assert_eq!(face.fapu_source, FapuSource::File);
    let f = face.fapu;
    assert!(
        f.es0 > 50.0 && f.mns0 > 10.0 && f.mw0 > 30.0 && f.irisd0 > 8.0 && f.ens0 > 30.0,
        "{f:?}"
    );
}

#[test]
fn it_looks_like_a_face_and_moves_like_one() {
    let face = builtin::face().expect("builds");
    let rest = render(&face, &Frame::new(0), View::FRONT);
    let lit = rest.chunks(4).filter(|p| p[..3] != [0, 0, 0]).count();
    // The head fills a good part of the frame, and is inside it (black border).
    assert!(lit > 128 * 128 / 4, "{lit}");
    for x in 0..128 {
        assert_eq!(&rest[x * 4..x * 4 + 3], &[0, 0, 0], "top row");
    }
    let side = render(&face, &Frame::new(0), View::SIDE);
    assert!(side.chunks(4).filter(|p| p[..3] != [0, 0, 0]).count() > 128 * 128 / 5);
    // FAP 3 changes the mouth region, not the brows.
    let open = render(
        &face,
        &frame(&[(3, 600.0), (4, -60.0), (5, -40.0)]),
        View::FRONT,
    );
    let mouth = changed(&rest, &open, 44, 84, 70, 100);
    let brows = changed(&rest, &open, 30, 98, 20, 45);
    assert!(mouth > 100 && brows == 0, "mouth {mouth}, brows {brows}");
    // Brows move under 31-36, lids close under 19/20.
    let up = render(
        &face,
        &frame(&[(31, 250.0), (32, 250.0), (33, 250.0), (34, 250.0)]),
        View::FRONT,
    );
    assert!(changed(&rest, &up, 30, 98, 20, 50) > 40);
    let shut = render(&face, &frame(&[(19, 1150.0), (20, 1150.0)]), View::FRONT);
    assert!(changed(&rest, &shut, 30, 98, 35, 60) > 20);
}

#[test]
fn the_export_reloads_with_the_same_bindings() {
    let parts = builtin::parts().expect("parts");
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("builtin.fdp"), &parts.fdp).expect("write");
    std::fs::write(
        dir.path().join("builtin.obj"),
        fap_face::export::obj(&parts.meshes, "builtin.mtl"),
    )
    .expect("write");
    std::fs::write(
        dir.path().join("builtin.mtl"),
        fap_face::export::mtl(&parts.meshes),
    )
    .expect("write");
    for (m, t) in parts.meshes.iter().zip(&parts.textures) {
        if let (Some(n), Some(t)) = (&m.texture, t) {
            std::fs::write(dir.path().join(n), fap_face::export::png(t).expect("png"))
                .expect("write");
        }
    }
    let loaded = Face::load(dir.path().join("builtin.fdp"), LoadOptions::default()).expect("loads");
    let built = builtin::face().expect("builds");
    assert_eq!(loaded.points.len(), built.points.len());
    for (a, b) in loaded.points.iter().zip(&built.points) {
        assert_eq!((a.vertex, &a.zone), (b.vertex, &b.zone), "{}", a.name);
        let pa = loaded.meshes[a.mesh].positions()[a.vertex as usize];
        let pb = built.meshes[b.mesh].positions()[b.vertex as usize];
        assert!((0..3).all(|i| (pa[i] - pb[i]).abs() < 1e-3), "{}", a.name);
    }
    assert!(loaded.textures.iter().filter(|t| t.is_some()).count() >= 3);
}

/// The name of the mesh whose surface is frontmost (largest z, the front view's depth) at
/// (x, y), if any covers it.
fn frontmost(face: &Face, x: f32, y: f32) -> Option<&str> {
    let mut best: Option<(f32, &str)> = None;
    for m in &face.meshes {
        let p = m.positions();
        for t in m.triangles() {
            let [a, b, c] = t.map(|i| p[i as usize]);
            let det = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1]);
            if det.abs() < 1e-9 {
                continue;
            }
            let l1 = ((b[1] - c[1]) * (x - c[0]) + (c[0] - b[0]) * (y - c[1])) / det;
            let l2 = ((c[1] - a[1]) * (x - c[0]) + (a[0] - c[0]) * (y - c[1])) / det;
            let l3 = 1.0 - l1 - l2;
            if l1 < 0.0 || l2 < 0.0 || l3 < 0.0 {
                continue;
            }
            let z = l1 * a[2] + l2 * b[2] + l3 * c[2];
            if best.is_none_or(|(bz, _)| z > bz) {
                best = Some((z, m.name()));
            }
        }
    }
    best.map(|(_, name)| name)
}

/// Seen from the front at rest, the eyeball fills the eye opening from corner to corner
/// (no skin in front of it; the head's curve would otherwise hide the inner side and the
/// iris would look crossed), and the lids cover it above and below.
#[test]
fn the_eye_openings_show_the_whole_eyeball_and_the_lids_frame_it() {
    let face = builtin::face().expect("builds");
    for (k, [ex, ey]) in builtin::EYE_CENTRES.into_iter().enumerate() {
        let ball = if k == 0 {
            "eyeball_left"
        } else {
            "eyeball_right"
        };
        let side = if k == 0 { "left" } else { "right" };
        for i in -20..=20 {
            let x = ex + 0.5 * i as f32;
            let got = frontmost(&face, x, ey);
            assert_eq!(got, Some(ball), "at x = {x}, y = {ey}: {got:?}");
            for dy in [-1.5f32, 1.5] {
                assert_eq!(frontmost(&face, ex + 0.25 * i as f32, ey + dy), Some(ball));
            }
        }
        // Above the iris's top and below its bottom: the lids.
        let upper = format!("lid_upper_{side}");
        let lower = format!("lid_lower_{side}");
        assert_eq!(
            frontmost(&face, ex, ey + builtin::IRIS_RADIUS),
            Some(upper.as_str())
        );
        assert_eq!(
            frontmost(&face, ex, ey - builtin::IRIS_RADIUS - 1.0),
            Some(lower.as_str())
        );
    }
}

/// The teeth form an arch: their ends lie well behind their middle, so that the corners of
/// an open mouth show the dark of the mouth rather than the flat end of a white box.
#[test]
fn the_teeth_recede_toward_the_mouth_corners() {
    let face = builtin::face().expect("builds");
    for name in ["teeth_upper", "teeth_lower"] {
        let (_, m) = face.mesh(name).expect("teeth");
        let (_, hi) = m.bounds().expect("bounds");
        // The lower teeth's far anchor vertex (see the crate docs) is not a tooth.
        let teeth = m.positions().iter().filter(|p| p[1] > -1000.0);
        let front_at = |x: f32| {
            teeth
                .clone()
                .filter(|p| (p[0] - x).abs() < 0.5)
                .map(|p| p[2])
                .fold(f32::MIN, f32::max)
        };
        let (middle, end) = (front_at(0.0), front_at(hi[0]));
        assert!(middle - end >= 5.0, "{name}: middle {middle}, end {end}");
    }
}

/// Under a full blink the upper lids close, while the bands of each lid sheet that lie on
/// the skin past the eye's corners and past the sheet's far row stay where they are (the
/// lid's zone is the sheet without them), so the lid never pulls away from the skin.
#[test]
fn a_blink_moves_the_lids_but_not_their_bands_on_the_skin() {
    let face = builtin::face().expect("builds");
    let d = Deformer::new(&face, DeformOptions::default());
    let shut = frame(&[(19, 1150.0), (20, 1150.0)]);
    for (k, [ex, _]) in builtin::EYE_CENTRES.into_iter().enumerate() {
        let side = if k == 0 { "left" } else { "right" };
        let (index, lid) = face.mesh(&format!("lid_upper_{side}")).expect("upper lid");
        let mut moved = Vec::new();
        d.apply(&shut, index, lid.positions(), &mut moved);
        let top = lid
            .positions()
            .iter()
            .map(|p| p[1])
            .fold(f32::MIN, f32::max);
        let (mut band, mut edge_drop) = (0, 0.0f32);
        for (rest, now) in lid.positions().iter().zip(&moved) {
            let past_corner = (rest[0] - ex).abs() > 14.0;
            if past_corner || rest[1] > top - 0.01 {
                band += 1;
                assert_eq!(rest, now, "a band vertex moved: {rest:?} -> {now:?}");
            } else {
                edge_drop = edge_drop.max(rest[1] - now[1]);
            }
        }
        assert!(band >= 20, "{side}: {band} band vertices");
        assert!(edge_drop > 5.0, "{side}: the lid drops {edge_drop} units");
    }
}

/// A mouth opened as far as speech and an expression open it together (a surprised /a/:
/// the jaw down about 1000 FAPU, the lower lip a little further) shows the mouth cavity, the
/// teeth or the tongue through the lips, never the background behind the head.
#[test]
fn a_wide_open_mouth_shows_no_background() {
    let face = builtin::face().expect("the built-in face");
    let d = Deformer::new(&face, DeformOptions::default());
    let size = 256;
    let background = [0, 255, 0];
    let mut r = Renderer::new(size, size).expect("size");
    r.clear(background);
    let proj = Projection::fit(
        face.bounds().expect("bounds"),
        View::FRONT,
        size,
        size,
        0.05,
    );
    let wide = frame(&[
        (3, 1000.0),
        (4, -200.0),
        (5, -110.0),
        (8, -120.0),
        (9, -120.0),
        (10, -170.0),
        (11, -170.0),
    ]);
    let mut pos = Vec::new();
    for (k, (m, t)) in face.meshes.iter().zip(&face.textures).enumerate() {
        d.apply(&wide, k, m.positions(), &mut pos);
        let n = vertex_normals(&pos, m.triangles());
        r.draw(m, &pos, &n, t.as_ref(), &proj);
    }
    // The box from the lip corners across, and from the upper lip down to the chin.
    let at = |name: &str| {
        let id: FeaturePointId = name.parse().expect("a feature point");
        proj.project(face.feature_point_position(id).expect("bound"))
    };
    let (left, right, upper, chin) = (at("8.4"), at("8.3"), at("8.1"), at("2.1"));
    let (x0, x1) = (
        left[0].min(right[0]) as usize,
        left[0].max(right[0]) as usize,
    );
    let (y0, y1) = (
        upper[1].min(chin[1]) as usize,
        upper[1].max(chin[1]) as usize,
    );
    let data = r.pixmap().data();
    let mut seen = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let i = (y * size as usize + x) * 4;
            if data[i..i + 3] == background {
                seen += 1;
            }
        }
    }
    assert!(
        x1 > x0 + 10 && y1 > y0 + 10,
        "the mouth box {x0}..{x1} x {y0}..{y1}"
    );
    assert_eq!(seen, 0, "{seen} background pixels show through the mouth");
}

/// A blink (FAP 19/20 at 1150 IRISD, the generator's) closes each eye from corner to corner,
/// and the upper lid's free edge comes down as far as the opening asks at each column, not
/// the same everywhere: at every column of the opening it ends at or below the lower lid's
/// edge, and at most 1.5 units below it (the middle's 1.2, the 12 % past closed of 1150
/// IRISD, and 0.3). A lid that came down by the middle's amount everywhere slid 2.1 units
/// past the lower lid toward the corners and sheared against its fixed side bands there,
/// which showed a rectangle around each closed eye.
#[test]
fn a_blink_closes_the_eye_along_its_opening() {
    let face = builtin::face().expect("the built-in face");
    let d = Deformer::new(&face, DeformOptions::default());
    let blink = frame(&[(19, 1150.0), (20, 1150.0)]);
    // The free edge of a sheet: for each column (x at rest), the lowest vertex of an upper
    // sheet or the highest of a lower one, at rest and in the blink.
    let edge = |name: &str, upper: bool| -> Vec<(f32, f32, f32)> {
        let (k, m) = face.mesh(name).expect("a lid sheet");
        let mut moved = Vec::new();
        d.apply(&blink, k, m.positions(), &mut moved);
        let mut columns: Vec<(f32, f32, f32)> = Vec::new();
        for (p, q) in m.positions().iter().zip(&moved) {
            match columns.iter_mut().find(|c| (c.0 - p[0]).abs() < 1e-3) {
                Some(c) if (upper && p[1] < c.1) || (!upper && p[1] > c.1) => {
                    *c = (p[0], p[1], q[1])
                }
                Some(_) => {}
                None => columns.push((p[0], p[1], q[1])),
            }
        }
        columns
    };
    for side in ["left", "right"] {
        let upper = edge(&format!("lid_upper_{side}"), true);
        let lower = edge(&format!("lid_lower_{side}"), false);
        let mut columns = 0;
        for &(x, rest, closed) in &upper {
            let Some(&(_, low, _)) = lower.iter().find(|c| (c.0 - x).abs() < 1e-3) else {
                continue;
            };
            if rest - low <= 0.0 {
                continue;
            }
            columns += 1;
            let past = low - closed;
            assert!(
                (0.0..=1.5).contains(&past),
                "{side} eye, column x = {x}: the closed upper lid ends {past:.2} units past the lower"
            );
        }
        assert!(
            columns >= 5,
            "{side} eye: {columns} columns of the opening found"
        );
    }
}
