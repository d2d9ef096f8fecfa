//! glTF heads built here, with names, a node hierarchy and transforms of their own: loaded,
//! posed by FAP frames and checked against positions computed independently (the
//! transforms composed with glam from the TRS and matrices written into the file).

#[path = "support/glb_builder.rs"]
mod glb_builder;

use fap_face::load::gltf::{self, Family, GlbOptions, Kind, Shape};
use fap_face::render::{Camera, Scene, View};
use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::fap::fill;
use fap_format::rig::{ArkitMap, ArkitShape, OculusViseme};
use glam::{Mat3, Mat4, Quat, Vec3};
use glb_builder::{MeshSpec, NodeSpec, Place, Prim, build, grid, small, two_primitives};

fn fap(n: u8) -> FapId {
    FapId::new(n).expect("a FAP")
}

/// The skin: a 5 × 5 grid with four targets: `blendShape1.jawOpen` lowers the bottom row,
/// `mouthSmileLeft` pulls the left half up, `eyeBlinkLeft` moves the top row, and
/// `Key 7` (no rig's name) moves everything.
fn skin() -> (MeshSpec, Vec<Vec<[f32; 3]>>) {
    let (positions, indices) = grid(5);
    let n = positions.len();
    let jaw: Vec<[f32; 3]> = (0..n)
        .map(|i| if i < 5 { [0.0, -0.4, 0.1] } else { [0.0; 3] })
        .collect();
    let smile: Vec<[f32; 3]> = positions
        .iter()
        .map(|p| {
            if p[0] > 0.0 {
                [0.05, 0.1, 0.0]
            } else {
                [0.0; 3]
            }
        })
        .collect();
    let blink: Vec<[f32; 3]> = (0..n)
        .map(|i| if i >= 20 { [0.0, -0.2, 0.0] } else { [0.0; 3] })
        .collect();
    let other: Vec<[f32; 3]> = vec![[1.0, 1.0, 1.0]; n];
    let targets = vec![jaw, smile, blink, other];
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets: targets.clone(),
            uv: None,
        }],
        target_names: [
            "blendShape1.jawOpen",
            "mouthSmileLeft",
            "eyeBlinkLeft",
            "Key 7",
        ]
        .map(str::to_owned)
        .to_vec(),
    };
    (mesh, targets)
}

/// A small eye: a triangle around its node's origin, no targets of its own... glTF wants
/// every primitive of a mesh to have the same targets, not every mesh, so it has none.
fn eye() -> MeshSpec {
    MeshSpec {
        prims: vec![Prim {
            positions: vec![[-0.1, -0.1, 0.05], [0.1, -0.1, 0.05], [0.0, 0.1, 0.05]],
            indices: vec![0, 1, 2],
            targets: Vec::new(),
            uv: None,
        }],
        target_names: Vec::new(),
    }
}

/// The transforms: `Armature` (TRS: moved, turned 90° about y, scaled 2) > `Neck` (a
/// matrix: moved up, scaled 0.5 in x) > `Head` (the skin) > `EyeLeft`, `EyeRight` (moved
/// to the eyes); and `Props`, an empty node.
struct Rig {
    armature: Mat4,
    neck: Mat4,
    eye_left: Mat4,
    eye_right: Mat4,
}

fn transforms() -> Rig {
    Rig {
        armature: Mat4::from_scale_rotation_translation(
            Vec3::splat(2.0),
            Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            Vec3::new(0.0, 1.5, -3.0),
        ),
        neck: Mat4::from_cols_array(&[
            0.5, 0.0, 0.0, 0.0, //
            0.0, 1.0, 0.0, 0.0, //
            0.0, 0.0, 1.0, 0.0, //
            0.0, 0.25, 0.0, 1.0,
        ]),
        eye_left: Mat4::from_translation(Vec3::new(0.5, 0.5, 0.2)),
        eye_right: Mat4::from_translation(Vec3::new(-0.5, 0.5, 0.2)),
    }
}

