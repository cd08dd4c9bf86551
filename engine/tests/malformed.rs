//! Mutants of a shipped rule fixture: each runs (its cases pass or fail) or
//! gives an error that names the file, never a panic. And fixtures that
//! name what the rules do not know are located errors, not passing cases.

#[path = "../../tests/support/mutate.rs"]
mod mutate;

use geosem_engine::fixtures::{run_file, run_text, CaseResult, FixtureContext, FixtureError};
use geosem_engine::EngineConfig;
use mutate::Mutator;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

#[test]
fn a_malformed_fixture_is_a_located_error_or_runs_never_a_panic() {
    let label = "rules/tests/paper.yaml";
    let src = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(label))
        .unwrap();
    let ctx = FixtureContext::default();
    let mut m = Mutator::new(21);
    let mut errors = 0;
    for i in 0..60 {
        let text = m.mutate(&src);
        match catch_unwind(AssertUnwindSafe(|| run_text(Path::new(label), &text, &ctx))) {
            Ok(Ok(_)) => {}
            Ok(Err(e)) => {
                errors += 1;
                let msg = e.to_string();
                assert!(
                    msg.contains(label),
                    "mutant {i}: the error does not name the file: {msg}"
                );
            }
            Err(_) => panic!("mutant {i} of {label} panicked the fixture runner:\n{text}"),
        }
    }
    assert!(errors > 5, "only {errors} mutants were errors");
}

// The vocabulary of the rules (issue 12): each of these fixtures once ran,
// and most passed, on a name or number the rules do not know. Each is
// written to a file and run as `geosem rules test FILE` runs it.

/// Runs `text` as the fixture file `name` in a temporary directory; the
/// file's path, for matching messages.
fn run_fixture(
    name: &str,
    text: &str,
    ctx: &FixtureContext,
) -> (String, Result<Vec<CaseResult>, FixtureError>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    let result = run_file(&path, ctx);
    (path.display().to_string(), result)
}

/// The message of the error `text` gives, which must be one line starting
/// with `FILE:line:column: ` at `line`; returns it and the column.
fn located_error(text: &str, line: u64) -> (String, u64) {
    let (path, result) = run_fixture("case.yaml", text, &FixtureContext::default());
    let msg = match result {
        Ok(r) => panic!(
            "accepted, {} case(s), passed: {:?}",
            r.len(),
            r.iter().map(|c| c.passed()).collect::<Vec<_>>()
        ),
        Err(e) => e.to_string(),
    };
    assert!(!msg.contains('\n'), "one line: {msg}");
    let rest = msg
        .strip_prefix(&format!("{path}:"))
        .unwrap_or_else(|| panic!("starts with the file: {msg}"));
    let mut parts = rest.splitn(3, ':');
    let l: u64 = parts.next().unwrap().parse().expect("a line number");
    let c: u64 = parts
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|_| panic!("a column number: {msg}"));
    assert_eq!(l, line, "{msg}");
    assert!(c >= 1, "{msg}");
    assert!(parts.next().unwrap().starts_with(' '), "{msg}");
    (msg, c)
}

const HEAD: &str = "cases:\n  - name: c\n    facts:\n      target: Cup\n";

#[test]
fn a_misspelt_parameter_is_an_error_naming_the_nearest_parameter() {
    let text =
        format!("{HEAD}    params: {{found_estimat: 1.2}}\n    expect: {{action: forward}}\n");
    let (msg, column) = located_error(&text, 5);
    assert_eq!(column, 14, "points at the key: {msg}");
    assert!(
        msg.contains("params.found_estimat") && msg.contains("did you mean found_estimate?"),
        "{msg}"
    );
}

#[test]
fn a_parameter_of_the_configuration_is_known_to_the_fixtures() {
    let mut config = EngineConfig::default();
    config.params.insert("my_threshold".into(), 0.5);
    let ctx = FixtureContext {
        config,
        ..FixtureContext::default()
    };
    let text = format!("{HEAD}    params: {{my_threshold: 0.7}}\n    expect: {{}}\n");
    let (_, result) = run_fixture("own.yaml", &text, &ctx);
    assert!(result.is_ok(), "{:?}", result.err().map(|e| e.to_string()));
    let (_, result) = run_fixture("own.yaml", &text, &FixtureContext::default());
    assert!(result.is_err(), "unknown to the default configuration");
}

