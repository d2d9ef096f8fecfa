//! `fap-view --export-face OUT.glb` and `fap-view IN -o OUT.glb`: the GLB, evaluated by a
//! small glTF player of this test's own (serde_json and byte reading, not the exporter's
//! code), shows what fap-view's own OBJ of a frame shows; and the Khronos glTF-Validator
//! finds nothing wrong with it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use crate::poses::{max_paired_distance, obj_objects, partners};
use crate::util::{root, run, third_party};

// ---------------------------------------------------------------- the test's glTF player

/// A GLB's JSON and binary chunk.
struct Glb {
    json: Value,
    bin: Vec<u8>,
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

impl Glb {
    fn read(path: &Path) -> Glb {
        let b = std::fs::read(path).expect("the GLB");
        assert_eq!(&b[..4], b"glTF", "magic");
        assert_eq!(u32_at(&b, 4), 2, "version");
        assert_eq!(u32_at(&b, 8) as usize, b.len(), "declared length");
        let json_len = u32_at(&b, 12) as usize;
        assert_eq!(&b[16..20], b"JSON");
        let json = serde_json::from_slice(&b[20..20 + json_len]).expect("JSON chunk");
        let at = 20 + json_len;
        let bin_len = u32_at(&b, at) as usize;
        assert_eq!(&b[at + 4..at + 8], b"BIN\0");
        Glb {
            json,
            bin: b[at + 8..at + 8 + bin_len].to_vec(),
        }
    }

    fn get(&self, what: &str, i: usize) -> &Value {
        &self.json[what][i]
    }

    /// The bytes of buffer view `v`, from `offset`.
    fn view(&self, v: &Value, offset: usize) -> (&[u8], usize) {
        let view = &self.json["bufferViews"][v.as_u64().expect("view index") as usize];
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize + offset;
        let len = view["byteLength"].as_u64().expect("byteLength") as usize;
        let stride = view["byteStride"].as_u64().unwrap_or(0) as usize;
        (&self.bin[start..start + len - offset], stride)
    }

    /// Accessor `i` as floats, `n` components an element (dense, sparse or both).
    fn floats(&self, i: usize) -> (Vec<f32>, usize) {
        let a = self.get("accessors", i);
        assert_eq!(a["componentType"], 5126, "float accessor {i}");
        let n = match a["type"].as_str().expect("type") {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            t => panic!("type {t}"),
        };
        let count = a["count"].as_u64().expect("count") as usize;
        let mut out = vec![0.0f32; count * n];
        if let Some(v) = a.get("bufferView") {
            let (bytes, stride) = self.view(v, a["byteOffset"].as_u64().unwrap_or(0) as usize);
            let stride = if stride == 0 { 4 * n } else { stride };
            for e in 0..count {
                for c in 0..n {
                    let at = e * stride + 4 * c;
                    out[e * n + c] = f32::from_le_bytes(bytes[at..at + 4].try_into().expect("4"));
                }
            }
        }
        if let Some(s) = a.get("sparse") {
            let k = s["count"].as_u64().expect("count") as usize;
            let ix = &s["indices"];
            let (ib, _) = self.view(
                &ix["bufferView"],
                ix["byteOffset"].as_u64().unwrap_or(0) as usize,
            );
            let size = match ix["componentType"].as_u64() {
                Some(5121) => 1,
                Some(5123) => 2,
                Some(5125) => 4,
                t => panic!("sparse index type {t:?}"),
            };
            let vx = &s["values"];
            let (vb, _) = self.view(
                &vx["bufferView"],
                vx["byteOffset"].as_u64().unwrap_or(0) as usize,
            );
            for e in 0..k {
                let b = &ib[e * size..e * size + size];
                let index = match size {
                    1 => b[0] as usize,
                    2 => u16::from_le_bytes([b[0], b[1]]) as usize,
                    _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
                };
                for c in 0..n {
                    let at = 4 * (e * n + c);
                    out[index * n + c] = f32::from_le_bytes(vb[at..at + 4].try_into().expect("4"));
                }
            }
        }
        (out, n)
    }