fn head_glb() -> Vec<u8> {
    let (skin, _) = skin();
    let t = transforms();
    let q = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let mut props = NodeSpec::new("Props");
    props.place = Place::Trs([9.0, 9.0, 9.0], [0.0, 0.0, 0.0, 1.0], [1.0; 3]);
    let mut armature = NodeSpec::new("Armature");
    armature.children = vec![2];
    armature.place = Place::Trs([0.0, 1.5, -3.0], [q.x, q.y, q.z, q.w], [2.0; 3]);
    let mut neck = NodeSpec::new("Neck");
    neck.children = vec![3];
    neck.place = Place::Matrix(t.neck.to_cols_array());
    let mut head = NodeSpec::new("Head");
    head.mesh = Some(0);
    head.children = vec![4, 5];
    let mut left = NodeSpec::new("EyeLeft");
    left.mesh = Some(1);
    left.place = Place::Trs([0.5, 0.5, 0.2], [0.0, 0.0, 0.0, 1.0], [1.0; 3]);
    let mut right = NodeSpec::new("EyeRight");
    right.mesh = Some(1);
    right.place = Place::Trs([-0.5, 0.5, 0.2], [0.0, 0.0, 0.0, 1.0], [1.0; 3]);
    build(
        &[skin, eye()],
        &[props, armature, neck, head, left, right],
        &[0, 1],
        None,
    )
    .to_bytes()
}

fn close(a: [f32; 3], b: Vec3, what: &str) {
    assert!(
        (Vec3::from(a) - b).length() < 1e-4,
        "{what}: {a:?}, expected {b:?}"
    );
}

#[test]
fn a_built_head_is_placed_by_its_whole_hierarchy() {
    let head = gltf::from_slice(&head_glb(), GlbOptions::default()).expect("a head");
    assert_eq!(head.meshes.len(), 3, "the skin and two eyes");
    let t = transforms();
    let skin_world = t.armature * t.neck;
    let (skin_spec, _) = skin();
    for (p, q) in head.meshes[0]
        .positions()
        .iter()
        .zip(&skin_spec.prims[0].positions)
    {
        close(
            *p,
            skin_world.transform_point3(Vec3::from(*q)),
            "skin vertex",
        );
    }
    let eye_world = skin_world * t.eye_left;
    close(
        head.meshes[1].positions()[2],
        eye_world.transform_point3(Vec3::new(0.0, 0.1, 0.05)),
        "left eye",
    );
    assert_eq!(head.eyes, [vec![1], vec![2]]);
    // The Head node's origin is the head's pivot; each eye turns about its node's origin.
    close(
        head.head_pivot,
        skin_world.transform_point3(Vec3::ZERO),
        "head pivot",
    );
    // The eye node is at z = 0.2 and its triangle at 0.05 in front: the origin is outside
    // the flat triangle's bounds, so the pivot is the bounds' centre.
    let pivot = head.eye_pivots[0].expect("a left eye");
    let lo = head.meshes[1].bounds().expect("bounds");
    close(
        pivot,
        Vec3::from(lo.0).midpoint(Vec3::from(lo.1)),
        "eye pivot",
    );
    // The names: the prefix is dropped; the unknown name drives nothing.
    let shapes = head.shapes();
    assert!(shapes.contains(&Shape::Arkit(ArkitShape::JawOpen)));
    assert!(shapes.contains(&Shape::Arkit(ArkitShape::MouthSmileLeft)));
    assert_eq!(shapes.len(), 3);
    // The turned, scaled transform keeps the front counter-clockwise.
    let (face, rig) = head.into_face().expect("a face");
    assert_eq!(rig.family(), Family::Arkit);
    let missing = rig.missing();
    assert_eq!(missing.len(), 49);
    assert!(missing.contains(&Shape::Arkit(ArkitShape::CheekPuff)));
    assert!(!missing.contains(&Shape::Arkit(ArkitShape::JawOpen)));
    assert_eq!(face.meshes.len(), 3);
}

