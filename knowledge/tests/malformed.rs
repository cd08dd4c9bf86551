//! Mutants of the shipped ontology and rule queries: each gives a value or
//! an error that names the file, never a panic, and a Turtle file that fails
//! to load leaves the store exactly as it was.

#[path = "../../tests/support/mutate.rs"]
mod mutate;

use geosem_knowledge::{Knowledge, QueryFile};
use mutate::Mutator;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

const MUTANTS: usize = 150;

fn repo_file(rel: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every quad of the store, sorted, as text.
fn contents(k: &Knowledge) -> Vec<String> {
    let mut quads: Vec<String> = k
        .store()
        .iter()
        .map(|q| q.expect("a readable quad").to_string())
        .collect();
    quads.sort();
    quads
}

#[test]
fn a_malformed_turtle_file_is_a_located_error_and_the_store_keeps_what_it_had() {
    let mut k = Knowledge::empty().unwrap();
    k.load_turtle(
        Path::new("ontology/core.ttl"),
        &repo_file("ontology/core.ttl"),
    )
    .unwrap();
    let label = "ontology/office.ttl";
    let src = repo_file(label);
    let mut m = Mutator::new(11);
    let mut errors = 0;
    for i in 0..MUTANTS {
        let text = m.mutate(&src);
        let before = contents(&k);
        let mut trial = k.clone();
        match catch_unwind(AssertUnwindSafe(|| {
            trial.load_turtle(Path::new(label), &text)
        })) {
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                errors += 1;
                let msg = e.to_string();
                assert!(msg.starts_with(&format!("{label}:")), "mutant {i}: {msg}");
                assert_eq!(
                    contents(&k),
                    before,
                    "mutant {i} changed the store:\n{text}"
                );
            }
            Err(_) => panic!("mutant {i} of {label} panicked the loader:\n{text}"),
        }
        // The clone shares the store: undo a mutant that loaded.
        k = Knowledge::empty().unwrap();
        k.load_turtle(
            Path::new("ontology/core.ttl"),
            &repo_file("ontology/core.ttl"),
        )
        .unwrap();
    }
    assert!(errors > MUTANTS / 10, "only {errors} mutants were errors");
}

#[test]
fn a_malformed_rule_query_is_a_located_error_or_runs_never_a_panic() {
    let k = Knowledge::embedded().unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../rules/queries");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rq"))
        .collect();
    names.sort();
    for (s, path) in names.iter().enumerate() {
        let label = format!(
            "rules/queries/{}",
            path.file_name().unwrap().to_string_lossy()
        );
        let src = std::fs::read_to_string(path).unwrap();
        let mut m = Mutator::new(100 + s as u64);
        for i in 0..MUTANTS / 5 {
            let text = m.mutate(&src);
            let run = catch_unwind(AssertUnwindSafe(|| {
                QueryFile::parse(Path::new(&label), &text)
                    .and_then(|q| q.run(&k, &[("target", "Cup")]).map(|_| ()))
            }));
            match run {
                Ok(Ok(())) => {}
                Ok(Err(e)) => {
                    let msg = e.to_string();
                    assert!(msg.contains(&label), "mutant {i} of {label}: {msg}");
                }
                Err(_) => panic!("mutant {i} of {label} panicked:\n{text}"),
            }
        }
    }
}