    fn target_names(&self, mesh: usize) -> Vec<String> {
        self.get("meshes", mesh)["extras"]["targetNames"]
            .as_array()
            .expect("targetNames")
            .iter()
            .map(|n| n.as_str().expect("a name").to_owned())
            .collect()
    }
}

type Quat = [f32; 4];

fn rotate(q: Quat, v: [f32; 3]) -> [f32; 3] {
    let [x, y, z, w] = q;
    // v + 2 w (u × v) + 2 u × (u × v)
    let u = [x, y, z];
    let cross = |a: [f32; 3], b: [f32; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [0, 1, 2].map(|i| v[i] + w * t[i] + ut[i])
}

/// A node's transform: world = translation + rotation · (scale ∘ local).
#[derive(Clone, Copy)]
struct Transform {
    t: [f32; 3],
    r: Quat,
    s: [f32; 3],
}

impl Transform {
    fn apply(&self, p: [f32; 3]) -> [f32; 3] {
        let scaled = [0, 1, 2].map(|i| p[i] * self.s[i]);
        let r = rotate(self.r, scaled);
        [0, 1, 2].map(|i| r[i] + self.t[i])
    }
}

/// Linear interpolation of keyframes (`n` values each) at `time`, as glTF defines it
/// (slerp for rotations).
fn sample(times: &[f32], values: &[f32], n: usize, time: f32, slerp: bool) -> Vec<f32> {
    let k = times.partition_point(|&t| t <= time);
    if k == 0 {
        return values[..n].to_vec();
    }
    if k >= times.len() {
        return values[(times.len() - 1) * n..].to_vec();
    }
    let (t0, t1) = (times[k - 1], times[k]);
    let u = (time - t0) / (t1 - t0);
    let a = &values[(k - 1) * n..k * n];
    let b = &values[k * n..(k + 1) * n];
    if !slerp {
        return a.iter().zip(b).map(|(a, b)| a + (b - a) * u).collect();
    }
    let mut dot: f32 = a.iter().zip(b).map(|(a, b)| a * b).sum();
    let b: Vec<f32> = if dot < 0.0 {
        dot = -dot;
        b.iter().map(|v| -v).collect()
    } else {
        b.to_vec()
    };
    if dot > 0.9995 {
        let q: Vec<f32> = a.iter().zip(&b).map(|(a, b)| a + (b - a) * u).collect();
        let len = q.iter().map(|v| v * v).sum::<f32>().sqrt();
        return q.iter().map(|v| v / len).collect();
    }
    let theta = dot.acos();
    let (sa, sb) = (((1.0 - u) * theta).sin(), (u * theta).sin());
    a.iter()
        .zip(&b)
        .map(|(a, b)| (a * sa + b * sb) / theta.sin())
        .collect()
}

/// Every mesh's vertices in world space at `time` of animation 0 (or at rest, or with
/// the weights `manual` gives by target name): `(mesh name, positions)`.
fn evaluate(
    glb: &Glb,
    time: Option<f32>,
    manual: &HashMap<&str, f32>,
) -> Vec<(String, Vec<[f32; 3]>)> {
    let nodes = glb.json["nodes"].as_array().expect("nodes");
    let mut local: Vec<Transform> = nodes
        .iter()
        .map(|n| {
            assert!(n.get("matrix").is_none(), "this player reads TRS nodes");
            let f = |key: &str, d: &[f32]| -> Vec<f32> {
                n.get(key).map_or(d.to_vec(), |v| {
                    v.as_array()
                        .expect("array")
                        .iter()
                        .map(|x| x.as_f64().expect("number") as f32)
                        .collect()
                })
            };
            let (t, r, s) = (
                f("translation", &[0.0; 3]),
                f("rotation", &[0.0, 0.0, 0.0, 1.0]),
                f("scale", &[1.0; 3]),
            );
            Transform {
                t: [t[0], t[1], t[2]],
                r: [r[0], r[1], r[2], r[3]],
                s: [s[0], s[1], s[2]],
            }
        })
        .collect();
    let mut weights: HashMap<usize, Vec<f32>> = HashMap::new();
    if let Some(time) = time {
        let anim = glb.json["animations"]
            .as_array()
            .expect("animations")
            .iter()
            .find(|a| a["name"] == "fap")
            .expect("the animation fap-view bakes");
        for ch in anim["channels"].as_array().expect("channels") {
            let s = &anim["samplers"][ch["sampler"].as_u64().expect("sampler") as usize];
            assert_eq!(s["interpolation"], "LINEAR");
            let (times, _) = glb.floats(s["input"].as_u64().expect("input") as usize);
            let (values, _) = glb.floats(s["output"].as_u64().expect("output") as usize);
            let node = ch["target"]["node"].as_u64().expect("node") as usize;
            match ch["target"]["path"].as_str().expect("path") {
                "rotation" => {
                    let q = sample(&times, &values, 4, time, true);
                    local[node].r = [q[0], q[1], q[2], q[3]];
                }
                "translation" => {
                    let v = sample(&times, &values, 3, time, false);
                    local[node].t = [v[0], v[1], v[2]];
                }
                "weights" => {
                    let n = values.len() / times.len();
                    weights.insert(node, sample(&times, &values, n, time, false));
                }
                p => panic!("path {p}"),
            }
        }
    }
    // Parents: world transforms are the chain of locals from the scene's roots.
    let mut chain: Vec<Vec<usize>> = vec![Vec::new(); nodes.len()];
    let scene = &glb.json["scenes"][glb.json["scene"].as_u64().unwrap_or(0) as usize];
    let mut stack: Vec<(usize, Vec<usize>)> = scene["nodes"]
        .as_array()
        .expect("scene nodes")
        .iter()
        .map(|n| (n.as_u64().expect("node") as usize, Vec::new()))
        .collect();
    while let Some((n, mut path)) = stack.pop() {
        path.push(n);
        chain[n] = path.clone();
        for c in nodes[n]["children"].as_array().into_iter().flatten() {
            stack.push((c.as_u64().expect("child") as usize, path.clone()));
        }
    }
    let mut out = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        let Some(m) = node["mesh"].as_u64() else {
            continue;
        };
        let mesh = glb.get("meshes", m as usize);
        let names = glb.target_names(m as usize);
        let w: Vec<f32> = match weights.get(&i) {
            Some(w) => w.clone(),
            None => names
                .iter()
                .map(|n| manual.get(n.as_str()).copied().unwrap_or(0.0))
                .collect(),
        };
        let prim = &mesh["primitives"][0];
        let (mut pos, _) =
            glb.floats(prim["attributes"]["POSITION"].as_u64().expect("POSITION") as usize);
        let targets = prim["targets"].as_array().expect("targets");
        assert_eq!(targets.len(), names.len(), "one name per target");
        for (t, wt) in targets.iter().zip(&w) {
            if *wt == 0.0 {
                continue;
            }
            let (d, _) = glb.floats(t["POSITION"].as_u64().expect("target POSITION") as usize);
            for (p, d) in pos.iter_mut().zip(&d) {
                *p += wt * d;
            }
        }
        let world: Vec<[f32; 3]> = pos
            .chunks_exact(3)
            .map(|p| {
                chain[i]
                    .iter()
                    .rev()
                    .fold([p[0], p[1], p[2]], |q, &n| local[n].apply(q))
            })
            .collect();
        out.push((mesh["name"].as_str().expect("mesh name").to_owned(), world));
    }
    out
}

// ---------------------------------------------------------------- fap-view's own poses

fn pose(stream: &Path, frame: usize, face: &[String], dir: &Path) -> Vec<(String, Vec<[f32; 3]>)> {
    let out = dir.join(format!("pose{frame}.obj"));
    let n = frame.to_string();
    let mut args = vec![
        stream.to_str().expect("utf-8"),
        "--frame",
        &n,
        "-o",
        out.to_str().expect("utf-8"),
    ];
    args.extend(face.iter().map(String::as_str));
    let r = run("fap-view", &args, None);
    assert_eq!(r.code, 0, "{}", r.stderr);
    obj_objects(&out)
}

/// The largest distance between the GLB's vertices and the OBJ's, over every vertex of
/// every mesh. GLB vertices are matched to OBJ vertices by their rest positions (to float
/// rounding, [`partners`]): the GLB leaves out the vertices no drawn triangle uses, and adds
/// copies of a vertex for texture seams; among OBJ vertices at one rest position, the
/// nearest counts.
fn max_error(
    glb: &[(String, Vec<[f32; 3]>)],
    rest: &[(String, Vec<[f32; 3]>)],
    obj: &[(String, Vec<[f32; 3]>)],
    obj_rest: &[(String, Vec<[f32; 3]>)],
) -> f32 {
    let find = |list: &'_ [(String, Vec<[f32; 3]>)], name: &str| -> Vec<[f32; 3]> {
        list.iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no object {name}"))
            .1
            .clone()
    };
    let mut worst = 0.0f32;
    for (name, verts) in glb {
        let posed = find(obj, name);
        let pairs = partners(&find(rest, name), &find(obj_rest, name), name);
        worst = worst.max(max_paired_distance(verts, &posed, &pairs));
    }
    worst
}

