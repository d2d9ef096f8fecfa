//! The Crystal TTVS "Song" head from `../shared/third_party/` (skipped, with a note, when
//! absent): VRML97 mesh, TinyXML-style .fdp, TGA textures.

mod common;
#[path = "../../../tests/support/fnv.rs"]
mod fnv;

use common::song;

use fap_face::{Face, FapuSource, LoadOptions};

#[test]
fn the_song_head_loads_and_binds() {
    let Some(path) = song() else { return };
    let face = Face::load(&path, LoadOptions::default()).expect("loads");
    let vertices: usize = face.meshes.iter().map(|m| m.vertex_count()).sum();
    let triangles: usize = face.meshes.iter().map(|m| m.triangles().len()).sum();
    println!(
        "Song: {} meshes, {vertices} vertices, {triangles} triangles, {} feature points bound",
        face.meshes.len(),
        face.points.len()
    );
    for m in &face.meshes {
        println!(
            "  {:28} {:6} vertices {:6} triangles texture {:?}",
            m.name(),
            m.vertex_count(),
            m.triangles().len(),
            m.texture
        );
    }
    for d in &face.diagnostics {
        println!("  {}: {}: {} [{}]", d.pos, d.severity, d.message, d.code);
    }
    // song.WRL has 10 `IndexedFaceSet`s (`grep -c IndexedFaceSet song.WRL`), each with
    // an `ImageTexture`, and song.fdp 53 `<fdp>` points (`grep -c '<fdp ' song.fdp`).
    assert_eq!(face.meshes.len(), 10);
    let names: Vec<&str> = face.meshes.iter().map(|m| m.name()).collect();
    assert!(
        names.contains(&"song_head-FACES") && names.contains(&"song_teeth_lower-FACES"),
        "{names:?}"
    );
    assert_eq!(face.points.len(), 53, "every feature point binds");
    assert!(!face.has_errors(), "{:#?}", face.diagnostics);
    for p in &face.points {
        let n = face.meshes[p.mesh].vertex_count();
        assert!(
            (p.vertex as usize) < n,
            "{}: control vertex {} of {n}",
            p.name,
            p.vertex
        );
        assert!(p.zone.iter().all(|&v| (v as usize) < n), "{}", p.name);
    }
    assert_eq!(face.fapu_source, FapuSource::File);
    // song.fdp's own `<fapu MNS0="13.9485">`, read as written.
    assert_eq!(face.fapu.mns0, 13.9485);
    assert!(
        face.textures.iter().all(Option::is_some),
        "all ten textures decode"
    );
    let front = face.textures[0].as_ref().expect("front.tga");
    assert_eq!((front.width, front.height), (512, 512));
    // The head spans about 120 units; its bounds must be finite and sensible.
    let (lo, hi) = face.meshes[0].bounds().expect("vertices");
    assert!(
        hi[1] - lo[1] > 50.0 && hi[1] - lo[1] < 500.0,
        "{lo:?} {hi:?}"
    );
}

/// Rendered from the front, the pixel at the upper lip (8.1) is lip red and the one at the
/// nose tip (9.3) is skin: the textures are oriented as Xface maps them.
#[cfg(feature = "render")]
#[test]
fn the_song_head_renders_with_its_textures_the_right_way_up() {
    use fap_face::render::{Projection, Renderer, View};
    let Some(path) = song() else { return };
    let face = Face::load(&path, LoadOptions::default()).expect("loads");
    let bounds = face.bounds().expect("vertices");
    let mut r = Renderer::new(256, 256).expect("size");
    r.clear([0, 0, 0]);
    let proj = Projection::fit(bounds, View::FRONT, 256, 256, 0.05);
    for (m, t) in face.meshes.iter().zip(&face.textures) {
        r.draw(m, m.positions(), m.normals(), t.as_ref(), &proj);
    }
    let pixel = |fp: (u8, u8)| {
        let id = fap_format::FeaturePointId::new(fp.0, fp.1).expect("feature point");
        let p = proj.project(face.feature_point_position(id).expect("bound"));
        let (x, y) = (p[0] as usize, p[1].round() as usize + 1);
        let i = (y * 256 + x) * 4;
        let d = r.pixmap().data();
        [d[i], d[i + 1], d[i + 2]]
    };
    let lip = pixel((8, 1));
    let nose = pixel((9, 3));
    assert!(
        i32::from(lip[0]) - i32::from(lip[1]) > 60,
        "upper lip {lip:?} is not red"
    );
    assert!(
        i32::from(nose[0]) - i32::from(nose[1]) < 60,
        "nose tip {nose:?} should be skin"
    );
    assert!(r.stats.drawn > 5000, "{:?}", r.stats);
}

