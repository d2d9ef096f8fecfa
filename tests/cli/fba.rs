//! `.fba`, the binary MPEG-4 FBA stream, through the programs: fap-convert both ways,
//! fap-validate with bit offsets, fap-view, and detection by extension and start code.

use crate::util::run;

fn values(fap_text: &str) -> Vec<Vec<f64>> {
    let s = fap_format::fap::read(fap_text.as_bytes()).expect("a stream");
    s.frames
        .iter()
        .map(|f| f.low_level().map(|(_, v)| f64::from(v)).collect())
        .collect()
}

#[test]
fn fap_to_fba_and_back_within_half_a_step() {
    let dir = tempfile::tempdir().expect("temp");
    let fba = dir.path().join("s.fba").display().to_string();
    let fap = dir.path().join("s.fap").display().to_string();
    let r = run(
        "fap-gen",
        &["fixtures/paper/sadness.ssml", "-q", "-o", &fap],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let original = std::fs::read_to_string(&fap).expect("fap");
    for quant in ["1", "4"] {
        let r = run(
            "fap-convert",
            &[&fap, "-o", &fba, "--quant", quant, "--intra-every", "50"],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        let bytes = std::fs::read(&fba).expect("fba");
        assert!(bytes.starts_with(&[0, 0, 1, 0xBA]));
        assert!(
            bytes.len() * 10 < original.len(),
            "{} bytes for {}",
            bytes.len(),
            original.len()
        );
        let back = run("fap-convert", &[&fba], None);
        assert_eq!(back.code, 0, "{}", back.stderr);
        let (a, b) = (values(&original), values(&back.stdout));
        assert_eq!(a.len(), b.len());
        // The largest step here is 4 × QP 4 (the jaw): half of it is 8.
        let q: f64 = quant.parse().expect("n");
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.len(), y.len());
            for (u, v) in x.iter().zip(y) {
                assert!(
                    (u - v).abs() <= 2.0 * q + 1e-9,
                    "{u} came back as {v} at quant {quant}"
                );
            }
        }
    }
    // fap-validate reads it; fap-view draws it.
    let r = run("fap-validate", &[&fba], None);
    assert_eq!(r.code, 0, "{}", r.stdout);
    assert!(r.stdout.contains("FBA stream at 25 fps"), "{}", r.stdout);
    let png = dir.path().join("f.png").display().to_string();
    let r = run(
        "fap-view",
        &[&fba, "-o", &png, "--frame", "30", "--size", "64x64"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn fba_is_recognised_by_its_start_code_and_its_extension() {
    let dir = tempfile::tempdir().expect("temp");
    let bin = dir.path().join("stream.bin");
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_001.fap", "--to", "fba"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    std::fs::write(&bin, &r.stdout_bytes).expect("write");
    let b = bin.display().to_string();
    let back = run("fap-convert", &[&b, "--to", "json"], None);
    assert_eq!(back.code, 0, "{}", back.stderr);
    assert!(back.stdout.contains("\"frames\":10"), "{}", back.stdout);
    let v = run("fap-validate", &[&b], None);
    assert_eq!(v.code, 0, "{}", v.stdout);
    assert!(v.stdout.contains("FBA stream"), "{}", v.stdout);
    // Text in a file named .fba is not read as text.
    let fake = dir.path().join("text.fba");
    std::fs::write(
        &fake,
        std::fs::read(crate::util::root().join("fixtures/fap/xface_001.fap")).expect("read"),
    )
    .expect("write");
    let f = fake.display().to_string();
    let r = run("fap-convert", &[&f], None);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("bit 0 (byte 0): not an FBA stream"),
        "{}",
        r.stderr
    );
    let v = run("fap-validate", &[&f], None);
    assert_eq!(v.code, 1);
    assert!(v.stdout.contains("error: bit 0"), "{}", v.stdout);
}

#[test]
fn damaged_fba_names_the_bit_and_exits_1() {
    let dir = tempfile::tempdir().expect("temp");
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_002.fap", "--to", "fba"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let cut = dir.path().join("cut.fba");
    std::fs::write(&cut, &r.stdout_bytes[..r.stdout_bytes.len() - 6]).expect("write");
    let c = cut.display().to_string();
    for program in ["fap-convert", "fap-view"] {
        let mut args = vec![c.as_str()];
        let png = dir.path().join("x.png").display().to_string();
        if program == "fap-view" {
            args.extend(["-o", &png]);
        }
        let r = run(program, &args, None);
        assert_eq!(r.code, 1, "{program}: {}", r.stderr);
        assert!(r.stderr.contains(": bit "), "{program}: {}", r.stderr);
    }
    let v = run("fap-validate", &["--format", "json", &c], None);
    assert_eq!(v.code, 1);
    assert!(v.stdout.contains("\"code\": \"fba-"), "{}", v.stdout);
}

/// The README's and docs/formats.md's figure: a generated sentence at `--quant 1` (the
/// default) takes at most 2 kbit/s at 25 fps.
#[test]
fn generated_sentences_take_at_most_2_kbit_s() {
    let dir = tempfile::tempdir().expect("temp");
    for name in ["joy", "fear", "surprise"] {
        let fap = dir.path().join(format!("{name}.fap")).display().to_string();
        let fba = dir.path().join(format!("{name}.fba")).display().to_string();
        let ssml = format!("fixtures/paper/{name}.ssml");
        let r = run("fap-gen", &[&ssml, "-q", "-o", &fap], None);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let r = run("fap-convert", &[&fap, "-o", &fba], None);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let frames = fap_format::fap::read(&std::fs::read(&fap).expect("fap")[..])
            .expect("a stream")
            .frames
            .len();
        let bits = std::fs::metadata(&fba).expect("fba").len() as f64 * 8.0;
        let kbit_s = bits / (frames as f64 / 25.0) / 1000.0;
        assert!(kbit_s <= 2.0, "{name}: {kbit_s:.2} kbit/s");
    }
}

#[test]
fn symmetric_faps_are_coded_once_unless_asked_and_come_back_the_same() {
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("s.fap").display().to_string();
    let r = run(
        "fap-gen",
        &["fixtures/paper/joy.ssml", "-q", "-o", &fap],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut sizes = Vec::new();
    let mut decoded = Vec::new();
    for extra in [&[][..], &["--no-interpolation"][..]] {
        let fba = dir.path().join("s.fba").display().to_string();
        let mut args = vec![fap.as_str(), "-o", &fba];
        args.extend_from_slice(extra);
        let r = run("fap-convert", &args, None);
        assert_eq!(r.code, 0, "{extra:?}: {}", r.stderr);
        sizes.push(std::fs::metadata(&fba).expect("fba").len());
        let back = run("fap-convert", &[&fba], None);
        assert_eq!(back.code, 0, "{}", back.stderr);
        decoded.push(back.stdout);
    }
    // Generated streams move both sides of the face alike: a third fewer bytes.
    assert!(sizes[0] * 4 < sizes[1] * 3, "{sizes:?}");
    assert_eq!(decoded[0], decoded[1], "the same frames either way");
    assert!(
        decoded[0].lines().nth(1).is_some_and(|mask| mask
            == std::fs::read_to_string(&fap)
                .expect("fap")
                .lines()
                .nth(1)
                .expect("mask")),
        "the decoded mask is the input's"
    );
}

#[test]
fn fba_flags_apply_only_where_they_mean_something() {
    for (args, says) in [
        (
            vec!["fixtures/fap/xface_001.fap", "--quant", "2"],
            "--quant applies to .fba output",
        ),
        (
            vec![
                "fixtures/fap/xface_001.fap",
                "--to",
                "fba",
                "--values",
                "int",
            ],
            "--values applies to text output",
        ),
        (
            vec!["fixtures/fap/xface_001.fap", "--to", "fba", "--quant", "0"],
            "--quant",
        ),
        (
            vec!["fixtures/face/grid.fdp", "--quant", "2"],
            "--quant applies to .fba output",
        ),
        (
            vec!["fixtures/fap/xface_001.fap", "--no-interpolation"],
            "--no-interpolation applies to .fba output",
        ),
    ] {
        let r = run("fap-convert", &args, None);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
    }
    // A one-number FAP 1 (older dialect) has no binary form: exit 1, with the way out.
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_old_001.fap", "--to", "fba"],
        None,
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("--drop-high-level"), "{}", r.stderr);
    let r = run(
        "fap-convert",
        &[
            "fixtures/fap/xface_old_001.fap",
            "--to",
            "fba",
            "--drop-high-level",
        ],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
}