fn head_height(rest_obj: &[(String, Vec<[f32; 3]>)]) -> f32 {
    let skin = &rest_obj[0].1;
    let lo = skin.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min);
    let hi = skin.iter().map(|p| p[1]).fold(f32::NEG_INFINITY, f32::max);
    hi - lo
}

// ---------------------------------------------------------------- streams and faces

/// A stream with expressive frames: rest; open jaw and smile with the brows up; the head
/// turned (all three angles) with the jaw half open; the eyes turned with the lids half
/// down; one-sided FAPs that the fill mirrors, with everything at once.
fn expressive_stream(dir: &Path) -> PathBuf {
    let frames: Vec<Vec<(usize, f32)>> = vec![
        vec![],
        vec![
            (3, 600.0),
            (12, 300.0),
            (13, 300.0),
            (59, 280.0),
            (60, 280.0),
            (31, 200.0),
            (32, 200.0),
            (4, -60.0),
            (5, 80.0),
        ],
        vec![(3, 300.0), (48, 12000.0), (49, -25000.0), (50, 8000.0)],
        vec![
            (23, 20000.0),
            (24, 20000.0),
            (25, -12000.0),
            (26, -12000.0),
            (19, 400.0),
            (20, 400.0),
        ],
        vec![
            (3, 450.0),
            (6, 120.0),
            (12, 250.0),
            (33, 150.0),
            (48, -9000.0),
            (49, 15000.0),
            (23, -15000.0),
            (24, 10000.0),
            (16, 90.0),
            (17, 60.0),
        ],
    ];
    let mut text = format!("2.1 expressive 25 {}\n", frames.len());
    for (k, f) in frames.iter().enumerate() {
        let mut present: Vec<(usize, f32)> = f.clone();
        present.sort_by_key(|p| p.0);
        let mask: Vec<&str> = (1..=68)
            .map(|n| {
                if present.iter().any(|p| p.0 == n) {
                    "1"
                } else {
                    "0"
                }
            })
            .collect();
        text.push_str(&mask.join(" "));
        text.push('\n');
        text.push_str(&k.to_string());
        for (_, v) in &present {
            text.push_str(&format!(" {v}"));
        }
        text.push('\n');
    }
    let path = dir.join("expressive.fap");
    std::fs::write(&path, text).expect("write");
    path
}