#[test]
fn an_unknown_area_is_an_error_not_the_leftmost_area() {
    let text = format!(
        "{HEAD}      detections: [{{class: Cup, confidence: 0.9, area: upstairs}}]\n    expect: {{}}\n"
    );
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("facts.detections[0].area")
            && msg.contains("\"upstairs\" is not an area")
            && msg.contains("left, middle, right"),
        "{msg}"
    );
    // A free-space key names an area too.
    let text = format!("{HEAD}      free: {{midle: 0.4}}\n    expect: {{}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(msg.contains("did you mean middle?"), "{msg}");
}

#[test]
fn an_area_the_case_declares_is_known_to_it() {
    let text = format!(
        "{HEAD}      areas: [[far_left, rotate_left], [middle, forward], [right, rotate_right]]\n      \
         detections: [{{class: Bottle, confidence: 0.9, area: far_left}}]\n      \
         free: {{far_left: 2.0, middle: 2.0, right: 2.0}}\n    expect: {{}}\n"
    );
    let (_, result) = run_fixture("areas.yaml", &text, &FixtureContext::default());
    assert!(result.is_ok(), "{:?}", result.err().map(|e| e.to_string()));
    // Free space to the horizon is infinite, and allowed.
    let text = format!("{HEAD}      free: {{middle: .inf}}\n    expect: {{}}\n");
    let (_, result) = run_fixture("inf.yaml", &text, &FixtureContext::default());
    assert!(result.is_ok(), "{:?}", result.err().map(|e| e.to_string()));
    let text = format!("{HEAD}      free: {{middle: .nan}}\n    expect: {{}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("facts.free.middle: free space must be"),
        "{msg}"
    );
    let text = format!("{HEAD}      areas: [[left, rotate_sideways]]\n    expect: {{}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("\"rotate_sideways\" is not an action"),
        "{msg}"
    );
}

#[test]
fn an_unknown_last_action_or_outcome_is_an_error() {
    let text = format!("{HEAD}      last: [teleport, moved]\n    expect: {{}}\n");
    let (msg, column) = located_error(&text, 5);
    assert_eq!(column, 14, "{msg}");
    assert!(
        msg.contains("facts.last[0]: \"teleport\" is not an action"),
        "{msg}"
    );
    let text = format!("{HEAD}      last: [forward, exploded]\n    expect: {{}}\n");
    let (msg, column) = located_error(&text, 5);
    assert_eq!(column, 23, "{msg}");
    assert!(
        msg.contains("\"exploded\" is not an outcome") && msg.contains("start, moved, blocked"),
        "{msg}"
    );
}

#[test]
fn a_confidence_that_is_nan_or_above_one_is_refused() {
    for bad in [".nan", "7.0", "-0.1", ".inf"] {
        let text = format!(
            "{HEAD}      detections: [{{class: Cup, confidence: {bad}, area: middle}}]\n    expect: {{}}\n"
        );
        let (msg, _) = located_error(&text, 5);
        assert!(
            msg.contains("facts.detections[0].confidence")
                && msg.contains("a finite number in [0, 1]"),
            "{bad}: {msg}"
        );
    }
}

#[test]
fn a_plan_step_outside_the_vocabulary_is_an_error_not_an_action() {
    // Before: the policy output the action `jump` and the case passed.
    let text = format!("{HEAD}      plan_step: [jump, nowhere]\n    expect: {{action: jump}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("facts.plan_step[0]: \"jump\" is not an action"),
        "{msg}"
    );
    let text = format!("{HEAD}      plan_step: [forward, nowhere]\n    expect: {{}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("\"nowhere\" is not a plan") && msg.contains("bypass, backtrack"),
        "{msg}"
    );
    let text = format!("{HEAD}    expect: {{action: jump}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("expect.action: \"jump\" is not an action or a plan"),
        "{msg}"
    );
}

