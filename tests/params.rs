//! Parameters are data (rules/params.yaml): a changed value is taken at run
//! time, with no build, and a bad file is refused with its line.

use std::path::PathBuf;

#[path = "support/cli.rs"]
mod cli;
use cli::geosem;

/// rules/params.yaml with its first `value: from` replaced, in a temporary file.
fn edited(dir: &tempfile::TempDir, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string("rules/params.yaml").unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.path().join("params.yaml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

#[test]
fn a_changed_turn_threshold_changes_the_rules_test_results_without_a_build() {
    let (code, out, _) = geosem(&["rules", "test"]);
    assert_eq!(code, 0, "{out}");
    let dir = tempfile::tempdir().unwrap();
    let p = edited(&dir, "value: 0.32", "value: 0.05");
    let (code, out, err) = geosem(&["rules", "test", "--params", p.to_str().unwrap()]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("FAIL"), "{out}");
    assert!(
        err.contains("turn_threshold 0.05 (built in: 0.32)"),
        "{err}"
    );
}

#[test]
fn an_unknown_parameter_is_refused_with_its_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = edited(&dir, "found_blocked:", "found_blockd:");
    let line = std::fs::read_to_string(&p)
        .unwrap()
        .lines()
        .position(|l| l == "found_blockd:")
        .unwrap()
        + 1;
    let (code, out, err) = geosem(&["rules", "test", "--params", p.to_str().unwrap()]);
    assert_eq!(code, 1, "{out}{err}");
    let want = format!(
        "error: {}:{line}: unknown parameter `found_blockd`",
        p.display()
    );
    assert!(err.starts_with(&want), "{err}");
}

#[test]
fn a_value_outside_its_range_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = edited(&dir, "value: 0.2\n", "value: 7\n");
    let (code, _, err) = geosem(&["rules", "test", "--params", p.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("zone_low: value 7 is outside its range [0, 1]"),
        "{err}"
    );
}

#[test]
fn a_run_takes_its_parameters_from_the_file_given() {
    let dir = tempfile::tempdir().unwrap();
    let p = edited(&dir, "found_blocked:", "found_blockd:");
    let out = dir.path().join("out");
    let (code, _, err) = geosem(&[
        "run",
        "--world",
        "paper-cup",
        "--ignore-learned",
        "--params",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("unknown parameter `found_blockd`"), "{err}");
}

#[test]
fn a_bench_takes_its_parameters_from_the_file_given() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let bench = |p: &std::path::Path| {
        geosem(&[
            "bench",
            "--limit",
            "1",
            "--policies",
            "geosem",
            "--jobs",
            "1",
            "--params",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let bad = edited(&dir, "found_blocked:", "found_blockd:");
    let line = std::fs::read_to_string(&bad)
        .unwrap()
        .lines()
        .position(|l| l == "found_blockd:")
        .unwrap()
        + 1;
    let (code, _, err) = bench(&bad);
    assert_eq!(code, 1, "{err}");
    let want = format!(
        "error: {}:{line}: unknown parameter `found_blockd`",
        bad.display()
    );
    assert!(err.starts_with(&want), "{err}");
    assert!(!out.exists(), "nothing ran");
    // A value that is taken is said, and the summary names the file.
    let good = edited(&dir, "value: 0.32", "value: 0.3");
    let (code, _, err) = bench(&good);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("turn_threshold 0.3 (built in: 0.32)"), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        summary.contains(&format!("params {}", good.display())),
        "{summary}"
    );
}