/// The faces: the built-in one, and Song where the third-party files are.
fn faces() -> Vec<(&'static str, Vec<String>)> {
    let mut faces = vec![("built-in", Vec::new())];
    if let Some(tp) = third_party("crystal-ttvs/Song/song.fdp") {
        faces.push(("Song", vec!["--face".to_owned(), tp.display().to_string()]));
    }
    faces
}

fn view(args: &[&str], face: &[String]) -> crate::util::Run {
    let mut all: Vec<&str> = args.to_vec();
    all.extend(face.iter().map(String::as_str));
    run("fap-view", &all, None)
}

#[test]
fn a_baked_glb_shows_what_fap_view_shows_at_every_frame() {
    let dir = tempfile::tempdir().expect("temp");
    let stream = expressive_stream(dir.path());
    for (label, face) in faces() {
        let glb_path = dir.path().join("baked.glb");
        let r = view(
            &[
                stream.to_str().expect("utf-8"),
                "-o",
                glb_path.to_str().expect("utf-8"),
            ],
            &face,
        );
        assert_eq!(r.code, 0, "{label}: {}", r.stderr);
        let glb = Glb::read(&glb_path);
        let names = glb.target_names(0);
        assert!(
            names.iter().any(|n| n == "fap_3_open_jaw"),
            "{label}: the FAP targets"
        );
        let rest = evaluate(&glb, None, &HashMap::new());
        let rest_obj = pose(&stream, 0, &face, dir.path());
        let height = head_height(&rest_obj);
        let mut worst = 0.0f32;
        for frame in 0..5 {
            let obj = pose(&stream, frame, &face, dir.path());
            let time = (frame as f64 / 25.0) as f32;
            let posed = evaluate(&glb, Some(time), &HashMap::new());
            let e = max_error(&posed, &rest, &obj, &rest_obj) / height;
            eprintln!("{label}: frame {frame}: max vertex error {e:.2e} of the head's height");
            assert!(e < 0.01, "{label}: frame {frame}: {e} of the head's height");
            worst = worst.max(e);
        }
        // The frames did move the face: the measure can fail.
        let open = pose(&stream, 1, &face, dir.path());
        let moved = max_error(&rest, &rest, &open, &rest_obj) / height;
        assert!(moved > 0.02, "{label}: frame 1 moves the face ({moved})");
        eprintln!("{label}: the baked GLB is within {worst:.2e} of the head's height");
        // What docs/gltf.md reports (8.3e-7 and 1.6e-7): float rounding, not just under 1 %.
        assert!(worst < 1e-5, "{label}: {worst}");
    }
}