/// Open jaw on the Song head under Xface's raw weights: the chin's control vertex (2.1,
/// vertex 23 of the head) moves straight down by FAP3 × MNS × 2 × 0.3 (its own
/// raised-cosine influence at distance 0), and a vertex outside every zone stays where it is.
#[test]
fn open_jaw_moves_the_chin_down_by_the_xface_amount() {
    use fap_face::deform::{DeformMode, DeformOptions, Deformer};
    let Some(path) = song() else { return };
    let face = Face::load(&path, LoadOptions::default().textures(false)).expect("loads");
    let deformer = Deformer::new(&face, DeformOptions::default().mode(DeformMode::Xface));
    assert_eq!(deformer.dropped, 0);
    let (head, mesh) = face.mesh("song_head-FACES").expect("head");
    let mut frame = fap_format::fap::Frame::new(0);
    frame
        .set(fap_format::FapId::OPEN_JAW, 713.0)
        .expect("a low-level FAP");
    let mut out = Vec::new();
    deformer.apply(&frame, head, mesh.positions(), &mut out);
    let rest = mesh.positions()[23];
    let moved = out[23];
    let expected = 713.0 * (13.9485 / 1024.0) * 2.0 * 0.3;
    assert!(
        (rest[1] - moved[1] - expected).abs() < 1e-3,
        "moved {} (expected {expected})",
        rest[1] - moved[1]
    );
    assert_eq!(
        (moved[0], moved[2]),
        (rest[0], rest[2]),
        "open_jaw moves along −y only"
    );
    let still = (0..mesh.vertex_count())
        .find(|&v| {
            !face
                .points
                .iter()
                .any(|p| p.mesh == head && p.zone.contains(&(v as u32)))
        })
        .expect("a vertex outside every zone");
    assert_eq!(out[still], mesh.positions()[still]);
    // Not-finite values never reach the vertices.
    frame
        .set(fap_format::FapId::OPEN_JAW, f32::NAN)
        .expect("a low-level FAP");
    deformer.apply(&frame, head, mesh.positions(), &mut out);
    assert!(out.iter().flatten().all(|v| v.is_finite()));
}

/// Xface mode is Xface's player: on Song, for frame 40 of Xface's own `anger.fap`, every
/// deformed vertex is bit for bit what the code before the standard mode (commit 5a3c631)
/// computed: the same hash came out of that build's `Deformer` with `Falloff::Xface`, and
/// renders of eleven frames of three streams on Song, and of the grid face, were
/// byte-identical between that build (`--xface-falloff`) and this one (`--deform xface`).
/// Since the head and eye rotations are one glam matrix (issue #13) instead of three
/// rotations one after the other, the rotated coordinates differ from that build's in the
/// last bits (at most 2e-5 on Song, whose head is about 200 units tall): the hash is this
/// build's, and guards against any other change.
#[test]
fn xface_mode_deforms_bit_for_bit_as_before() {
    use fap_face::deform::{DeformMode, DeformOptions, Deformer, Falloff};
    let Some(path) = song() else { return };
    let face = Face::load(&path, LoadOptions::default().textures(false)).expect("loads");
    let third_party = path
        .parent()
        .and_then(|p| p.parent())
        .and_then(|p| p.parent())
        .expect("third_party");
    let anger = std::fs::read(third_party.join("xface/faps/anger.fap")).expect("anger.fap");
    let stream = fap_format::fap::read(&anger[..]).expect("reads");
    let mut frame = stream.frames[40].clone();
    fap_format::fap::fill::left_right(&mut frame);
    fap_format::fap::fill::inner_outer(&mut frame, fap_format::fap::fill::FillRules::Standard);
    let opts = DeformOptions::default()
        .mode(DeformMode::Xface)
        .falloff(Falloff::Xface);
    let d = Deformer::new(&face, opts);
    // FNV-1a over the bits of every coordinate.
    let mut hash = fnv::EMPTY;
    let mut out = Vec::new();
    for (k, m) in face.meshes.iter().enumerate() {
        d.apply(&frame, k, m.positions(), &mut out);
        for c in out.iter().flatten() {
            hash = fnv::extend(hash, &c.to_bits().to_le_bytes());
        }
    }
    assert_eq!(hash, 0x3044_7cbc_b044_b10f, "got {hash:#018x}");
}

/// Song puts its inner and outer lip corners on one vertex (2.4 and 8.3 on 159, 2.5 and 8.4 on
/// 504), inside the inner corner's zone and outside the outer corner's: the outer corner is
/// read at the nearest vertex of its own zone, so that with the outer lip filled from the
/// inner the corner moves by the value, as the skin beside it does, instead of twice that.
#[test]
fn points_on_one_vertex_keep_their_own_sides() {
    use fap_face::deform::{DeformOptions, Deformer};
    use fap_format::FapId;
    use fap_format::fap::Frame;
    use fap_format::fap::fill::{self, FillRules};
    let Some(path) = song() else { return };
    let face = Face::load(&path, LoadOptions::default().textures(false)).expect("loads");
    let point = |name: &str| {
        face.points
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let (inner, outer) = (point("2.4"), point("8.3"));
    assert_eq!((inner.vertex, inner.file_vertex), (159, 159));
    assert_eq!(outer.file_vertex, 159);
    assert_ne!(outer.vertex, 159);
    let rest = face.meshes[outer.mesh].positions();
    let at = |v: u32| glam::Vec3::from(rest[v as usize]);
    assert!(at(outer.vertex).distance(at(159)) < 0.2);
    // FAP 6 (inner corner, sideways) with the outer corner filled from it.
    let d = Deformer::new(&face, DeformOptions::default());
    let mut frame = Frame::new(0);
    frame
        .set(FapId::new(6).expect("fap"), 200.0)
        .expect("low level");
    fill::inner_outer(&mut frame, FillRules::Standard);
    let mut out = Vec::new();
    d.apply(&frame, inner.mesh, rest, &mut out);
    let moved = |v: u32| out[v as usize][0] - rest[v as usize][0];
    let want = moved(inner.vertex);
    for v in [159, outer.vertex] {
        assert!(
            (moved(v) - want).abs() < 0.02 * want.abs(),
            "vertex {v} moves {}, the corner {want}",
            moved(v)
        );
    }
}
