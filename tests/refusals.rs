//! Issue 12's "nothing impossible runs" and "exit codes a script can use",
//! through the binary: the reproductions of the issue (an unknown target,
//! an empty or incomplete ontology or query directory, `knowledge explain`
//! of an unknown class) are refused before the robot moves, with a reason
//! and exit 1; an episode that does not find its target exits 3, one that
//! does exits 0.

use std::path::Path;
use std::process::Command;

/// Exit code, stdout, stderr.
fn geosem(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(args)
        .current_dir(dir)
        .env_remove("GEOSEM_LEARNED")
        .output()
        .expect("runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    (out.status.code().unwrap_or(-1), stdout, stderr)
}

/// Whether `geosem run` printed any step line (`   1  forward ...`).
fn moved(stdout: &str) -> bool {
    stdout.lines().any(|l| {
        l.split_whitespace()
            .next()
            .is_some_and(|w| w.parse::<u32>().is_ok())
    })
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn an_unknown_target_class_is_refused_before_the_robot_moves() {
    let dir = tempfile::tempdir().unwrap();
    for (target, says) in [
        ("Xyzzy", "\"Xyzzy\" is not an object class"),
        ("cup", "did you mean Cup?"),
        ("", "an empty name is not an object class"),
    ] {
        let (code, out, err) = geosem(
            &[
                "run",
                "--world",
                "paper-cup",
                "--target",
                target,
                "--out",
                "o",
            ],
            dir.path(),
        );
        assert_eq!(code, 1, "--target {target:?}: {out}{err}");
        assert!(
            err.contains("--target") && err.contains(says),
            "--target {target:?}: {err}"
        );
        assert!(!moved(&out), "--target {target:?} moved the robot: {out}");
    }
}

#[test]
fn a_target_the_world_has_none_of_is_refused_naming_its_objects() {
    let dir = tempfile::tempdir().unwrap();
    let (code, out, err) = geosem(
        &[
            "run",
            "--world",
            "paper-cup",
            "--target",
            "Laptop",
            "--out",
            "o",
        ],
        dir.path(),
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("has no Laptop") && err.contains("Cup") && err.contains("Table"),
        "{err}"
    );
    assert!(!moved(&out), "{out}");
}

#[test]
fn knowledge_explain_of_an_unknown_class_is_an_error_not_none() {
    let dir = tempfile::tempdir().unwrap();
    let (code, out, err) = geosem(
        &["knowledge", "explain", "bottle", "Cup", "--ignore-learned"],
        dir.path(),
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("did you mean Bottle?"), "{err}");
    assert!(!out.contains("(none)"), "{out}");
    // Zones are a side of a relation too.
    let (code, out, err) = geosem(
        &["knowledge", "explain", "Cup", "Kitchen", "--ignore-learned"],
        dir.path(),
    );
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn an_empty_or_incomplete_ontology_directory_is_refused_naming_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let (code, out, err) = geosem(
        &["run", "--ontology", empty.to_str().unwrap(), "--out", "o"],
        dir.path(),
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("empty") && err.contains("no *.ttl file"),
        "{err}"
    );
    assert!(!moved(&out), "{out}");
    // The relation statements without the class hierarchy (core.ttl).
    let partial = dir.path().join("partial");
    std::fs::create_dir(&partial).unwrap();
    std::fs::copy(
        repo().join("ontology/office.ttl"),
        partial.join("office.ttl"),
    )
    .unwrap();
    let (code, out, err) = geosem(
        &["run", "--ontology", partial.to_str().unwrap(), "--out", "o"],
        dir.path(),
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(err.contains("no object class"), "{err}");
}

#[test]
fn an_empty_query_directory_or_one_without_rel_rq_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let (code, out, err) = geosem(
        &["run", "--queries", empty.to_str().unwrap(), "--out", "o"],
        dir.path(),
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("rel.rq") && err.contains("located_at.rq"),
        "{err}"
    );
    let partial = dir.path().join("partial");
    std::fs::create_dir(&partial).unwrap();
    for f in std::fs::read_dir(repo().join("rules/queries")).unwrap() {
        let f = f.unwrap().path();
        if f.file_name().is_some_and(|n| n != "rel.rq") {
            std::fs::copy(&f, partial.join(f.file_name().unwrap())).unwrap();
        }
    }
    let (code, out, err) = geosem(
        &["run", "--queries", partial.to_str().unwrap(), "--out", "o"],
        dir.path(),
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("incomplete: no rel.rq") && !err.contains("located_at.rq"),
        "{err}"
    );
    assert!(!moved(&out), "{out}");
}

#[test]
fn run_exits_0_when_found_and_3_when_not() {
    let dir = tempfile::tempdir().unwrap();
    let (code, out, err) = geosem(
        &["run", "--world", "paper-cup", "--quiet", "--out", "o"],
        dir.path(),
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("FOUND"), "{out}");
    // Three steps are not enough to reach the cup.
    let (code, out, err) = geosem(
        &[
            "run",
            "--world",
            "paper-cup",
            "--max-steps",
            "3",
            "--quiet",
            "--out",
            "o",
        ],
        dir.path(),
    );
    assert_eq!(code, 3, "{out}{err}");
    assert!(out.contains("step limit reached"), "{out}");
    // Not an error: no `error:` line, and the pictures are written.
    assert!(!err.contains("error"), "{err}");
    assert!(dir.path().join("o/paper-cup-map.png").exists());
}

#[test]
fn the_help_lists_the_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let (code, out, _) = geosem(&["run", "--help"], dir.path());
    assert_eq!(code, 0);
    assert!(
        out.contains("Exit codes") && out.contains("3  `run`: the episode ended without finding"),
        "{out}"
    );
}
