//! The rules interpreter (what `geosem rules test` runs on an edited rules
//! file) gives what the compiled program gives: on every case of
//! rules/tests, the same winner, the same ranked candidates and the same
//! rows of every relation.

use geosem_engine::fixtures::{evaluate_both, fixture_files, FixtureContext};
use geosem_engine::interpreted::InterpretedRules;
use geosem_engine::policy::PolicyProgram;
use geosem_engine::{Evaluation, QuerySet};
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
