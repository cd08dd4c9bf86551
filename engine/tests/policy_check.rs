//! The checks build.rs runs on rules/policy.dl before the ascent macro: a
//! malformed rules file gets its line and what is wrong, not a macro panic.

include!("../build_support/policy_check.rs");

#[test]
fn the_shipped_policy_passes_the_checks() {
    let rules = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/policy.dl"))
        .unwrap();
    let rels = parse_relations(&rules).unwrap();
    assert!(rels.iter().any(|(n, a, _)| n == "candidate" && *a == 5));
    lint(&rules).unwrap();
}

#[test]
fn a_nullary_relation_is_refused_with_its_line() {
    let rules = "relation a(i64);\n\nrelation done();\n";
    let (line, msg) = parse_relations(rules).unwrap_err();
    assert_eq!(line, 3);
    assert!(msg.contains("`done` has no columns"), "{msg}");
}

#[test]
fn an_unbound_aggregated_variable_is_refused_with_its_line() {
    let rules = "relation r(i64, i64);\nrelation s(i64);\ns(m) <-- agg m = max(x) in r(_, y);\n";
    let (line, msg) = lint(rules).unwrap_err();
    assert_eq!(line, 3);
    assert!(msg.contains("`x` does not appear in `r(_, y)`"), "{msg}");
}

#[test]
fn a_relation_declared_twice_is_refused() {
    let rules = "relation r(i64);\nrelation r(i64, i64);\n";
    let (line, msg) = parse_relations(rules).unwrap_err();
    assert_eq!(line, 2);
    assert!(msg.contains("declared twice"), "{msg}");
}

#[test]
fn a_declaration_without_columns_is_refused() {
    let (line, msg) = parse_relations("// x\nrelation broken;\n").unwrap_err();
    assert_eq!(line, 2);
    assert!(msg.contains("without a column list"), "{msg}");
}

#[test]
fn the_rule_names_of_the_candidate_heads_are_read_literal_or_as_a_pattern() {
    let rules = "candidate(100, \"stop_found\", \"target_found\", *c,\n    format!(\"x\")) <-- a(c);\n\
                 candidate(70, *act, intern(&format!(\"continue_{plan}\")), F(0.0),\n\
                 // candidate(1, \"forward\", \"commented_out\", F(0.0), \"\".into()) <-- b(1);\n\
                 candidate(5, f(\"a, b\"), \"after_a_quoted_comma\", F(0.0), \"\".into()) <-- c(1);\n";
    assert_eq!(
        parse_rule_names(rules),
        vec!["after_a_quoted_comma", "continue_*", "target_found"]
    );
    let shipped =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/policy.dl"))
            .unwrap();
    let names = parse_rule_names(&shipped);
    for rule in ["target_found", "free_space", "default_turn", "continue_*"] {
        assert!(names.iter().any(|n| n == rule), "{rule} in {names:?}");
    }
}
