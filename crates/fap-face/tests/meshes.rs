//! Meshes, textures and faces from the project's own fixtures.

use std::path::{Path, PathBuf};

use fap_face::{Face, FapuSource, LoadOptions, MeshLimits, load, texture};

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

#[test]
fn obj_with_material_and_texture() {
    let loaded = load::load(&fixture("mesh/quad.obj"), MeshLimits::default()).expect("valid");
    assert_eq!(loaded.meshes.len(), 1);
    let m = &loaded.meshes[0];
    assert_eq!(m.name(), "quad");
    assert_eq!(m.triangles().len(), 2);
    assert_eq!(m.tex_triangles().len(), 2);
    assert_eq!(m.texture.as_deref(), Some("skin.png"));
    assert_eq!(m.diffuse, [1.0, 0.5, 0.25]);
    let t = texture::load(&fixture("mesh/skin.png"), MeshLimits::default()).expect("png");
    assert_eq!((t.width, t.height), (2, 2));
    assert_eq!(&t.rgba[..4], &[255, 0, 0, 255]);
}

#[test]
fn tga_origin_is_honoured_and_textures_sample_as_xface_does() {
    // Both files hold the same picture: bottom row red, green; top row blue, white.
    for name in ["texture/bottom_up.tga", "texture/top_down.tga"] {
        let t = texture::load(&fixture(name), MeshLimits::default()).expect("tga");
        assert_eq!((t.width, t.height), (2, 2));
        // Row 0 is the top row.
        assert_eq!(
            &t.rgba[..8],
            &[0, 0, 255, 255, 255, 255, 255, 255],
            "{name}"
        );
        // As in Xface, (0, 0) is the top-left corner.
        assert_eq!(t.sample(0.1, 0.1), [0, 0, 255, 255], "{name}");
        assert_eq!(t.sample(0.9, 0.1), [255, 255, 255, 255], "{name}");
        assert_eq!(t.sample(0.1, 0.9), [255, 0, 0, 255], "{name}");
    }
    let bmp = texture::load(&fixture("face/skin.bmp"), MeshLimits::default()).expect("bmp");
    assert_eq!(bmp.sample(0.1, 0.9), [255, 0, 0, 255]);
    assert_eq!(bmp.sample(0.1, 0.1), [0, 0, 255, 255]);
}

#[test]
fn the_grid_face_binds_its_points() {
    let face = Face::load(fixture("face/grid.fdp"), LoadOptions::default()).expect("loads");
    assert!(!face.has_errors(), "{:#?}", face.diagnostics);
    assert_eq!(face.meshes.len(), 2);
    assert_eq!(face.meshes[0].name(), "grid-FACES");
    assert_eq!(face.meshes[1].name(), "grid.wrl_0");
    assert_eq!(face.meshes[0].triangles().len(), 32);
    assert_eq!(face.points.len(), 3);
    assert_eq!(face.points[2].mesh, 1);
    assert_eq!(face.fapu_source, FapuSource::File);
    assert_eq!(face.bindings, vec![(1, "Tongue".to_owned())]);
    assert!(face.textures[0].is_some(), "skin.bmp decodes");
    let jaw = fap_format::FeaturePointId::new(2, 1).expect("2.1");
    assert_eq!(face.feature_point_position(jaw), Some([0.0, -10.0, 5.0]));
}

#[test]
fn fapu_are_derived_when_the_file_has_none() {
    // A face whose points sit where the FAPU formulas look, and no <fapu>.
    let tmp = tempfile::tempdir().expect("temp dir");
    let dir = tmp.path();
    let wrl = "#VRML V2.0 utf8\nShape { geometry DEF skin IndexedFaceSet { coord Coordinate { point [\n\
        3 10 0, 3 8.4 0, 3.45 9.2 0, -3.45 9.2 0, 0 4.1 0, 0 1.1 0, 2.5 0.9 0, -2.5 0.9 0 ] }\n\
        coordIndex [ 0 1 2 -1 3 4 5 -1 5 6 7 -1 ] } }\n";
    std::fs::write(dir.join("skin.wrl"), wrl).expect("write");
    let items: String = [
        ("3.1", 0),
        ("3.3", 1),
        ("3.5", 2),
        ("3.6", 3),
        ("9.15", 4),
        ("2.2", 5),
        ("8.3", 6),
        ("8.4", 7),
    ]
    .iter()
    .map(|(n, i)| {
        format!("<fdp name=\"{n}\" index=\"{i}\" affects=\"skin\"><indices>{i}</indices></fdp>\n")
    })
    .collect();
    let fdp = format!(
        "<xfdp><head><file version=\"0.2\"/></head><source><entity alias=\"Rest\" category=\"Expression\"><mesh file=\"skin.wrl\" format=\"wrl\"/></entity></source>\n{items}</xfdp>\n"
    );
    std::fs::write(dir.join("skin.fdp"), fdp).expect("write");
    let face = Face::load(dir.join("skin.fdp"), LoadOptions::default()).expect("loads");
    assert_eq!(face.fapu_source, FapuSource::Derived);
    assert!(
        (face.fapu.mns0 - 3.0).abs() < 1e-5 && (face.fapu.es0 - 6.9).abs() < 1e-5,
        "{:?}",
        face.fapu
    );
}

/// Every `fixtures/bad/*_err.wrl` fails with the position and kind in its `.expected`.
#[test]
fn every_bad_wrl_fixture_fails_where_expected() {
    let dir = fixture("bad");
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("fixtures/bad")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    let mut mismatches = Vec::new();
    let mut checked = 0;
    for path in entries
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "wrl"))
    {
        let expected =
            std::fs::read_to_string(path.with_extension("expected")).expect("expected file");
        let got = match load::load(path, MeshLimits::default()) {
            Ok(_) => "accepted".to_owned(),
            Err(e) => {
                let kind = match &e {
                    fap_face::Error::Syntax { .. } => "syntax",
                    fap_face::Error::Invalid { .. } => "invalid",
                    fap_face::Error::Unsupported { .. } => "unsupported",
                    fap_face::Error::Limit { .. } => "limit",
                    _ => "other",
                };
                let p = e.pos().expect("a position");
                format!("{}:{} {kind}", p.line, p.column)
            }
        };
        if got != expected.trim() {
            mismatches.push(format!(
                "{}: expected {}, got {got}",
                path.display(),
                expected.trim()
            ));
        }
        checked += 1;
    }
    assert!(mismatches.is_empty(), "{}", mismatches.join("\n"));
    assert!(checked >= 12);
}