/// The largest distance between two lists of meshes whose vertices pair by order (a
/// GLB and fap-view's OBJ of the same GLB read as a head).
fn max_error_in_order(a: &[(String, Vec<[f32; 3]>)], b: &[(String, Vec<[f32; 3]>)]) -> f32 {
    assert_eq!(a.len(), b.len(), "the same meshes");
    let mut worst = 0.0f32;
    for ((na, va), (nb, vb)) in a.iter().zip(b) {
        assert_eq!(va.len(), vb.len(), "{na} / {nb}: the same vertices");
        for (p, q) in va.iter().zip(vb) {
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            worst = worst.max(d);
        }
    }
    worst
}

#[test]
fn a_stream_baked_onto_a_glb_head_shows_what_fap_view_shows_of_that_head() {
    let dir = tempfile::tempdir().expect("temp");
    let stream = expressive_stream(dir.path());
    for (label, face) in faces() {
        // The face as a user's ARKit + Oculus head, then the stream baked onto that file.
        let head = dir.path().join("head.glb");
        let head_s = head.to_str().expect("utf-8");
        let r = view(&["--export-face", head_s], &face);
        assert_eq!(r.code, 0, "{label}: {}", r.stderr);
        let baked = dir.path().join("head_baked.glb");
        let as_head = vec!["--face".to_owned(), head_s.to_owned()];
        let r = view(
            &[
                stream.to_str().expect("utf-8"),
                "-o",
                baked.to_str().expect("utf-8"),
            ],
            &as_head,
        );
        assert_eq!(r.code, 0, "{label}: {}", r.stderr);
        let original = std::fs::read(&head).expect("head");
        let glb = Glb::read(&baked);
        let before = Glb::read(&head);
        // The file as it was, with the animation's data after its own.
        assert_eq!(&glb.bin[..before.bin.len()], &before.bin[..], "{label}");
        assert_eq!(glb.json["meshes"], before.json["meshes"], "{label}");
        assert_eq!(glb.json["images"], before.json["images"], "{label}");
        assert!(
            std::fs::read(&head).expect("head") == original,
            "input untouched"
        );
        let anim = &glb.json["animations"][0];
        let paths: Vec<&str> = anim["channels"]
            .as_array()
            .expect("channels")
            .iter()
            .map(|c| c["target"]["path"].as_str().expect("path"))
            .collect();
        assert_eq!(
            paths.iter().filter(|p| **p == "rotation").count(),
            3,
            "{paths:?}"
        );
        assert!(paths.contains(&"weights"), "{paths:?}");
        let rest_obj = pose(&stream, 0, &as_head, dir.path());
        let height = head_height(&rest_obj);
        let mut worst = 0.0f32;
        for frame in 0..5 {
            let obj = pose(&stream, frame, &as_head, dir.path());
            let time = (frame as f64 / 25.0) as f32;
            let posed = evaluate(&glb, Some(time), &HashMap::new());
            let e = max_error_in_order(&posed, &obj) / height;
            eprintln!("{label}: frame {frame}: max vertex error {e:.2e} of the head's height");
            worst = worst.max(e);
        }
        let open = pose(&stream, 1, &as_head, dir.path());
        let moved = max_error_in_order(&rest_obj, &open) / height;
        assert!(moved > 0.02, "{label}: frame 1 moves the face ({moved})");
        eprintln!("{label}: the head baked is within {worst:.2e} of the head's height");
        assert!(worst < 1e-5, "{label}: {worst}");
    }
}

