//! glTF heads built here, with names, a node hierarchy and transforms of their own: loaded,
//! posed by FAP frames and checked against positions computed independently (the
//! transforms composed with glam from the TRS and matrices written into the file).

#[path = "support/glb_builder.rs"]
mod glb_builder;

use ::gltf as gltf_crate;
use fap_face::avatar::{Error as AvatarError, HeadBake};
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
    // ARKit's 52 shapes but the three the skin has (jawOpen, mouthSmileLeft, eyeBlinkLeft).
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

/// A 3×3 grid mesh on a node named Face, one morph target a displacement of every vertex
/// by `targets[k]`, with `extension` (JSON members ending in a comma) at the top of its JSON.
fn face_grid_with_extension(targets: &[[f32; 3]], extension: &str) -> Vec<u8> {
    let (positions, indices) = grid(3);
    let n = positions.len();
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets: targets.iter().map(|d| vec![*d; n]).collect(),
            uv: None,
        }],
        target_names: Vec::new(),
    };
    let mut node = NodeSpec::new("Face");
    node.mesh = Some(0);
    let mut glb = build(&[mesh], &[node], &[0], None);
    glb.json = glb
        .json
        .replacen("{\"asset\"", &format!("{{{extension}\"asset\""), 1);
    glb.to_bytes()
}

fn vrm0_glb() -> Vec<u8> {
    face_grid_with_extension(
        &[[0.0, -0.3, 0.0]],
        "\"extensionsUsed\":[\"VRM\"],\"extensions\":{\"VRM\":{\"blendShapeMaster\":{\"blendShapeGroups\":[{\"name\":\"A\",\"presetName\":\"a\",\"binds\":[{\"mesh\":0,\"index\":0,\"weight\":100}]}]}}},",
    )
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

// ------------------------------------------------------------ streams baked onto a head

/// [`head_glb`] with the neck scaled evenly (0.5, a matrix), so that every turn is a
/// rotation of a node's own; the skin's node is named `head_name` (not `Head`: then the
/// scene's roots take the head's turn) and the armature is a matrix when `armature_matrix`.
fn even_head_glb(head_name: &str, armature_matrix: bool) -> glb_builder::Glb {
    let (skin, _) = skin();
    let t = transforms();
    let q = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let mut props = NodeSpec::new("Props");
    props.place = Place::Trs([9.0, 9.0, 9.0], [0.0, 0.0, 0.0, 1.0], [1.0; 3]);
    let mut armature = NodeSpec::new("Armature");
    armature.children = vec![2];
    armature.place = if armature_matrix {
        Place::Matrix(t.armature.to_cols_array())
    } else {
        Place::Trs([0.0, 1.5, -3.0], [q.x, q.y, q.z, q.w], [2.0; 3])
    };
    let mut neck = NodeSpec::new("Neck");
    neck.children = vec![3];
    neck.place = Place::Matrix(
        Mat4::from_scale_rotation_translation(
            Vec3::splat(0.5),
            Quat::IDENTITY,
            Vec3::new(0.0, 0.25, 0.0),
        )
        .to_cols_array(),
    );
    let mut head = NodeSpec::new(head_name);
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
}

/// Frames that move everything: rest; jaw, smile and blink; the head turned three ways;
/// the eyes turned, and the head with them.
fn moving_frames() -> Vec<Frame> {
    let set = |list: &[(u8, f32)]| {
        let mut f = Frame::new(0);
        for &(n, v) in list {
            f.set(fap(n), v).expect("a FAP");
        }
        f
    };
    vec![
        set(&[]),
        set(&[(3, 512.0), (12, 200.0), (19, 600.0)]),
        set(&[(3, 200.0), (48, 12_000.0), (49, -25_000.0), (50, 8_000.0)]),
        set(&[
            (23, -30_000.0),
            (24, 20_000.0),
            (25, 10_000.0),
            (26, -15_000.0),
            (49, 15_000.0),
        ]),
    ]
}

/// Every mesh's vertices at keyframe `k` of the file's `fap` animation, evaluated from its
/// nodes, accessors and channels with the gltf crate and glam (not the bake's code), in
/// the order the loader walks the scene. `other` is the data of buffer 1 (a `data:` URI).
fn baked_pose(bytes: &[u8], k: usize, other: Option<&[u8]>) -> Vec<Vec<Vec3>> {
    use gltf_crate::animation::util::ReadOutputs;
    let g = gltf_crate::Gltf::from_slice(bytes).expect("a valid glTF");
    let blob = g.blob.as_deref().expect("a binary chunk");
    let data = |b: gltf_crate::Buffer| if b.index() == 0 { Some(blob) } else { other };
    let anim = g
        .animations()
        .find(|a| a.name() == Some("fap"))
        .expect("the bake");
    let mut trs: Vec<(Vec3, Quat, Vec3)> = g
        .nodes()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            (Vec3::from(t), Quat::from_array(r), Vec3::from(s))
        })
        .collect();
    let mut weights = std::collections::HashMap::new();
    for ch in anim.channels() {
        let node = ch.target().node().index();
        let reader = ch.reader(data);
        let frames = reader.read_inputs().expect("times").count();
        match reader.read_outputs().expect("values") {
            ReadOutputs::Translations(mut t) => trs[node].0 = Vec3::from(t.nth(k).expect("k")),
            ReadOutputs::Rotations(r) => {
                trs[node].1 = Quat::from_array(r.into_f32().nth(k).expect("k"));
            }
            ReadOutputs::MorphTargetWeights(w) => {
                let all: Vec<f32> = w.into_f32().collect();
                let n = all.len() / frames;
                weights.insert(node, all[k * n..(k + 1) * n].to_vec());
            }
            ReadOutputs::Scales(_) => panic!("a bake does not scale"),
        }
    }
    let roots: Vec<usize> = g
        .default_scene()
        .expect("a scene")
        .nodes()
        .map(|n| n.index())
        .collect();
    let nodes: Vec<gltf_crate::Node> = g.nodes().collect();
    let mut out = Vec::new();
    let mut stack: Vec<(usize, Mat4)> = roots.iter().rev().map(|&n| (n, Mat4::IDENTITY)).collect();
    while let Some((n, above)) = stack.pop() {
        let (t, r, s) = trs[n];
        let world = above * Mat4::from_scale_rotation_translation(s, r, t);
        if let Some(mesh) = nodes[n].mesh() {
            for prim in mesh.primitives() {
                let reader = prim.reader(data);
                let mut pos: Vec<Vec3> = reader
                    .read_positions()
                    .expect("positions")
                    .map(Vec3::from)
                    .collect();
                let w = weights.get(&n).cloned().unwrap_or_default();
                for (target, wt) in reader.read_morph_targets().zip(&w) {
                    for (p, d) in pos.iter_mut().zip(target.0.expect("displacements")) {
                        *p += *wt * Vec3::from(d);
                    }
                }
                out.push(pos.iter().map(|p| world.transform_point3(*p)).collect());
            }
        }
        for c in nodes[n].children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((c.index(), world));
        }
    }
    out
}

