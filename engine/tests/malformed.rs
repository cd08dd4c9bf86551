//! Mutants of a shipped rule fixture: each runs (its cases pass or fail) or
//! gives an error that names the file, never a panic.

#[path = "../../tests/support/mutate.rs"]
mod mutate;

use geosem_engine::fixtures::{run_text, FixtureContext};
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