#[test]
fn frames_pose_the_targets_head_and_eyes_as_computed_by_hand() {
    let head = gltf::from_slice(&head_glb(), GlbOptions::default()).expect("a head");
    let (face, rig) = head.into_face().expect("a face");
    let mut scene = Scene::with_rig(face, rig).expect("vertices");
    let mut frame = Frame::new(0);
    frame.set(fap(3), 512.0).expect("open_jaw");
    frame.set(fap(12), 200.0).expect("raise_l_cornerlip");
    frame.set(fap(49), 20_000.0).expect("head_yaw");
    frame.set(fap(23), -30_000.0).expect("yaw_l_eyeball");
    let posed = scene.pose(&frame).to_vec();

    // The weights, from the same mapping, of the frame as the scene fills it.
    let mut filled = frame.clone();
    fill::standard(&mut filled);
    let w = ArkitMap::standard().to_arkit(&filled);
    let (jaw, smile, blink) = (
        w.weight(ArkitShape::JawOpen),
        w.weight(ArkitShape::MouthSmileLeft),
        w.weight(ArkitShape::EyeBlinkLeft),
    );
    assert!(jaw > 0.3 && smile > 0.1, "jaw {jaw}, smile {smile}");

    let t = transforms();
    let skin_world = t.armature * t.neck;
    let linear = Mat3::from_mat4(skin_world);
    let pivot = skin_world.transform_point3(Vec3::ZERO);
    let head_turn = Mat3::from_rotation_y(0.2);
    let (spec, targets) = skin();
    for (i, (p, q)) in posed[0].iter().zip(&spec.prims[0].positions).enumerate() {
        let moved = skin_world.transform_point3(Vec3::from(*q))
            + linear
                * (jaw * Vec3::from(targets[0][i])
                    + smile * Vec3::from(targets[1][i])
                    + blink * Vec3::from(targets[2][i]));
        close(*p, pivot + head_turn * (moved - pivot), "skin vertex");
    }
    // The left eye turns by FAP 23 about its pivot, then with the head.
    let eye_world = skin_world * t.eye_left;
    let corners = [[-0.1, -0.1, 0.05], [0.1, -0.1, 0.05], [0.0, 0.1, 0.05]]
        .map(|c| eye_world.transform_point3(Vec3::from(c)));
    let (lo, hi) = corners.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), c| {
        (lo.min(*c), hi.max(*c))
    });
    let eye_pivot = lo.midpoint(hi);
    let eye_turn = Mat3::from_rotation_y(-0.3);
    for (p, c) in posed[1].iter().zip(corners) {
        let turned = eye_pivot + eye_turn * (c - eye_pivot);
        close(*p, pivot + head_turn * (turned - pivot), "left eye");
    }
    // The right eye has no gaze in this frame: it turns with the head only.
    let right = (skin_world * t.eye_right).transform_point3(Vec3::new(0.0, 0.1, 0.05));
    close(
        posed[2][2],
        pivot + head_turn * (right - pivot),
        "right eye",
    );

    // And it renders: the armature turned the face toward +x, the face's left.
    let camera = Camera::new(64, 64).with_view(View::SIDE);
    let image = scene.render(&frame, &camera).expect("size");
    assert_eq!(image.width(), 64);
    assert!(scene.stats().drawn > 10, "{:?}", scene.stats());
}

fn viseme_glb() -> Vec<u8> {
    let (positions, indices) = grid(3);
    let n = positions.len();
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets: vec![vec![[0.0, -0.3, 0.0]; n], vec![[0.0, 0.1, 0.0]; n]],
            uv: None,
        }],
        target_names: vec!["viseme_aa".to_owned(), "viseme_PP".to_owned()],
    };
    let mut node = NodeSpec::new("Wolf3D_Head");
    node.mesh = Some(0);
    build(&[mesh], &[node], &[0], None).to_bytes()
}

#[test]
fn a_viseme_head_is_driven_by_its_oculus_targets() {
    let glb = viseme_glb();
    let (face, rig) = gltf::from_slice(&glb, GlbOptions::default())
        .expect("a head")
        .into_face()
        .expect("a face");
    assert_eq!(rig.family(), Family::Oculus);
    assert_eq!(rig.missing().len(), OculusViseme::COUNT - 2);
    let rest = face.meshes[0].positions()[0];
    let mut scene = Scene::with_rig(face, rig).expect("vertices");
    let mut open = Frame::new(0);
    open.set(fap(3), 700.0).expect("open_jaw");
    let y = scene.pose(&open)[0][0][1];
    assert!(
        y < rest[1] - 0.05,
        "the aa target opens: {y} vs {}",
        rest[1]
    );
}

fn vrm0_glb() -> Vec<u8> {
    let (positions, indices) = grid(3);
    let n = positions.len();
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets: vec![vec![[0.0, -0.3, 0.0]; n]],
            uv: None,
        }],
        target_names: Vec::new(),
    };
    let mut node = NodeSpec::new("Face");
    node.mesh = Some(0);
    let mut glb = build(&[mesh], &[node], &[0], None);
    glb.json = glb.json.replacen(
        "{\"asset\"",
        "{\"extensionsUsed\":[\"VRM\"],\"extensions\":{\"VRM\":{\"blendShapeMaster\":{\"blendShapeGroups\":[{\"name\":\"A\",\"presetName\":\"a\",\"binds\":[{\"mesh\":0,\"index\":0,\"weight\":100}]}]}}},\"asset\"",
        1,
    );
    glb.to_bytes()
}