#[test]
fn rig_targets_are_fap_view_s_own_deformation_of_their_recipes() {
    let dir = tempfile::tempdir().expect("temp");
    // Two ARKit frames: jaw open, a smile, the inner brows up (weights of 1); then the
    // left eye half turned out (a rotation, which a morph target only approximates).
    let shapes: Vec<&str> = fap_format::rig::ArkitShape::ALL
        .iter()
        .map(|s| s.name())
        .collect();
    let frames: [&[(&str, f32)]; 2] = [
        &[
            ("jawOpen", 1.0),
            ("mouthSmileLeft", 1.0),
            ("browInnerUp", 1.0),
        ],
        &[("eyeLookOutLeft", 0.5)],
    ];
    let names: Vec<String> = shapes.iter().map(|s| format!("\"{s}\"")).collect();
    let frame_json: Vec<String> = frames
        .iter()
        .enumerate()
        .map(|(k, on)| {
            let weights: Vec<String> = shapes
                .iter()
                .map(|s| {
                    let w = on.iter().find(|(n, _)| n == s).map_or(0.0, |p| p.1);
                    format!("\"{s}\":{w}")
                })
                .collect();
            format!(
                "{{\"frame\":{k},\"t\":{},\"weights\":{{{}}},\"head\":[0,0,0],\"leftEye\":[0,0,0],\"rightEye\":[0,0,0]}}",
                k as f64 / 25.0,
                weights.join(",")
            )
        })
        .collect();
    let json = format!(
        "{{\"format\":\"arkit-json\",\"fps\":25,\"shapes\":[{}],\"frames\":[{}]}}",
        names.join(","),
        frame_json.join(",")
    );
    let stream = dir.path().join("smile.arkit.json");
    std::fs::write(&stream, json).expect("write");
    for (label, face) in faces() {
        let glb_path = dir.path().join("avatar.glb");
        let r = view(&["--export-face", glb_path.to_str().expect("utf-8")], &face);
        assert_eq!(r.code, 0, "{label}: {}", r.stderr);
        let glb = Glb::read(&glb_path);
        let names = glb.target_names(0);
        // Exactly the 52 ARKit shapes, as Apple spells them, then the 15 Oculus visemes.
        assert_eq!(names.len(), 67, "{label}: {names:?}");
        assert_eq!(&names[..52], &shapes[..]);
        let oculus: Vec<&str> = fap_format::rig::OculusViseme::ALL
            .iter()
            .map(|v| v.target_name())
            .collect();
        assert_eq!(&names[52..], &oculus[..]);
        assert_eq!(
            (names[52].as_str(), names[66].as_str()),
            ("viseme_sil", "viseme_U")
        );
        let rest = evaluate(&glb, None, &HashMap::new());
        let rest_face = {
            let neutral = dir.path().join("neutral.fap");
            std::fs::write(
                &neutral,
                format!("2.1 n 25 1\n{}\n0\n", ["0"; 68].join(" ")),
            )
            .expect("write");
            pose(&neutral, 0, &face, dir.path())
        };
        let height = head_height(&rest_face);
        let mut errors = Vec::new();
        for (k, on) in frames.iter().enumerate() {
            let obj = pose(&stream, k, &face, dir.path());
            let manual: HashMap<&str, f32> = on.iter().copied().collect();
            let posed = evaluate(&glb, None, &manual);
            let e = max_error(&posed, &rest, &obj, &rest_face) / height;
            eprintln!("{label}: {on:?}: max vertex error {e:.2e} of the head's height");
            errors.push(e);
        }
        // Translations add exactly; a half eye turn is a chord, not an arc: within 1 %.
        assert!(errors[0] < 1e-5, "{label}: {errors:?}");
        assert!(errors[1] < 5e-3, "{label}: {errors:?}");
        let obj = pose(&stream, 0, &face, dir.path());
        let moved = max_error(&rest, &rest, &obj, &rest_face) / height;
        assert!(moved > 0.02, "{label}: the shapes move the face ({moved})");
    }
}