/// The scene's pose of each frame (the renderer's), next to the baked file's.
fn check_bake(label: &str, head_bytes: &[u8], other: Option<&[u8]>) -> Vec<u8> {
    let mut bake = HeadBake::new(head_bytes, GlbOptions::default()).expect("a head");
    let frames = moving_frames();
    for (k, f) in frames.iter().enumerate() {
        bake.push(k as f64 / 25.0, f).expect("increasing");
    }
    assert!(bake.warnings().is_empty(), "{label}: {:?}", bake.warnings());
    let glb = bake.to_glb().expect("written");
    let head = gltf::from_slice(head_bytes, GlbOptions::default()).expect("a head");
    let (face, rig) = head.into_face().expect("a face");
    let mut scene = Scene::with_rig(face, rig).expect("vertices");
    let rest = scene.pose(&frames[0]).to_vec();
    for (k, f) in frames.iter().enumerate() {
        let want = scene.pose(f).to_vec();
        let got = baked_pose(&glb, k, other);
        assert_eq!(got.len(), want.len(), "{label}: meshes");
        for (m, (g, w)) in got.iter().zip(&want).enumerate() {
            for (i, (g, w)) in g.iter().zip(w).enumerate() {
                close(*w, *g, &format!("{label}: frame {k}, mesh {m}, vertex {i}"));
            }
        }
        if k > 0 {
            let moved = want[0]
                .iter()
                .zip(&rest[0])
                .map(|(a, b)| (Vec3::from(*a) - Vec3::from(*b)).length())
                .fold(0.0f32, f32::max);
            assert!(moved > 0.05, "{label}: frame {k} moves the skin ({moved})");
        }
    }
    glb
}