#[test]
fn a_vrm0_head_is_driven_through_its_blend_shape_groups() {
    let head = gltf::from_slice(&vrm0_glb(), GlbOptions::default()).expect("a head");
    let (face, rig) = head.into_face().expect("a face");
    assert_eq!(rig.family(), Family::Vrm);
    let rest = face.meshes[0].positions()[0];
    let mut scene = Scene::with_rig(face, rig).expect("vertices");
    let mut open = Frame::new(0);
    open.set(fap(3), 700.0).expect("open_jaw");
    let y = scene.pose(&open)[0][0][1];
    assert!(y < rest[1] - 0.05, "the aa group opens: {y} vs {}", rest[1]);
}

fn kind(bytes: &[u8]) -> Kind {
    gltf::from_slice(bytes, GlbOptions::default())
        .expect_err("a bad head")
        .kind()
}

#[test]
fn bad_heads_are_refused_with_their_kind() {
    let good = small().to_bytes();
    assert!(gltf::from_slice(&good, GlbOptions::default()).is_ok());
    // Cut anywhere: an error, never a panic.
    for cut in 0..good.len() {
        assert!(
            gltf::from_slice(&good[..cut], GlbOptions::default()).is_err(),
            "cut at {cut}"
        );
    }
    assert_eq!(kind(&good[..good.len() - 10]), Kind::Truncated);
    let mut magic = good.clone();
    magic[..4].copy_from_slice(b"GLTF");
    assert_eq!(kind(&magic), Kind::Magic);
    let mut g = small();
    g.json = g.json.replacen("\"count\":4,", "\"count\":400,", 1);
    assert_eq!(kind(&g.to_bytes()), Kind::Range);
    let mut g = small();
    let len = g.bin.len();
    g.json = g.json.replace(
        &format!("\"buffers\":[{{\"byteLength\":{len}}}]"),
        "\"buffers\":[{\"byteLength\":4294967296}]",
    );
    assert_eq!(kind(&g.to_bytes()), Kind::Range);
    let mut g = small();
    g.bin[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
    assert_eq!(kind(&g.to_bytes()), Kind::NonFinite);
    // A primitive naming an accessor that is not there (found by the glb_load fuzz target:
    // the gltf crate's own validation panicked on it).
    let mut g = small();
    g.json = g.json.replacen("\"POSITION\":0", "\"POSITION\":99", 1);
    assert!(g.json.contains("\"POSITION\":99"));
    assert_eq!(kind(&g.to_bytes()), Kind::Range);
    // An image in a buffer view with no MIME type (the gltf crate's Image::source
    // panicked on it; found by the glb_load fuzz target).
    let mut g = small();
    assert!(g.json.starts_with('{') && !g.json.contains("\"images\""));
    g.json = g.json.replacen('{', "{\"images\":[{\"bufferView\":0}],", 1);
    assert_eq!(kind(&g.to_bytes()), Kind::Invalid);
    // Finite but past any head (found by the glb_load fuzz target: such a vertex plus a
    // displacement overflowed to infinity when posed).
    let mut g = small();
    g.bin[0..4].copy_from_slice(&3.0e38f32.to_le_bytes());
    assert_eq!(kind(&g.to_bytes()), Kind::NonFinite);
    let mut g = small();
    g.json = g.json.replace(",\"targets\":[{\"POSITION\":2}]", "");
    assert_eq!(kind(&g.to_bytes()), Kind::NoTargets);
    // Two primitives, one with a target and one without.
    let g = two_primitives();
    assert_eq!(kind(&g.to_bytes()), Kind::TargetCount);
    // Unknown names only: nothing could drive it.
    let mut g = small();
    g.json = g.json.replace("\"jawOpen\"", "\"Key 1\"");
    assert_eq!(kind(&g.to_bytes()), Kind::NoTargets);
}

/// `small()` with its morph target stored sparse, substituting vertices `indices` (u16).
fn sparse_target(indices: &[u16]) -> Vec<u8> {
    let mut g = small();
    let mut json: serde_json::Value = serde_json::from_str(&g.json).expect("json");
    let views = json["bufferViews"].as_array().expect("views").len();
    let at = g.bin.len();
    for i in indices {
        g.bin.extend_from_slice(&i.to_le_bytes());
    }
    while !g.bin.len().is_multiple_of(4) {
        g.bin.push(0);
    }
    let values_at = g.bin.len();
    for _ in indices {
        for c in [0.0f32, -0.1, 0.0] {
            g.bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let views_json = json["bufferViews"].as_array_mut().expect("views");
    views_json
        .push(serde_json::json!({"buffer": 0, "byteOffset": at, "byteLength": 2 * indices.len()}));
    views_json.push(
        serde_json::json!({"buffer": 0, "byteOffset": values_at, "byteLength": 12 * indices.len()}),
    );
    let accessors = json["accessors"].as_array_mut().expect("accessors");
    accessors.push(serde_json::json!({
        "componentType": 5126, "count": 4, "type": "VEC3",
        "sparse": {
            "count": indices.len(),
            "indices": {"bufferView": views, "componentType": 5123},
            "values": {"bufferView": views + 1}
        }
    }));
    let sparse = accessors.len() - 1;
    json["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = sparse.into();
    json["buffers"][0]["byteLength"] = g.bin.len().into();
    g.json = json.to_string();
    g.to_bytes()
}

#[test]
fn sparse_indices_must_strictly_increase() {
    let head = gltf::from_slice(&sparse_target(&[1, 3]), GlbOptions::default()).expect("a head");
    assert_eq!(head.targets[0][0].indices, [1, 3]);
    for bad in [&[3u16, 1][..], &[2, 2]] {
        let err = gltf::from_slice(&sparse_target(bad), GlbOptions::default())
            .expect_err("indices that do not increase");
        assert_eq!(err.kind(), Kind::Invalid, "{bad:?}: {err}");
        assert!(err.to_string().contains("strictly increase"), "{err}");
    }
}

#[test]
fn a_mesh_many_nodes_draw_is_counted_for_each_against_max_elements() {
    // One small mesh (4 vertices, 6 corners, 4 displacements) drawn by 50 nodes: 700
    // elements, past a budget of 600, and within one of 800.
    let (positions, indices) = grid(2);
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets: vec![vec![[0.0, -0.1, 0.0]; 4]],
            uv: None,
        }],
        target_names: vec!["jawOpen".to_owned()],
    };
    let mut nodes: Vec<NodeSpec> = (0..50)
        .map(|i| {
            let mut n = NodeSpec::new(&format!("part{i}"));
            n.mesh = Some(0);
            n
        })
        .collect();
    let mut root = NodeSpec::new("Head");
    root.children = (0..50).collect();
    nodes.push(root);
    let bytes = build(&[mesh], &nodes, &[50], None).to_bytes();
    let tight = GlbOptions::default().max_elements(600);
    let err = gltf::from_slice(&bytes, tight).expect_err("past the budget");
    assert_eq!(err.kind(), Kind::Limit, "{err}");
    let head =
        gltf::from_slice(&bytes, GlbOptions::default().max_elements(800)).expect("within it");
    assert_eq!(head.meshes.len(), 50);
}

fn textured_glb() -> Vec<u8> {
    let mut png = Vec::new();
    let img = image::RgbaImage::from_fn(2, 2, |x, _| {
        image::Rgba([if x == 0 { 255 } else { 0 }, 0, 0, 255])
    });
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("png");
    let (positions, indices) = grid(2);
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets: vec![vec![[0.0, -0.1, 0.0]; 4]],
            uv: Some(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]),
        }],
        target_names: vec!["jawOpen".to_owned()],
    };
    let mut node = NodeSpec::new("Head");
    node.mesh = Some(0);
    build(&[mesh], &[node], &[0], Some(&png)).to_bytes()
}