/// `node web/tools/validate-gltf.mjs` on `files`, or `None` with a note when node or the
/// npm packages are absent (a failure under CI).
fn validate(files: &[&Path]) -> Option<(i32, String)> {
    let web = root().join("web");
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    let node = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !node || !web.join("node_modules/gltf-validator").is_dir() {
        assert!(
            !ci,
            "node and web/node_modules (npm ci in web/) are needed under CI"
        );
        eprintln!("note: node or web/node_modules is absent; skipping the glTF-Validator");
        return None;
    }
    let out = Command::new("node")
        .arg(web.join("tools/validate-gltf.mjs"))
        .args(files)
        .output()
        .expect("node runs");
    Some((
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    ))
}

#[test]
fn every_glb_passes_the_khronos_validator() {
    let dir = tempfile::tempdir().expect("temp");
    let stream = expressive_stream(dir.path());
    let mut files = Vec::new();
    for (label, face) in faces() {
        let label = label.replace('-', "");
        let rig = dir.path().join(format!("{label}_rig.glb"));
        let fap = dir.path().join(format!("{label}_fap.glb"));
        let baked = dir.path().join(format!("{label}_baked.glb"));
        let one = dir.path().join(format!("{label}_one_frame.glb"));
        for (args, out) in [
            (vec!["--export-face"], &rig),
            (vec!["--morphs", "fap", "--export-face"], &fap),
            (vec![stream.to_str().expect("utf-8"), "-o"], &baked),
            (
                vec![stream.to_str().expect("utf-8"), "--frame", "2", "-o"],
                &one,
            ),
        ] {
            let mut args = args.clone();
            args.push(out.to_str().expect("utf-8"));
            let r = view(&args, &face);
            assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
            files.push(out.clone());
        }
    }
    // Streams baked onto GLB heads users bring: the one fap-view writes (checked with the
    // others), and the ARKit, viseme, VRM 0.x and textured test heads, whose own files the
    // validator faults (targets without bounds, VRM 0.x's extension name): a bake must add
    // no fault of its own to theirs.
    let own_head = dir.path().join("builtin_rig.glb");
    let baked_own = dir.path().join("own_head_baked.glb");
    bake_onto(&stream, &own_head, &baked_own);
    files.push(baked_own);
    let mut pairs = Vec::new();
    for h in ["head_001", "visemes_001", "vrm0_001", "textured_001"] {
        let head = root().join(format!("fixtures/glb/{h}.glb"));
        let out = dir.path().join(format!("{h}_baked.glb"));
        bake_onto(&stream, &head, &out);
        pairs.push((head, out));
    }
    let mut paths: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    paths.extend(pairs.iter().flat_map(|(a, b)| [a.as_path(), b.as_path()]));
    let Some((code, report)) = validate(&paths) else {
        return;
    };
    eprintln!("{report}");
    for f in &files {
        assert!(
            report.contains(&format!("{}: 0 errors, 0 warnings", f.display())),
            "{report}"
        );
    }
    for (head, baked) in &pairs {
        let faults = |f: &Path| -> Vec<String> {
            let header = format!("{}: ", f.display());
            report
                .lines()
                .skip_while(|l| !l.starts_with(&header))
                .skip(1)
                .take_while(|l| l.starts_with("  "))
                .filter(|l| l.starts_with("  error") || l.starts_with("  warning"))
                .map(str::to_owned)
                .collect()
        };
        assert_eq!(faults(baked), faults(head), "{}: {report}", baked.display());
    }
    // The validator did fault the test heads: the comparison can fail.
    assert_eq!(code, 1, "{report}");
}