#[test]
fn a_stream_baked_onto_a_head_poses_it_as_the_renderer_does() {
    // A `Head` node takes the head's turn; the eyes turn about their bounds' middle, off
    // their nodes' origins, so their nodes also move.
    let glb = check_bake("Head node", &even_head_glb("Head", false).to_bytes(), None);
    let json = json_of(&glb);
    let channels = json["animations"][0]["channels"]
        .as_array()
        .expect("channels");
    let on = |node: u64, path: &str| {
        channels
            .iter()
            .any(|c| c["target"]["node"] == node && c["target"]["path"] == path)
    };
    assert!(on(3, "rotation") && on(3, "weights"), "{channels:?}");
    assert!(on(4, "rotation") && on(4, "translation"), "{channels:?}");
    assert!(!on(1, "rotation"), "the armature stays");
    // No `Head`: every root turns, the armature's matrix is written as TRS.
    let glb = check_bake("roots", &even_head_glb("Face", true).to_bytes(), None);
    let json = json_of(&glb);
    let armature = &json["nodes"][1];
    assert!(armature.get("matrix").is_none(), "{armature}");
    assert!(armature.get("rotation").is_some(), "{armature}");
    let channels = json["animations"][0]["channels"]
        .as_array()
        .expect("channels");
    assert!(
        channels
            .iter()
            .any(|c| c["target"]["node"] == 1 && c["target"]["path"] == "rotation")
    );
}

#[test]
fn a_gltf_head_with_a_data_uri_gets_a_binary_chunk_and_keeps_its_buffer() {
    let built = even_head_glb("Head", false);
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64(&built.bin)
    );
    let mut json: serde_json::Value = serde_json::from_str(&built.json).expect("JSON");
    json["buffers"][0]["uri"] = serde_json::Value::from(uri.clone());
    let text = json.to_string();
    let glb = check_bake("data URI", text.as_bytes(), Some(&built.bin));
    let out = json_of(&glb);
    let buffers = out["buffers"].as_array().expect("buffers");
    assert_eq!(buffers.len(), 2);
    assert!(buffers[0].get("uri").is_none(), "the binary chunk first");
    assert_eq!(buffers[1]["uri"], serde_json::Value::from(uri));
    let views = json["bufferViews"].as_array().expect("views").len();
    for v in &out["bufferViews"].as_array().expect("views")[..views] {
        assert_eq!(v["buffer"], 1, "the head's own views point at its buffer");
    }
}

#[test]
fn a_baked_head_baked_again_keeps_its_first_animation_and_data() {
    let first = check_bake("first", &even_head_glb("Head", false).to_bytes(), None);
    let second = check_bake("again", &first, None);
    let (a, b) = (json_of(&first), json_of(&second));
    let anims = b["animations"].as_array().expect("animations");
    assert_eq!(anims.len(), 2);
    assert_eq!(anims[0], a["animations"][0]);
    let bin = |g: &[u8]| {
        gltf_crate::Gltf::from_slice(g)
            .expect("valid")
            .blob
            .expect("blob")
    };
    let (ba, bb) = (bin(&first), bin(&second));
    assert_eq!(&bb[..ba.len()], &ba[..]);
}

#[test]
fn a_head_under_an_uneven_scale_is_warned_and_bad_bakes_are_refused() {
    let mut bake = HeadBake::new(&head_glb(), GlbOptions::default()).expect("a head");
    assert!(matches!(bake.to_glb(), Err(AvatarError::NoFrames)));
    let frames = moving_frames();
    bake.push(0.0, &frames[0]).expect("first");
    assert!(matches!(
        bake.push(0.0, &frames[1]),
        Err(AvatarError::TimeNotIncreasing { frame: 1, .. })
    ));
    assert!(bake.push(f64::NAN, &frames[1]).is_err());
    assert!(bake.warnings().is_empty(), "rest is a rotation of nothing");
    bake.push(0.04, &frames[2]).expect("second");
    assert_eq!(bake.len(), 2);
    let said: Vec<&String> = bake
        .warnings()
        .iter()
        .filter(|w| w.contains("unevenly"))
        .collect();
    assert_eq!(said.len(), 1, "{:?}", bake.warnings());
    assert!(said[0].starts_with("nodes[3]"), "{said:?}");
    // Not a head at all.
    assert!(HeadBake::new(b"glTF", GlbOptions::default()).is_err());
}

fn json_of(glb: &[u8]) -> serde_json::Value {
    let g = gltf_crate::Gltf::from_slice(glb).expect("valid");
    serde_json::to_value(g.document.into_json()).expect("JSON")
}

/// Standard base64 with padding.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ABC[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

// ------------------------------------------------------------ VRM 1.0, skins, depth

