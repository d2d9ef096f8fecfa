//! Where outputs go: through symbolic links, into devices and FIFOs in place, with the
//! umask's mode, and never reported as written when ffmpeg failed.

use std::process::Command;

use crate::util::{bin, run};

#[cfg(unix)]
#[test]
fn a_symbolic_link_is_written_through_and_kept() {
    let dir = tempfile::tempdir().expect("temp");
    let real = dir.path().join("sub/real.fap");
    std::fs::create_dir(dir.path().join("sub")).expect("mkdir");
    std::fs::write(&real, "old").expect("write");
    let link = dir.path().join("link.fap");
    std::os::unix::fs::symlink("sub/real.fap", &link).expect("symlink");
    let dangling = dir.path().join("dangling.json");
    std::os::unix::fs::symlink("sub/new.json", &dangling).expect("symlink");
    for (out, target) in [
        (&link, &real),
        (&dangling, &dir.path().join("sub/new.json")),
    ] {
        let r = run(
            "fap-convert",
            &[
                "fixtures/fap/xface_001.fap",
                "-o",
                &out.display().to_string(),
            ],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(
            std::fs::symlink_metadata(out)
                .expect("link")
                .file_type()
                .is_symlink()
        );
        let text = std::fs::read_to_string(target).expect("written through");
        assert!(text.contains("jaw_open_close"), "{text}");
    }
    // No temporary file is left beside either.
    for d in [dir.path(), &dir.path().join("sub")] {
        let left: Vec<_> = std::fs::read_dir(d)
            .expect("dir")
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().starts_with(".fap-partial"))
            .collect();
        assert!(left.is_empty());
    }
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_written_in_place() {
    use std::os::unix::fs::FileTypeExt as _;
    let r = run(
        "fap-convert",
        &["fixtures/fap/xface_001.fap", "-o", "/dev/null"],
        None,
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        std::fs::metadata("/dev/null")
            .expect("null")
            .file_type()
            .is_char_device()
    );
    let r = run(
        "fap-gen",
        &["--text", "你好", "-o", "/dev/null", "--trace", "/dev/null"],
        None,
    );
    // The same file twice is refused even for a device.
    assert_eq!(r.code, 2, "{}", r.stderr);
    let dir = tempfile::tempdir().expect("temp");
    let fifo = dir.path().join("p");
    if Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let reader = std::thread::spawn({
            let fifo = fifo.clone();
            move || std::fs::read_to_string(fifo).expect("read the fifo")
        });
        let r = run(
            "fap-convert",
            &[
                "fixtures/fap/xface_001.fap",
                "-o",
                &fifo.display().to_string(),
            ],
            None,
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        let got = reader.join().expect("reader");
        assert!(got.starts_with("2.1 jaw_open_close"), "{got}");
        assert!(
            std::fs::metadata(&fifo)
                .expect("fifo")
                .file_type()
                .is_fifo()
        );
    }
}

#[cfg(unix)]
#[test]
fn outputs_follow_the_umask() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().expect("temp");
    let fap = dir.path().join("m.fap");
    let png = dir.path().join("m.png");
    let script = format!(
        "umask 027 && {} fixtures/fap/xface_001.fap -o {} && {} {} -o {} --size 32x32",
        bin("fap-convert").display(),
        fap.display(),
        bin("fap-view").display(),
        fap.display(),
        png.display()
    );
    let ok = Command::new("sh")
        .args(["-c", &script])
        .current_dir(crate::util::root())
        .status()
        .expect("sh");
    assert!(ok.success());
    for p in [&fap, &png] {
        let mode = std::fs::metadata(p).expect("meta").permissions().mode() & 0o777;
        assert_eq!(mode, 0o640, "{}", p.display());
    }
}

#[cfg(unix)]
#[test]
fn a_failing_ffmpeg_is_a_failure() {
    use std::os::unix::fs::PermissionsExt as _;
    let dir = tempfile::tempdir().expect("temp");
    let ffmpeg = dir.path().join("ffmpeg");
    std::fs::write(
        &ffmpeg,
        "#!/bin/sh\ncase \"$1\" in -version) echo 'ffmpeg version 6'; exit 0;; esac\necho \"Unknown encoder 'libx264'\" >&2\nexit 1\n",
    )
    .expect("write");
    std::fs::set_permissions(&ffmpeg, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let path = format!(
        "{}:{}",
        dir.path().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mp4 = dir.path().join("x.mp4");
    let out = Command::new(bin("fap-view"))
        .args(["fixtures/fap/xface_001.fap", "-o"])
        .arg(&mp4)
        .args(["--size", "32x32", "-q"])
        .current_dir(crate::util::root())
        .env("PATH", path)
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("Unknown encoder 'libx264'"), "{err}");
    assert!(err.contains("ffmpeg"), "{err}");
    assert!(!mp4.exists());
}

/// A disk that fills in the middle of a set of files (here a file-size limit, `ulimit -f`,
/// with SIGXFSZ ignored so that a write fails as on a full disk): the `.obj` and its `.mtl`
/// and textures, and `--export-face`, leave nothing, although the small files fit (issue
/// #31).
#[test]
fn a_set_of_files_that_cannot_all_be_written_leaves_none() {
    let dir = tempfile::tempdir().expect("temp");
    let obj_dir = dir.path().join("obj");
    let face_dir = dir.path().join("face");
    std::fs::create_dir(&obj_dir).expect("mkdir");
    for args in [
        vec![
            "fixtures/fap/xface_001.fap".to_owned(),
            "--frame".into(),
            "0".into(),
            "-o".into(),
            obj_dir.join("x.obj").display().to_string(),
        ],
        vec!["--export-face".into(), face_dir.display().to_string()],
    ] {
        // 200 blocks (100 or 200 KiB): the textures and the .mtl fit, the .obj (800 KiB) not.
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg("trap '' XFSZ; ulimit -f 200 && exec \"$0\" \"$@\"")
            .arg(crate::util::bin("fap-view"))
            .args(&args)
            .current_dir(crate::util::root())
            .output()
            .expect("sh runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("cannot write"), "{args:?}: {stderr}");
        let left: Vec<_> = std::fs::read_dir(&obj_dir)
            .expect("dir")
            .filter_map(Result::ok)
            .map(|e| e.file_name())
            .collect();
        assert!(left.is_empty(), "{args:?} left {left:?}");
        assert!(
            !face_dir.exists() || std::fs::read_dir(&face_dir).expect("dir").next().is_none(),
            "{args:?} left files in {}",
            face_dir.display()
        );
    }
}