#[test]
fn an_unknown_class_is_an_error_with_the_nearest_classes() {
    let text = format!(
        "{HEAD}      detections: [{{class: Botle, confidence: 0.9, area: middle}}]\n    expect: {{}}\n"
    );
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("\"Botle\" is not an object class") && msg.contains("Bottle"),
        "{msg}"
    );
    let text = "cases:\n  - name: c\n    facts:\n      target: cup\n    expect: {}\n";
    let (msg, column) = located_error(text, 4);
    assert_eq!(column, 15, "{msg}");
    assert!(
        msg.contains("facts.target") && msg.contains("did you mean Cup?"),
        "{msg}"
    );
}

#[test]
fn a_class_the_case_adds_in_turtle_is_known_to_that_case_only() {
    let text = "cases:\n  - name: own class\n    facts:\n      target: Teapot\n    knowledge:\n      \
                turtle: \"@prefix gs: <https://geosem.dev/ontology#> .\\n@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\\ngs:Teapot rdfs:subClassOf gs:Object .\"\n    \
                expect: {}\n  - name: other\n    facts:\n      target: Teapot\n    expect: {}\n";
    let (msg, _) = located_error(text, 10);
    assert!(
        msg.contains("case `other`") && msg.contains("\"Teapot\""),
        "{msg}"
    );
}

#[test]
fn an_empty_case_list_is_an_error() {
    let (msg, column) = located_error("# nothing yet\ncases: []\n", 2);
    assert_eq!(column, 8, "{msg}");
    assert!(msg.contains("no cases"), "{msg}");
}

#[test]
fn a_malformed_fixture_is_one_line_file_line_column_message() {
    // Before: `file: error: line 5 column 20` and a source snippet.
    let text = format!(
        "{HEAD}      detections: [{{class: Cup, confidence: high, area: middle}}]\n    expect: {{}}\n"
    );
    let (msg, column) = located_error(&text, 5);
    assert_eq!(column, 45, "at the value: {msg}");
    assert!(!msg.contains("line 5"), "no second location: {msg}");
    let (msg, column) = located_error("cases:\n  - name: [\n", 2);
    assert_eq!(column, 11, "at the unclosed bracket: {msg}");
    assert!(msg.contains("unclosed"), "{msg}");
}

#[test]
fn an_unknown_key_in_a_case_is_an_error_naming_the_nearest_key() {
    let text = format!("{HEAD}    expekt: {{action: forward}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("\"expekt\"") && msg.contains("did you mean expect?"),
        "{msg}"
    );
    let text = format!("{HEAD}      detectionz: []\n    expect: {{}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(msg.contains("did you mean detections?"), "{msg}");
}

#[test]
fn a_row_of_the_wrong_width_is_an_error_where_it_would_pass_silently() {
    // `removed` has two columns: a one-column row can never be present.
    let text = format!("{HEAD}    expect: {{absent: {{removed: [[middle]]}}}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("relation `removed` has 2 columns, this row has 1"),
        "{msg}"
    );
    let text = format!("{HEAD}    expect: {{absent: {{removd: []}}}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(msg.contains("did you mean removed?"), "{msg}");
}

#[test]
fn two_cases_of_one_name_are_an_error() {
    let text = format!(
        "{HEAD}    expect: {{}}\n  - name: c\n    facts: {{target: Cup}}\n    expect: {{}}\n"
    );
    let (msg, _) = located_error(&text, 6);
    assert!(
        msg.contains("the case at line 2 has this name already"),
        "{msg}"
    );
}

#[test]
fn an_unknown_last_rule_or_expected_rule_is_an_error() {
    // `last_rule` steers rules such as `undoes_target_turn`; misspelt, it
    // silently meant nothing.
    let text = format!("{HEAD}      last_rule: aproach_target\n    expect: {{}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(
        msg.contains("facts.last_rule: \"aproach_target\" is not a rule")
            && msg.contains("did you mean approach_target?"),
        "{msg}"
    );
    let text = format!("{HEAD}    expect: {{rule: targt_found}}\n");
    let (msg, _) = located_error(&text, 5);
    assert!(msg.contains("did you mean target_found?"), "{msg}");
    // A rule named by `format!` in rules/policy.dl is known by its pattern.
    let text = format!("{HEAD}      last_rule: continue_backtrack\n    expect: {{}}\n");
    let (_, result) = run_fixture("rule.yaml", &text, &FixtureContext::default());
    assert!(result.is_ok(), "{:?}", result.err().map(|e| e.to_string()));
}
