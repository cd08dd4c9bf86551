//! The rule fixtures in rules/tests/ pass, and bad inputs (rules, Turtle,
//! SPARQL, fixtures) give located errors instead of panics.

use geosem_engine::fixtures::{
    fixture_files, render_report, run_file, run_text, FixtureContext, FixtureError,
};
use geosem_engine::QuerySet;
use geosem_engine::{Knowledge, KnowledgeError, QueryFile};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn every_rule_fixture_passes() {
    let ctx = FixtureContext::default();
    let mut all = Vec::new();
    let files = fixture_files(&repo().join("rules/tests")).unwrap();
    assert!(!files.is_empty());
    for f in files {
        all.extend(run_file(&f, &ctx).unwrap());
    }
    let report = render_report(&all);
    assert!(all.len() >= 15, "at least 15 cases, found {}", all.len());
    assert!(all.iter().all(|r| r.passed()), "{report}");
    // Coverage (`geosem rules test --coverage`): every rule wins somewhere.
    let cov = geosem_engine::fixtures::coverage(geosem_engine::PolicyProgram::RULES, &all);
    let never: Vec<&str> = cov
        .iter()
        .filter(|c| c.won.is_empty())
        .map(|c| c.rule.as_str())
        .collect();
    assert!(
        never.is_empty(),
        "rules that win in no case of rules/tests: {never:?}\n{}",
        geosem_engine::fixtures::render_coverage(&cov)
    );
}

#[test]
fn coverage_counts_wins_and_fired_cases_and_a_made_up_name_under_its_pattern() {
    let ctx = FixtureContext::default();
    let text = r#"
cases:
  - name: a plan step wins
    facts:
      target: Cup
      plan_step: [rotate_right, backtrack]
    expect: {rule: continue_backtrack}
  - name: nothing else applies
    facts:
      target: Cup
      scan: [8, 8, 1]
      frontier: 3
      free: {left: 0.2, middle: 0.2, right: 0.2}
    expect: {rule: default_turn}
"#;
    let all = run_text(Path::new("cov.yaml"), text, &ctx).unwrap();
    let cov = geosem_engine::fixtures::coverage(
        &[
            "continue_*",
            "continue_bypass",
            "default_turn",
            "target_found",
        ],
        &all,
    );
    let by = |r: &str| cov.iter().find(|c| c.rule == r).unwrap();
    assert_eq!(by("continue_*").won, vec!["cov.yaml:3".to_string()]);
    assert!(by("continue_bypass").won.is_empty());
    assert_eq!(by("default_turn").won, vec!["cov.yaml:8".to_string()]);
    assert_eq!(by("default_turn").fired, vec!["cov.yaml:3".to_string()]);
    let table = geosem_engine::fixtures::render_coverage(&cov);
    assert!(table.contains("NEVER FIRED"), "{table}");
}

#[test]
fn wrong_expectation_fails_and_shows_both_sides() {
    let text = r#"
cases:
  - name: wrong on purpose
    facts:
      target: Orange
      detections: [{class: Orange, confidence: 0.9, area: middle, distance: 0.5, track: 1}]
      free: {middle: 0.5}
      sightings: [[0, 1, 0], [1, 1, 1], [2, 1, 2]]
    expect:
      action: forward
      relations:
        target_close: [[0, left, 0.5]]
"#;
    let results = run_text(Path::new("wrong.yaml"), text, &FixtureContext::default()).unwrap();
    assert_eq!(results.len(), 1);
    assert!(!results[0].passed());
    let report = render_report(&results);
    assert!(
        report.contains("FAIL  wrong.yaml:3  wrong on purpose"),
        "{report}"
    );
    assert!(report.contains("expected"), "{report}");
    assert!(
        report.contains("stop_found"),
        "the actual action is shown: {report}"
    );
    assert!(
        report.contains("(0, middle, 0.5)"),
        "the actual relation row is shown: {report}"
    );
    assert!(report.contains("0 passed, 1 failed"), "{report}");
}

