//! rules/policy.dl against the engine: the contract build.rs compiles the
//! rules with (engine/build_support/contract.rs) names what the engine
//! knows, and a broken rule fails in the rules' terms at its line.

use geosem_engine::Plan;
use geosem_engine::PolicyProgram;
use geosem_engine::{Action, EngineConfig, Outcome, SceneLayout};

include!("../build_support/contract.rs");

const SHIPPED: &str = include_str!("../../rules/policy.dl");

fn queries() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/queries");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            name.strip_suffix(".rq").map(str::to_string)
        })
        .collect();
    names.sort();
    names
}

const PARAMS: &str = include_str!("../../rules/params.yaml");

fn compile(text: &str) -> Result<geosem_dl::Compiled, geosem_dl::CompileError> {
    let contract = contract(queries(), param_names(PARAMS));
    geosem_dl::compile("rules/policy.dl", text, &contract)
}

/// The message of rules that must not compile.
fn fails(text: &str) -> String {
    match compile(text) {
        Ok(_) => panic!("the edited rules compile"),
        Err(e) => e.to_string(),
    }
}

/// The shipped rules with `from` replaced by `to` (once, where it is first).
fn edited(from: &str, to: &str) -> String {
    assert!(SHIPPED.contains(from), "{from:?} is in rules/policy.dl");
    SHIPPED.replacen(from, to, 1)
}

/// The line and column of the first `what` after `after` in `text`.
fn position(text: &str, after: &str, what: &str) -> String {
    let start = text.find(after).unwrap();
    let at = start + text[start..].find(what).unwrap();
    let line = text[..at].matches('\n').count() + 1;
    let col = text[..at].rfind('\n').map_or(at, |nl| at - nl - 1) + 1;
    format!("rules/policy.dl:{line}:{col}:")
}

#[test]
fn the_contract_names_the_engines_actions_outcomes_plans_areas_and_parameters() {
    let mut actions: Vec<&str> = Action::ALL.iter().map(|a| a.name()).collect();
    actions.extend(Plan::KINDS);
    assert_eq!(ACTIONS.to_vec(), actions);
    let outcomes: Vec<&str> = [Outcome::Start, Outcome::Moved, Outcome::Blocked]
        .iter()
        .map(|o| o.name())
        .collect();
    assert_eq!(OUTCOMES.to_vec(), outcomes);
    assert_eq!(PLANS, Plan::KINDS);
    let areas: Vec<String> = SceneLayout::default()
        .areas
        .iter()
        .map(|a| a.name.clone())
        .collect();
    assert_eq!(AREAS.to_vec(), areas);
    // The names the build reads off rules/params.yaml are those its loader
    // gives the engine.
    let mut names = param_names(PARAMS);
    names.sort();
    let config = EngineConfig::default();
    let params: Vec<String> = config.params.keys().cloned().collect();
    assert_eq!(names, params);
    assert!(names.len() >= 20, "{names:?}");
}

#[test]
fn the_built_program_is_the_shipped_rules_compiled() {
    let c = compile(SHIPPED).unwrap();
    let relations: Vec<(&str, usize)> = c
        .relations
        .iter()
        .map(|r| (r.name.as_str(), r.columns.len()))
        .collect();
    assert_eq!(relations, PolicyProgram::RELATIONS);
    assert_eq!(c.rules, PolicyProgram::RULES);
    for rule in ["target_found", "free_space", "default_turn", "continue_*"] {
        assert!(c.rules.iter().any(|n| n == rule), "{rule} in {:?}", c.rules);
    }
}

#[test]
fn the_rules_are_written_without_rust() {
    for (i, line) in SHIPPED.lines().enumerate() {
        for rust in [
            "F(", "format!", "intern(", "<--", ".0 ", ".0)", "*c", "as f64",
        ] {
            assert!(!line.contains(rust), "line {}: {rust:?} in {line}", i + 1);
        }
    }
}

#[test]
fn a_misspelt_action_fails_at_its_line_and_column_with_the_name() {
    let text = edited(
        "candidate(20, act, \"last_step\"",
        "candidate(20, \"forwrd\", \"last_step\"",
    );
    let msg = fails(&text);
    let at = position(&text, "candidate(20, \"forwrd\"", "\"forwrd\"");
    assert!(msg.starts_with(&at), "{at} in {msg}");
    assert!(
        msg.contains("unknown action `forwrd` (did you mean `forward`?)"),
        "{msg}"
    );
}