/// A VRM 1.0 head: one mesh on node 0 with two unnamed targets, bound by node to the `aa`
/// expression (target 0, weight 1) and to `happy` (target 1, weight 0.5).
fn vrm1_glb() -> Vec<u8> {
    face_grid_with_extension(
        &[[0.0, -0.3, 0.0], [0.2, 0.0, 0.0]],
        "\"extensionsUsed\":[\"VRMC_vrm\"],\"extensions\":{\"VRMC_vrm\":{\"specVersion\":\"1.0\",\"expressions\":{\"preset\":{\"aa\":{\"morphTargetBinds\":[{\"node\":0,\"index\":0,\"weight\":1.0}]},\"happy\":{\"morphTargetBinds\":[{\"node\":0,\"index\":1,\"weight\":0.5}]}}}}},",
    )
}

#[test]
fn a_vrm1_head_is_driven_through_its_expressions_bound_by_node() {
    let head = gltf::from_slice(&vrm1_glb(), GlbOptions::default()).expect("a head");
    let drivers: Vec<Vec<(Shape, f32)>> =
        head.targets[0].iter().map(|t| t.drivers.clone()).collect();
    assert_eq!(drivers.len(), 2);
    assert_eq!(drivers[0].len(), 1);
    assert_eq!(drivers[0][0].0.name(), "aa");
    assert_eq!(drivers[1][0].0.name(), "happy");
    assert!((drivers[1][0].1 - 0.5).abs() < 1e-6, "{drivers:?}");
    let (face, rig) = head.into_face().expect("a face");
    assert_eq!(rig.family(), Family::Vrm);
    let rest = face.meshes[0].positions()[0];
    let mut scene = Scene::with_rig(face, rig).expect("vertices");
    let mut open = Frame::new(0);
    open.set(fap(3), 700.0).expect("open_jaw");
    let y = scene.pose(&open)[0][0][1];
    assert!(
        y < rest[1] - 0.05,
        "the aa expression opens: {y} vs {}",
        rest[1]
    );
    // Baked, the target's weight is the rig's `aa`.
    let mut bake = HeadBake::new(&vrm1_glb(), GlbOptions::default()).expect("a head");
    bake.push(0.0, &open).expect("first");
    let aa = bake
        .rig()
        .weight(Shape::from_target_name("aa").expect("a VRM name"));
    assert!(aa > 0.1, "{aa}");
    let glb = bake.to_glb().expect("written");
    let k = baked_pose(&glb, 0, None);
    assert!((k[0][0].y - y).abs() < 1e-4, "{} vs {y}", k[0][0].y);
}

/// [`even_head_glb`] with the left eye's mesh skinned to an `EyeJoint` node (node 6): its
/// own node's transform is ignored by players.
fn skinned_eye_glb() -> Vec<u8> {
    let mut glb = even_head_glb("Head", false);
    // The joint: a seventh node, in no scene (a skin's joints need not be drawn).
    let at = glb.json.find("\"meshes\":").expect("meshes");
    let nodes_end = glb.json[..at].rfind("],").expect("end of nodes");
    glb.json.insert_str(nodes_end, ",{\"name\":\"EyeJoint\"}");
    glb.json = glb
        .json
        .replacen("\"name\":\"EyeLeft\"", "\"name\":\"EyeLeft\",\"skin\":0", 1)
        .replacen("\"meshes\":", "\"skins\":[{\"joints\":[6]}],\"meshes\":", 1);
    glb.to_bytes()
}

#[test]
fn a_skinned_mesh_is_drawn_in_its_bind_pose_and_its_node_is_not_turned() {
    let bytes = skinned_eye_glb();
    let head = gltf::from_slice(&bytes, GlbOptions::default()).expect("a head");
    assert!(
        head.warnings
            .iter()
            .any(|w| w.contains("skinned") && w.contains("bind pose")),
        "{:?}",
        head.warnings
    );
    let bake = HeadBake::new(&bytes, GlbOptions::default()).expect("a head");
    assert!(
        bake.warnings()
            .iter()
            .any(|w| w.contains("left eye's turns are not baked")),
        "{:?}",
        bake.warnings()
    );
}

#[test]
fn a_hierarchy_deeper_than_max_depth_is_refused() {
    // Armature > Neck > Head > EyeLeft: four levels.
    let bytes = head_glb();
    let mut limits = fap_face::MeshLimits::default();
    limits.max_depth = 3;
    let err = gltf::from_slice(&bytes, GlbOptions::default().limits(limits)).expect_err("too deep");
    assert_eq!(err.kind(), Kind::Limit);
    assert!(err.to_string().contains("max_depth"), "{err}");
    limits.max_depth = 4;
    assert!(gltf::from_slice(&bytes, GlbOptions::default().limits(limits)).is_ok());
}