#[test]
fn malformed_fixture_names_file_and_line() {
    let text = "cases:\n  - name: x\n    facts:\n      target: Cup\n      detections: [{class: Cup, confidence: high, area: middle}]\n    expect: {}\n";
    let err = run_text(Path::new("bad.yaml"), text, &FixtureContext::default()).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, FixtureError::Yaml { .. }), "{msg}");
    assert!(msg.starts_with("bad.yaml:"), "{msg}");
    assert!(
        msg.contains("line 5") || msg.contains(":5:"),
        "names line 5: {msg}"
    );
}

#[test]
fn fixture_with_unknown_field_is_refused() {
    let text = "cases:\n  - name: x\n    facts: {target: Cup, detectionz: []}\n    expect: {}\n";
    let msg = run_text(Path::new("typo.yaml"), text, &FixtureContext::default())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("detectionz"), "{msg}");
}

#[test]
fn fixture_expecting_an_undeclared_relation_is_an_error() {
    let text =
        "cases:\n  - name: x\n    facts: {target: Cup}\n    expect: {relations: {no_such: []}}\n";
    let msg = run_text(Path::new("rel.yaml"), text, &FixtureContext::default())
        .unwrap_err()
        .to_string();
    // At the key, before the case runs.
    assert!(
        msg.starts_with("rel.yaml:4:26:") && msg.contains("no_such"),
        "{msg}"
    );
}

#[test]
fn broken_turtle_names_file_line_and_column_and_keeps_the_store() {
    let mut k = Knowledge::embedded().unwrap();
    let before = k.store().len().unwrap();
    let bad =
        "@prefix gs: <https://geosem.dev/ontology#> .\ngs:A a gs:B .\ngs:C gs:D \"unterminated .\n";
    let err = k
        .load_turtle(Path::new("ontology/bad.ttl"), bad)
        .unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, KnowledgeError::Turtle { .. }), "{msg}");
    assert!(msg.starts_with("ontology/bad.ttl:3:"), "{msg}");
    assert_eq!(
        k.store().len().unwrap(),
        before,
        "nothing of the bad file was stored"
    );
}

#[test]
fn broken_sparql_names_file_line_and_column() {
    let err = QueryFile::parse(
        Path::new("rules/queries/rel.rq"),
        "PREFIX gs: <x:>\nSELECT ?a WHERE {\n  ?a gs:b ?c \n  FILTER(\n}\n",
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, KnowledgeError::Sparql { .. }), "{msg}");
    assert!(msg.starts_with("rules/queries/rel.rq:"), "{msg}");
    // The unclosed FILTER( is reported where the parser gives up: the end.
    assert!(
        msg.starts_with("rules/queries/rel.rq:6:1:"),
        "names line and column: {msg}"
    );
}

#[test]
fn query_for_an_undeclared_relation_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("nonsense.rq"),
        "SELECT ?x WHERE { ?x ?p ?o }",
    )
    .unwrap();
    let msg = QuerySet::load_dir(dir.path()).unwrap_err().to_string();
    assert!(
        msg.contains("nonsense.rq") && msg.contains("no relation `nonsense`"),
        "{msg}"
    );
}

#[test]
fn query_with_wrong_column_count_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("rel.rq"), "SELECT ?x WHERE { ?x ?p ?o }").unwrap();
    let msg = QuerySet::load_dir(dir.path()).unwrap_err().to_string();
    assert!(msg.contains("rel.rq") && msg.contains("3 columns"), "{msg}");
}

#[test]
fn shipped_queries_load_from_disk_like_the_embedded_ones() {
    let q = QuerySet::load_dir(&repo().join("rules/queries")).unwrap();
    let e = QuerySet::embedded().unwrap();
    let names = |s: &QuerySet| {
        s.queries()
            .iter()
            .map(|q| q.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&q), names(&e), "every rules/queries/*.rq is embedded");
}

#[test]
fn a_target_that_cannot_be_an_iri_names_the_fixture_file_line_and_case() {
    let text = "cases:\n  - name: odd target\n    facts:\n      target: 'Ora\\ge'\n    expect:\n      action: forward\n";
    let e = run_text(Path::new("odd.yaml"), text, &FixtureContext::default()).unwrap_err();
    let msg = e.to_string();
    // No class of the knowledge: refused before any query is built from it.
    assert!(
        msg.starts_with("odd.yaml:4:15: case `odd target`: facts.target:"),
        "{msg}"
    );
    assert!(msg.contains("is not an object class"), "{msg}");
}
