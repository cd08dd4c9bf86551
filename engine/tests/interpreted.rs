//! The rules interpreter (what `geosem rules test` runs on an edited rules
//! file) gives what the compiled program gives: on every case of
//! rules/tests, the same winner, the same ranked candidates and the same
//! rows of every relation.

use geosem_engine::fixtures::{
    evaluate_both, fixture_files, render_report, run_file, run_text, FixtureContext,
};
use geosem_engine::{Evaluation, InterpretedRules, PolicyProgram, QuerySet};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn interpreted(source: &str, ctx: &FixtureContext) -> InterpretedRules {
    let queries = QuerySet::embedded().expect("the embedded queries load");
    InterpretedRules::from_source("rules/policy.dl", source, &queries, &ctx.config.params)
        .unwrap_or_else(|e| panic!("the rules interpret: {e}"))
}

/// What differs between the two evaluations of one case.
fn differences(compiled: &Evaluation, interpreted: &Evaluation) -> Vec<String> {
    let mut out = Vec::new();
    let (a, b) = (&compiled.candidates, &interpreted.candidates);
    if a.len() != b.len() {
        out.push(format!("{} candidates, interpreted {}", a.len(), b.len()));
    }
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let same = x.rule == y.rule
            && x.action == y.action
            && x.priority == y.priority
            && x.score.to_bits() == y.score.to_bits()
            && x.because == y.because;
        if !same {
            out.push(format!("candidate {i}: {x:?}\n   interpreted {y:?}"));
        }
    }
    for (name, _) in PolicyProgram::RELATIONS {
        // In the same order (sums add in it, ties of the ranking keep it),
        // floats bit for bit (`{:?}` tells -0 from 0), and as fixtures print them.
        let x = format!("{:?}", compiled.values(name).expect("a compiled relation"));
        let y = format!("{:?}", interpreted.values(name).unwrap_or_default());
        if x != y {
            out.push(format!("relation {name}: {x}\n   interpreted {y}"));
        }
        if compiled.rows(name) != interpreted.rows(name) {
            out.push(format!("relation {name} printed differently"));
        }
    }
    out
}

fn all_differences(source: &str) -> Vec<String> {
    let ctx = FixtureContext::default();
    let rules = interpreted(source, &ctx);
    let mut out = Vec::new();
    let mut cases = 0;
    for f in fixture_files(&repo().join("rules/tests")).unwrap() {
        for both in evaluate_both(&f, &ctx, &rules).unwrap() {
            cases += 1;
            for d in differences(&both.compiled, &both.interpreted) {
                out.push(format!("{}: {}: {d}", f.display(), both.case));
            }
        }
    }
    assert!(cases >= 60, "the cases of rules/tests ran: {cases}");
    out
}

#[test]
fn the_interpreter_derives_what_the_compiled_rules_derive_on_every_fixture_case() {
    let source = std::fs::read_to_string(repo().join("rules/policy.dl")).unwrap();
    let diffs = all_differences(&source);
    assert!(diffs.is_empty(), "{}", diffs.join("\n"));
}

fn policy() -> String {
    std::fs::read_to_string(repo().join("rules/policy.dl")).unwrap()
}

#[test]
fn an_edited_rules_file_is_tested_as_it_is_now_not_as_it_was_built() {
    let source = policy();
    let rule = "candidate(94, \"backward\", \"confirm_from_farther\"";
    assert!(
        source.contains(rule),
        "the rule this test edits is in rules/policy.dl"
    );
    let edited = source.replacen(
        rule,
        "candidate(4, \"backward\", \"confirm_from_farther\"",
        1,
    );
    let mut ctx = FixtureContext::default();
    ctx.rules = Some(interpreted(&edited, &ctx));
    let stop = repo().join("rules/tests/stop.yaml");
    let results = run_file(&stop, &ctx).unwrap();
    let failed: Vec<&str> = results
        .iter()
        .filter(|r| !r.passed())
        .map(|r| r.name.as_str())
        .collect();
    assert!(
        !failed.is_empty(),
        "a step back that no longer outranks going forward fails its cases"
    );
    ctx.rules = Some(interpreted(&source, &ctx));
    let results = run_file(&stop, &ctx).unwrap();
    assert!(
        results.iter().all(|r| r.passed()),
        "{}",
        render_report(&results)
    );
}

#[test]
fn a_rule_only_the_edited_file_has_is_known_to_the_fixtures() {
    let edited = format!(
        "{}\ncandidate(200, \"forward\", \"brand_new\", 1, \"new\") :- target(_).\n",
        policy()
    );
    let case = "cases:\n  - name: the new rule wins\n    facts: {target: Cup}\n    expect: {rule: brand_new, action: forward}\n";
    let path = Path::new("new.yaml");
    let mut ctx = FixtureContext::default();
    let err = run_text(path, case, &ctx).expect_err("the built rules have no such rule");
    assert!(err.to_string().contains("brand_new"), "{err}");
    ctx.rules = Some(interpreted(&edited, &ctx));
    let results = run_text(path, case, &ctx).unwrap();
    assert!(results[0].passed(), "{}", render_report(&results));
}

#[test]
fn a_rules_file_that_does_not_compile_is_refused_with_the_builds_message() {
    let edited = policy().replacen(
        "candidate(94, \"backward\"",
        "candidate(94, \"backwards\"",
        1,
    );
    let line = edited
        .lines()
        .position(|l| l.contains("\"backwards\""))
        .unwrap()
        + 1;
    let queries = QuerySet::embedded().unwrap();
    let params = FixtureContext::default().config.params;
    let err = InterpretedRules::from_source("rules/policy.dl", &edited, &queries, &params)
        .expect_err("an unknown action");
    assert!(
        err.to_string().starts_with(&format!(
            "rules/policy.dl:{line}:15: unknown action `backwards`"
        )),
        "{err}"
    );
}