#[test]
fn a_misspelt_relation_fails_at_its_line_and_column_with_the_name() {
    let text = edited(
        "target_memory(act), target_count(0)",
        "target_memroy(act), target_count(0)",
    );
    let msg = fails(&text);
    let at = position(&text, "target_memroy(act)", "target_memroy");
    assert!(msg.starts_with(&at), "{at} in {msg}");
    assert!(
        msg.contains("unknown relation `target_memroy` (did you mean `target_memory`?)"),
        "{msg}"
    );
}

#[test]
fn a_relation_the_engine_reads_must_be_output() {
    let msg = fails(&edited(".output best_area\n", ""));
    assert!(
        msg.contains("the engine reads relation `best_area`") && msg.contains(".output best_area"),
        "{msg}"
    );
}

#[test]
fn a_relation_the_engine_fills_must_keep_the_column_types_it_fills() {
    let msg = fails(&edited(".decl spins(n: number)", ".decl spins(n: float)"));
    assert!(
        msg.contains("the engine has relation `spins` as (number); declared here as (float)"),
        "{msg}"
    );
}

#[test]
fn an_unknown_parameter_area_or_rule_name_is_named_with_the_nearest() {
    let msg = fails(&edited("$glimpse_confidence", "$glimpse_confidense"));
    assert!(
        msg.contains(
            "unknown parameter `$glimpse_confidense` (did you mean `$glimpse_confidence`?)"
        ),
        "{msg}"
    );
    let msg = fails(&edited(
        "free(\"middle\", d), d >= $clearance",
        "free(\"midle\", d), d >= $clearance",
    ));
    assert!(
        msg.contains("unknown area `midle` (did you mean `middle`?)"),
        "{msg}"
    );
    let msg = fails(&edited(
        "last_rule(\"back_to_view\")",
        "last_rule(\"back_to_veiw\")",
    ));
    assert!(
        msg.contains("unknown rule `back_to_veiw` (did you mean `back_to_view`?)"),
        "{msg}"
    );
}

#[test]
fn a_misspelt_continue_rule_is_refused_at_its_line_and_column() {
    let text = edited("\"continue_bypass\"", "\"continue_bypas\"");
    let msg = fails(&text);
    let at = position(&text, "\"continue_bypas\"", "\"continue_bypas\"");
    let want = format!("{at} rule `continue_bypas`: a rule named `continue_<plan>` takes the next step of that plan, and `bypas` is no plan (did you mean `continue_bypass`?)");
    assert!(msg.lines().any(|l| l.starts_with(&want)), "{want} in {msg}");
    // And the bypass it was meant to continue now has no rule that does.
    assert!(msg.contains("plan `bypass` starts here"), "{msg}");
}

#[test]
fn rules_without_a_rule_that_continues_the_bypass_are_refused_where_it_starts() {
    // The other plans' rule rules the bypass out: without its own, a bypass
    // would end after its first step.
    let rule = "candidate(95, act, \"continue_bypass\", 0, \"step of the bypass plan\") :-\n    plan_step(act, \"bypass\").\n";
    let text = edited(rule, "");
    let msg = fails(&text);
    let at = position(&text, "candidate(", "\"bypass\"");
    assert!(msg.starts_with(&at), "{at} in {msg}");
    assert!(
        msg.contains("plan `bypass` starts here, but no rule takes its next steps: the engine follows a plan while a rule named `continue_bypass`"),
        "{msg}"
    );
}

#[test]
fn the_names_the_engine_matches_are_those_the_rules_are_checked_against() {
    // One definition (build_support/names.rs): the engine's plans and the
    // areas it reads are the contract's.
    assert_eq!(Plan::KINDS, PLANS);
    assert_eq!(
        [Plan::BYPASS, Plan::BACKTRACK],
        [PLAN_BYPASS, PLAN_BACKTRACK]
    );
    let layout = SceneLayout::default();
    for area in [AREA_LEFT, AREA_MIDDLE, AREA_RIGHT] {
        assert!(layout.areas.iter().any(|a| a.name == area), "{area}");
    }
    let c = compile(SHIPPED).unwrap();
    for plan in PLANS {
        let named = format!("{CONTINUE_PREFIX}{plan}");
        let template = format!("{CONTINUE_PREFIX}*");
        assert!(
            c.rules.iter().any(|r| *r == named || *r == template),
            "{plan}: {:?}",
            c.rules
        );
    }
}