/// `fap-view STREAM --face HEAD -o OUT` succeeds.
fn bake_onto(stream: &Path, head: &Path, out: &Path) {
    let r = run(
        "fap-view",
        &[
            stream.to_str().expect("utf-8"),
            "--face",
            head.to_str().expect("utf-8"),
            "-o",
            out.to_str().expect("utf-8"),
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}: {}", head.display(), r.stderr);
}

#[test]
fn glb_outputs_are_all_or_nothing_and_flags_that_do_not_apply_are_refused() {
    let dir = tempfile::tempdir().expect("temp");
    let stream = expressive_stream(dir.path());
    let s = stream.to_str().expect("utf-8");
    let out = dir.path().join("x.glb");
    let o = out.to_str().expect("utf-8");
    for args in [
        vec![s, "-o", o, "--size", "64x64"],
        vec![s, "-o", o, "--sheet", "2x2"],
        vec![s, "-o", o, "--morphs", "rig"],
        vec![s, "-o", o, "--to", "png"],
        vec![s, "-o", "x.png", "--morphs", "fap"],
        vec![
            "--export-face",
            dir.path().to_str().expect("utf-8"),
            "--morphs",
            "fap",
        ],
    ] {
        let r = run("fap-view", &args, None);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(!out.exists(), "{args:?}");
    }
    // A frame past the end: invalid content, nothing written.
    let r = run("fap-view", &[s, "--frame", "9", "-o", o], None);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(!out.exists());
    // The input is never the output.
    let r = run("fap-view", &[s, "-o", s], None);
    assert_ne!(r.code, 0);
    assert!(
        std::fs::read_to_string(&stream)
            .expect("kept")
            .starts_with("2.1 expressive")
    );
    // Other input forms bake too: the ARKit capture of the fixtures.
    let capture = root().join("fixtures/rig/ba.arkit.json");
    let r = run(
        "fap-view",
        &[capture.to_str().expect("utf-8"), "-o", o],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let glb = Glb::read(&out);
    assert_eq!(glb.json["animations"][0]["name"], "fap");
    // No temporary file is left.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(".fap-partial"))
        .collect();
    assert!(left.is_empty());
}

/// The sizes `docs/gltf.md` gives for the exported faces are those of the files fap-view
/// writes now (the exports are deterministic: the same bytes on every run).
#[test]
fn the_sizes_docs_gltf_md_gives_are_the_sizes_written() {
    let doc = std::fs::read_to_string(root().join("docs/gltf.md")).expect("docs/gltf.md");
    let sizes = &doc[doc.find("## Sizes").expect("a Sizes section")..];
    // `| built-in face, `--export-face` | 67 | 1,414,084 B | 30,816 B |`
    let documented = |face: &str, morphs: &str| -> u64 {
        let face = if face == "built-in" {
            "built-in face"
        } else {
            face
        };
        let row = sizes
            .lines()
            .find(|l| l.starts_with(&format!("| {face}, `{morphs}`")))
            .unwrap_or_else(|| panic!("docs/gltf.md has no size for {face}, {morphs}"));
        let cell = row.split('|').nth(3).expect("a size column");
        cell.trim()
            .trim_end_matches(" B")
            .replace(',', "")
            .parse()
            .unwrap_or_else(|e| panic!("{cell:?}: {e}"))
    };
    let dir = tempfile::tempdir().expect("temp");
    for (label, face) in faces() {
        for (args, morphs) in [
            (vec!["--export-face"], "--export-face"),
            (vec!["--morphs", "fap", "--export-face"], "--morphs fap"),
        ] {
            let out = dir.path().join("face.glb");
            let mut args = args.clone();
            args.push(out.to_str().expect("utf-8"));
            let r = view(&args, &face);
            assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
            let written = std::fs::metadata(&out).expect("written").len();
            assert_eq!(
                written,
                documented(label, morphs),
                "{label} {morphs}: docs/gltf.md's Sizes table is not what is written now"
            );
        }
    }
}
