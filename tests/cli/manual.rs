//! Man pages, completions and versions: each program prints its own, and the copies
//! shipped in `docs/man/` are what the programs print today.

use std::path::PathBuf;

use crate::util::{root, run};

const PROGRAMS: [&str; 5] = [
    "fap-gen",
    "fap-view",
    "fap-validate",
    "fap-convert",
    "fap-serve",
];

/// (flag arguments, file under docs/man) for every shipped file of `program`.
fn shipped(program: &str) -> Vec<(Vec<String>, PathBuf)> {
    let mut files = vec![(
        vec!["--print-man".to_owned()],
        PathBuf::from(format!("{program}.1")),
    )];
    for (shell, file) in [
        ("bash", format!("{program}.bash")),
        ("zsh", format!("_{program}")),
        ("fish", format!("{program}.fish")),
    ] {
        files.push((
            vec!["--print-completions".to_owned(), shell.to_owned()],
            PathBuf::from("completions").join(file),
        ));
    }
    files
}

#[test]
fn shipped_man_pages_and_completions_are_up_to_date() {
    let dir = root().join("docs/man");
    let update = std::env::var_os("UPDATE_SNAPSHOTS").is_some();
    let mut stale = Vec::new();
    for program in PROGRAMS {
        for (args, file) in shipped(program) {
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let r = run(program, &args, None);
            assert_eq!(r.code, 0, "{program} {args:?}: {}", r.stderr);
            assert!(!r.stdout_bytes.is_empty(), "{program} {args:?}");
            let path = dir.join(&file);
            if update {
                std::fs::create_dir_all(path.parent().expect("parent")).expect("mkdir");
                std::fs::write(&path, &r.stdout_bytes).expect("write");
            } else if std::fs::read(&path).ok().as_deref() != Some(&r.stdout_bytes[..]) {
                stale.push(file.display().to_string());
            }
        }
    }
    assert!(
        stale.is_empty(),
        "docs/man is out of date for {stale:?}; regenerate with \
         `UPDATE_SNAPSHOTS=1 cargo test --test cli manual` and commit the result"
    );
}

#[test]
fn man_pages_name_the_program_its_options_and_exit_status() {
    for program in PROGRAMS {
        let r = run(program, &["--print-man"], None);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let page = r.stdout;
        assert!(page.contains(&format!(".TH {program} 1")), "{program}");
        assert!(page.contains(".SH \"EXIT STATUS\""), "{program}");
        assert!(page.contains("\\-\\-print\\-man"), "{program}");
        for other in PROGRAMS.iter().filter(|p| **p != program) {
            assert!(
                page.contains(&format!(".BR {} (1)", other.replace('-', "\\-"))),
                "{program} should see also {other}"
            );
        }
    }
}

#[test]
fn each_program_prints_its_own_version() {
    for program in PROGRAMS {
        let r = run(program, &["--version"], None);
        assert_eq!(r.code, 0);
        assert_eq!(
            r.stdout.trim(),
            format!("{program} {}", env!("CARGO_PKG_VERSION"))
        );
    }
}

#[test]
fn documentation_flags_stand_alone() {
    // No input is needed, but nothing may be combined with them.
    let r = run("fap-convert", &["--print-man", "x.fap"], None);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let r = run(
        "fap-gen",
        &["--print-completions", "bash", "--fps", "30"],
        None,
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    let r = run("fap-view", &["--print-completions", "tcsh"], None);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("bash"), "{}", r.stderr);
}

#[test]
fn bash_loads_the_completions_and_completes_options() {
    if std::process::Command::new("bash")
        .arg("--version")
        .output()
        .is_err()
    {
        eprintln!("note: bash is not installed; skipping the completion load test");
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    for program in PROGRAMS {
        let r = run(program, &["--print-completions", "bash"], None);
        let script = dir.path().join(format!("{program}-completion-test.bash"));
        std::fs::write(&script, r.stdout_bytes).expect("write");
        // Load the script, then ask its function for the options after `--pr`.
        let probe = format!(
            "source {script}; COMP_WORDS=({program} --pr); COMP_CWORD=1; COMP_LINE='{program} --pr'; \
             COMP_POINT=${{#COMP_LINE}}; _{fun} {program} --pr {program}; printf '%s\\n' \"${{COMPREPLY[@]}}\"",
            script = script.display(),
            fun = program.replace('-', "__"),
        );
        let out = std::process::Command::new("bash")
            .args(["--norc", "-c", &probe])
            .output()
            .expect("bash runs");
        let replies = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{program}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            replies.lines().any(|l| l == "--print-man"),
            "{program}: completions for --pr were {replies:?}"
        );
    }
}
