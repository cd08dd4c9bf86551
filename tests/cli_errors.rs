//! The binary on bad input: a broken fixture, Turtle file, SPARQL query or
//! world gives a located message and a non-zero exit, never a panic.

use std::process::Command;

fn geosem(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(args)
        .output()
        .expect("runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("panicked"), "{text}");
    (out.status.code().unwrap_or(-1), text)
}

#[test]
fn broken_fixture_gives_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.yaml");
    std::fs::write(
        &f,
        "cases:\n  - name: x\n    facts: {target: Cup, detections: [{class: Cup, confidence: [}\n",
    )
    .unwrap();
    let (code, text) = geosem(&["rules", "test", f.to_str().unwrap()]);
    assert_eq!(code, 1, "{text}");
    let want = format!("error: {}:3:", f.display());
    assert!(text.starts_with(&want), "{text}");
    assert_eq!(text.lines().count(), 1, "one line: {text}");
}

#[test]
fn rules_test_refuses_each_fixture_outside_the_vocabulary_with_one_located_line() {
    // The reproductions of issue 12: each once ran, most passed (exit 0).
    let head = "cases:\n  - name: repro\n    facts:\n      target: Cup\n";
    let det = |field: &str| {
        format!(
            "{head}      detections: [{{class: Cup, confidence: 0.9, area: middle, {field}}}]\n    expect: {{}}\n"
        )
    };
    let repros = [
        (
            format!("{head}    params: {{found_estimat: 1.2}}\n    expect: {{}}\n"),
            "5:14:",
            "did you mean found_estimate?",
        ),
        (
            format!(
                "{head}      detections: [{{class: Cup, confidence: 0.9, area: upstairs}}]\n    expect: {{}}\n"
            ),
            "5:",
            "\"upstairs\" is not an area",
        ),
        (
            format!("{head}      last: [teleport, exploded]\n    expect: {{}}\n"),
            "5:14:",
            "\"teleport\" is not an action",
        ),
        (
            format!(
                "{head}      detections: [{{class: Cup, confidence: .nan, area: middle}}]\n    expect: {{}}\n"
            ),
            "5:",
            "confidence must be a finite number in [0, 1], found NaN",
        ),
        (
            format!(
                "{head}      detections: [{{class: Cup, confidence: 7.0, area: middle}}]\n    expect: {{}}\n"
            ),
            "5:",
            "found 7",
        ),
        (
            format!("{head}      plan_step: [jump, nowhere]\n    expect: {{action: jump}}\n"),
            "5:19:",
            "\"jump\" is not an action",
        ),
        ("cases: []\n".to_string(), "1:8:", "no cases"),
        (det("x: 2.5"), "5:", "x (across the image)"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, at, says)) in repros.iter().enumerate() {
        let f = dir.path().join(format!("repro{i}.yaml"));
        std::fs::write(&f, text).unwrap();
        let (code, out) = geosem(&["rules", "test", f.to_str().unwrap()]);
        assert_ne!(code, 0, "refused: {out}");
        let want = format!("error: {}:{at}", f.display());
        assert!(out.starts_with(&want), "{want}...: {out}");
        assert!(out.contains(says), "{says}: {out}");
        assert_eq!(out.lines().count(), 1, "one line: {out}");
    }
}

#[test]
fn broken_turtle_gives_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.ttl"),
        "@prefix gs: <https://geosem.dev/ontology#> .\ngs:A a gs:B ;\n  gs:c .\n",
    )
    .unwrap();
    let (code, text) = geosem(&[
        "rules",
        "test",
        "rules/tests",
        "--ontology",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("bad.ttl:3:"), "{text}");
}

#[test]
fn broken_query_gives_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("rel.rq"),
        "SELECT ?a ?b ?c WHERE {\n  ?a ?b \n}\n",
    )
    .unwrap();
    let (code, text) = geosem(&[
        "rules",
        "test",
        "rules/tests",
        "--queries",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("rel.rq:3:"), "{text}");
}

#[test]
fn broken_world_gives_file_line_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("w.yaml");
    std::fs::write(
        &f,
        "target: Cup\nrobot:\n  start: {x: 1, y: 1}\nrooms: []\nwalls: []\nobjects:\n  - {id: c, class: Cup, at: [1, 1], size: [0.1, 0.1], height: 0.1, colour: red}\n",
    )
    .unwrap();
    let (code, text) = geosem(&[
        "run",
        "--world",
        f.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("w.yaml") && text.contains("colour"), "{text}");
}

#[test]
fn a_closed_stdout_is_no_panic_and_the_run_goes_on() {
    use std::io::{BufRead, BufReader, Read};
    use std::process::Stdio;
    // `geosem run --world paper-cup | head -1`: the reader goes away after
    // one line; the episode still ends, and the exit is a clean one.
    let out = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(["run", "--world", "paper-cup", "--out"])
        .arg(out.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.contains("paper-cup"), "{first}");
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert!(status.success(), "{status:?}: {err}");
    assert!(
        out.path().join("paper-cup-map.png").exists(),
        "the run went on to its pictures"
    );
}

#[test]
fn a_malformed_noise_spec_names_the_item_and_the_known_keys() {
    for cmd in ["run", "bench"] {
        let (code, err) = geosem(&[cmd, "--noise", "miss=0.2,confussion=0.1"]);
        assert_ne!(code, 0);
        assert!(
            err.contains("item 2") && err.contains("`confussion`"),
            "{err}"
        );
        assert!(err.contains("did you mean `confusion`"), "{err}");
        let (code, err) = geosem(&[cmd, "--noise", "false_positive=1.2"]);
        assert_ne!(code, 0);
        assert!(
            err.contains("`false_positive`") && err.contains("[0, 1]"),
            "{err}"
        );
    }
}

#[test]
fn a_world_files_noise_out_of_range_names_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("w.yaml");
    std::fs::write(
        &f,
        "target: Cup\nrobot:\n  start: {x: 1, y: 1}\nnoise: { miss: 0.1, confusion: 1.5 }\nrooms: []\nwalls: []\nobjects: []\n",
    )
    .unwrap();
    let (code, text) = geosem(&["run", "--world", f.to_str().unwrap()]);
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains("w.yaml:4") && text.contains("noise.confusion"),
        "{text}"
    );
    std::fs::write(
        &f,
        "target: Cup\nrobot:\n  start: {x: 1, y: 1}\nnoise: { mis: 0.1 }\nrooms: []\nwalls: []\nobjects: []\n",
    )
    .unwrap();
    let (code, text) = geosem(&["run", "--world", f.to_str().unwrap()]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("w.yaml:4") && text.contains("mis"), "{text}");
}
