//! fap-view --face HEAD.glb: a glTF head driven by its morph targets, in every output that
//! takes a face, and bad heads refused with a message naming the file and exit 1.

#[path = "../../crates/fap-face/tests/support/glb_builder.rs"]
mod glb_builder;

use std::path::Path;

use glb_builder::{small, two_primitives};

use crate::poses::{max_paired_distance, obj_vertices, partners};
use crate::util::{root, run};

const HEAD: &str = "fixtures/glb/head_001.glb";
const STREAM: &str = "fixtures/fap/xface_001.fap";

fn view(args: &[&str]) -> crate::util::Run {
    run("fap-view", args, None)
}

#[test]
fn a_glb_head_renders_in_every_output() {
    let dir = tempfile::tempdir().expect("temp");
    let out = |n: &str| dir.path().join(n).display().to_string();
    let (a, b) = (out("rest.png"), out("open.png"));
    for (frame, png) in [("0", &a), ("5", &b)] {
        let r = view(&[
            STREAM, "--face", HEAD, "--view", "side", "--frame", frame, "-o", png,
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        // The shapes the head lacks are named once.
        assert_eq!(
            r.stderr
                .matches("note: driven through its ARKit blendshapes")
                .count(),
            1,
            "{}",
            r.stderr
        );
        assert!(r.stderr.contains("cheekPuff"), "{}", r.stderr);
    }
    assert_ne!(
        std::fs::read(&a).expect("png"),
        std::fs::read(&b).expect("png"),
        "the jaw opens"
    );
    for name in ["anim.gif", "anim.y4m"] {
        let r = view(&[STREAM, "--face", HEAD, "-o", &out(name)]);
        assert_eq!(r.code, 0, "{name}: {}", r.stderr);
        assert!(std::fs::metadata(out(name)).expect(name).len() > 100);
    }
    let sheet = out("sheet.png");
    let r = view(&[STREAM, "--face", HEAD, "--sheet", "3x1", "-o", &sheet]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // The OBJ of a frame: the skin and both eyes, posed.
    let obj = out("pose.obj");
    let r = view(&[STREAM, "--face", HEAD, "--frame", "5", "-o", &obj]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&obj).expect("obj");
    assert_eq!(
        text.lines().filter(|l| l.starts_with("v ")).count(),
        25 + 3 + 3
    );
    assert_eq!(text.lines().filter(|l| l.starts_with("o ")).count(), 3);
    if fap_tools::encode::have_ffmpeg() {
        let mp4 = out("anim.mp4");
        let r = view(&[STREAM, "--face", HEAD, "-o", &mp4]);
        assert_eq!(r.code, 0, "{}", r.stderr);
    }
}

#[test]
fn viseme_vrm_and_textured_heads_render() {
    let dir = tempfile::tempdir().expect("temp");
    for (head, rig) in [
        ("fixtures/glb/visemes_001.glb", "Oculus visemes"),
        ("fixtures/glb/vrm0_001.glb", "VRM expressions"),
        ("fixtures/glb/textured_001.glb", "ARKit blendshapes"),
    ] {
        let png = dir.path().join("a.png").display().to_string();
        let r = view(&[STREAM, "--face", head, "--frame", "5", "-o", &png]);
        assert_eq!(r.code, 0, "{head}: {}", r.stderr);
        assert!(
            r.stderr.contains(&format!("driven through its {rig}")),
            "{head}: {}",
            r.stderr
        );
    }
}

#[test]
fn bad_heads_exit_1_with_the_file_and_what_was_expected() {
    let good = small().to_bytes();
    let mut magic = good.clone();
    magic[..4].copy_from_slice(b"RIFF");
    let mut range = small();
    range.json = range.json.replacen("\"count\":4,", "\"count\":4000,", 1);
    let mut huge = small();
    let len = huge.bin.len();
    huge.json = huge.json.replace(
        &format!("\"buffers\":[{{\"byteLength\":{len}}}]"),
        "\"buffers\":[{\"byteLength\":4294967296}]",
    );
    let mut nan = small();
    nan.bin[4..8].copy_from_slice(&f32::INFINITY.to_le_bytes());
    let mut none = small();
    none.json = none.json.replace(",\"targets\":[{\"POSITION\":2}]", "");
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "truncated",
            good[..good.len() - 7].to_vec(),
            "it was cut short",
        ),
        (
            "magic",
            magic,
            "the file starts with \"RIFF\": not a GLB file (whose magic is \"glTF\")",
        ),
        (
            "range",
            range.to_bytes(),
            "accessors[0]: 4000 elements of 12 bytes",
        ),
        (
            "targets",
            two_primitives().to_bytes(),
            "primitive 0 has 1 morph targets but primitive 1 has 0",
        ),
        ("nonfinite", nan.to_bytes(), "positions must be finite"),
        (
            "huge",
            huge.to_bytes(),
            "buffers[0]: the buffer declares 4294967296 bytes, but its data holds",
        ),
        ("none", none.to_bytes(), "the head has no morph targets"),
    ];
    let dir = tempfile::tempdir().expect("temp");
    for (name, bytes, expected) in cases {
        let glb = dir.path().join(format!("{name}.glb"));
        std::fs::write(&glb, &bytes).expect("write");
        let png = dir.path().join(format!("{name}.png"));
        let r = view(&[
            STREAM,
            "--face",
            &glb.display().to_string(),
            "-o",
            &png.display().to_string(),
        ]);
        // Shown with --nocapture: docs/gltf.md quotes these lines.
        eprint!("{}", r.stderr);
        assert_eq!(r.code, 1, "{name}: {}", r.stderr);
        assert!(
            r.stderr
                .contains(&format!("{name}.glb: not a glTF head fap-view can drive: ")),
            "{name}: {}",
            r.stderr
        );
        assert!(r.stderr.contains(expected), "{name}: {}", r.stderr);
        assert_eq!(
            r.stderr.lines().count(),
            1,
            "{name}: one line: {}",
            r.stderr
        );
        assert!(!Path::new(&png).exists(), "{name}: no output left");
        assert_eq!(
            std::fs::read(&glb).expect("kept"),
            bytes,
            "{name}: the input is untouched"
        );
    }
    // A missing file is an I/O error: exit 2.
    let r = view(&[
        STREAM,
        "--face",
        "no/such/head.glb",
        "-o",
        &dir.path().join("x.png").display().to_string(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(root().join(HEAD).exists());
}

#[test]
fn the_glb_fap_view_writes_is_driven_as_fap_view_draws_its_face() {
    let dir = tempfile::tempdir().expect("temp");
    let path = |n: &str| dir.path().join(n).display().to_string();
    let glb = path("builtin.glb");
    let r = view(&["--export-face", &glb]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // A generated sentence with head motion, blinks and the joy expression.
    let fap = path("joy.fap");
    let r = run(
        "fap-gen",
        &["fixtures/paper/joy.ssml", "--head-motion", "-o", &fap],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    // Rest poses of both, to pair their vertices: the GLB leaves out the built-in face's far
    // anchors (vertices no drawn triangle uses) and may add copies at texture seams, so a
    // GLB vertex is paired with the face's vertex at its rest position.
    let (rest_glb, rest_fdp) = (path("rest_glb.obj"), path("rest_fdp.obj"));
    assert_eq!(
        view(&[&fap, "--face", &glb, "--frame", "0", "-o", &rest_glb]).code,
        0
    );
    assert_eq!(view(&[&fap, "--frame", "0", "-o", &rest_fdp]).code, 0);
    let (rest_glb, rest_fdp) = (
        obj_vertices(Path::new(&rest_glb)),
        obj_vertices(Path::new(&rest_fdp)),
    );
    let (lo, hi) = rest_glb.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
        (lo.min(p[1]), hi.max(p[1]))
    });
    let height = hi - lo;
    let partners = partners(&rest_glb, &rest_fdp, "the GLB");
    for frame in ["20", "40", "60", "90"] {
        let (a, b) = (
            path(&format!("glb{frame}.obj")),
            path(&format!("fdp{frame}.obj")),
        );
        let r = view(&[&fap, "--face", &glb, "--frame", frame, "-o", &a]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        // All 52 ARKit shapes are there: nothing to say.
        assert!(!r.stderr.contains("note:"), "{}", r.stderr);
        assert_eq!(view(&[&fap, "--frame", frame, "-o", &b]).code, 0);
        let (a, b) = (obj_vertices(Path::new(&a)), obj_vertices(Path::new(&b)));
        assert_eq!(a.len(), rest_glb.len());
        let worst = max_paired_distance(&a, &b, &partners);
        // Within 1 % of the head's height at every vertex.
        eprintln!(
            "frame {frame}: worst vertex {:.3} % of the head's height",
            100.0 * worst / height
        );
        assert!(worst < 0.01 * height, "frame {frame}: {worst} of {height}");
    }
}

#[test]
fn a_glb_head_is_not_exported_again_and_keeps_its_own_targets() {
    let dir = tempfile::tempdir().expect("temp");
    let out = dir.path().join("out.glb");
    let out = out.to_str().expect("utf-8");
    for (args, says) in [
        (
            vec!["--face", HEAD, "--export-face", out],
            "a glTF head is its own avatar",
        ),
        (
            vec![STREAM, "--face", HEAD, "--morphs", "fap", "-o", out],
            "keeps its own morph targets",
        ),
    ] {
        let r = view(&args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{}", r.stderr);
        assert!(!Path::new(out).exists(), "{args:?} wrote {out}");
    }
    // A bad head is refused before anything is written.
    let bad = dir.path().join("bad.glb");
    std::fs::write(&bad, b"glTF\x02\0\0\0").expect("write");
    let r = view(&[STREAM, "--face", bad.to_str().expect("utf-8"), "-o", out]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("bad.glb"), "{}", r.stderr);
    assert!(!Path::new(out).exists());
}