#[test]
fn an_embedded_png_is_the_texture() {
    let head = gltf::from_slice(&textured_glb(), GlbOptions::default()).expect("a head");
    let t = head.textures[0].as_ref().expect("a texture");
    assert_eq!((t.width, t.height), (2, 2));
    assert_eq!(&t.rgba[..4], &[255, 0, 0, 255]);
    assert_eq!(head.meshes[0].texcoords().len(), 4);
    assert!(head.warnings.is_empty(), "{:?}", head.warnings);
}

/// `fixtures/glb/`: the heads above, for the programs' tests and the fuzzer's seeds. They
/// are rewritten with `UPDATE_FIXTURES=1`.
#[test]
fn the_glb_fixtures_are_the_heads_built_here() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/glb");
    let update = std::env::var_os("UPDATE_FIXTURES").is_some();
    for (name, bytes) in [
        ("head_001.glb", head_glb()),
        ("visemes_001.glb", viseme_glb()),
        ("vrm0_001.glb", vrm0_glb()),
        ("textured_001.glb", textured_glb()),
    ] {
        let path = dir.join(name);
        if update {
            std::fs::create_dir_all(&dir).expect("fixtures/glb");
            std::fs::write(&path, &bytes).expect("write");
        }
        let on_disk = std::fs::read(&path).unwrap_or_default();
        assert!(
            on_disk == bytes,
            "{name} is out of date: UPDATE_FIXTURES=1 cargo test -p fap-face --test glb_head"
        );
    }
}
