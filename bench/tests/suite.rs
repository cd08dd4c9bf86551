//! Suites and runs: malformed suites name file and line; the same suite and
//! seed give the same CSV (latency columns aside); the oracle is near SPL 1.

use geosem_bench::report::{csv, LATENCY_COLUMNS};
use geosem_bench::{flatten_probabilities, PROBABILITY_RELATIONS};
use geosem_bench::{run_suite, PolicyKind, Suite, SuiteError};

// Embedded worlds only: generated ones are covered by tests/generate.rs,
// and generating them in a debug build takes seconds each.
const SMALL: &str = "\
name: small
seed: 3
max_steps: 40
entries:
  - { world: paper-cup, world_start: true, starts: 3 }
  - { world: house-2, starts: 2 }
";

fn without_latency(csv: &str) -> Vec<String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !LATENCY_COLUMNS.contains(&header[i]))
        .collect();
    csv.lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter()
                .map(|&i| f.get(i).copied().unwrap_or(""))
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

#[test]
fn the_same_suite_and_seed_give_the_same_csv() {
    let suite = Suite::from_yaml_str(SMALL, "small.yaml", None).unwrap();
    let episodes = suite.plan(suite.seed).unwrap();
    assert_eq!(episodes.len(), 6);
    let policies = [PolicyKind::Geosem, PolicyKind::Frontier];
    let a = csv(&run_suite(&episodes, &policies, 2, &|_| {}));
    let again = suite.plan(suite.seed).unwrap();
    let b = csv(&run_suite(&again, &policies, 1, &|_| {}));
    assert_eq!(a.lines().count(), 1 + 12);
    assert_eq!(without_latency(&a), without_latency(&b));
}

#[test]
fn another_seed_draws_other_start_poses() {
    let suite = Suite::from_yaml_str(SMALL, "small.yaml", None).unwrap();
    let a = suite.plan(1).unwrap();
    let b = suite.plan(2).unwrap();
    assert!(a.iter().zip(&b).skip(1).any(|(x, y)| x.start != y.start));
}

#[test]
fn the_oracle_reaches_spl_near_one() {
    let suite = Suite::from_yaml_str(
        &SMALL.replace("max_steps: 40", "max_steps: 300"),
        "small.yaml",
        None,
    )
    .unwrap();
    let episodes = suite.plan(suite.seed).unwrap();
    let rows = run_suite(&episodes, &[PolicyKind::Oracle], 2, &|_| {});
    for r in &rows {
        assert!(
            r.success,
            "oracle failed on {} (episode {}): {:?}",
            r.world, r.episode, r.end
        );
        assert!(r.spl() > 0.95, "oracle SPL {} on {}", r.spl(), r.world);
    }
}

#[test]
fn a_malformed_suite_names_file_and_line() {
    let src = "name: bad\nseed: 1\nentries:\n  - { world: paper-cup, strats: 2 }\n";
    let e = Suite::from_yaml_str(src, "suites/bad.yaml", None).unwrap_err();
    match &e {
        SuiteError::Parse { file, line, .. } => {
            assert_eq!(file, "suites/bad.yaml");
            assert_eq!(*line, 4);
        }
        other => panic!("expected a parse error, got {other}"),
    }
    assert!(e.to_string().starts_with("suites/bad.yaml:4:"), "{e}");
}

#[test]
fn an_impossible_entry_names_file_line_and_field() {
    let src = "entries:\n  - { world: paper-cup }\n  - { world: paper-cup, generate: { kind: house, seeds: [1, 2] } }\n";
    let e = Suite::from_yaml_str(src, "s.yaml", None)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("s.yaml:3: entries[1]"), "{e}");
    let src = "entries:\n  - { generate: { kind: castle, seeds: [1, 2] } }\n";
    let e = Suite::from_yaml_str(src, "s.yaml", None)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("s.yaml:2: entries[0].generate.kind") && e.contains("castle"),
        "{e}"
    );
    let e = Suite::from_yaml_str("entries:\n  - { world: nowhere.yaml }\n", "s.yaml", None)
        .unwrap()
        .plan(0)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("s.yaml:2: entries[0].world") && e.contains("nowhere.yaml"),
        "{e}"
    );
}

#[test]
fn the_default_suite_parses_and_unknown_policies_are_errors() {
    Suite::default_suite().unwrap();
    assert_eq!(PolicyKind::parse_list("all").unwrap().len(), 6);
    let e = PolicyKind::parse_list("geosem,astar")
        .unwrap_err()
        .to_string();
    assert!(e.contains("astar") && e.contains("frontier"), "{e}");
}

#[test]
fn no_knowledge_flattens_every_relation_probability() {
    let engine = geosem_engine::Engine::with_defaults("Cup").unwrap();
    let flat = flatten_probabilities(engine.knowledge_rows(), 0.5);
    let mut seen = 0;
    for name in PROBABILITY_RELATIONS {
        for row in flat.get(name).into_iter().flatten() {
            assert_eq!(
                row.last().and_then(|v| v.as_f64()),
                Some(0.5),
                "{name}: {row:?}"
            );
            seen += 1;
        }
    }
    assert!(seen > 10, "the knowledge has relation rows");
    // Everything else is untouched.
    for (name, rows) in engine.knowledge_rows() {
        if !PROBABILITY_RELATIONS.contains(&name.as_str()) {
            assert_eq!(flat.get(name), Some(rows));
        }
    }
}

#[test]
fn geosem_learning_carries_what_it_learned_to_the_next_episode_of_a_world() {
    // The default suite's first two entries (the same start poses), cut
    // short: paper-cup's episodes end within 70 steps.
    let src = "name: learn\nseed: 1\nmax_steps: 80\nmin_shortest: 1.5\nentries:\n  - { world: paper-office, world_start: true, starts: 0 }\n  - { world: paper-cup, world_start: true, starts: 7 }\n";
    let suite = Suite::from_yaml_str(src, "learn.yaml", None).unwrap();
    let episodes = suite.plan(suite.seed).unwrap();
    let policies = [PolicyKind::Geosem, PolicyKind::GeosemLearning];
    let rows = run_suite(&episodes, &policies, 2, &|_| {});
    let of = |p: &str| -> Vec<_> { rows.iter().filter(|r| r.policy == p).collect() };
    let (plain, learning) = (of("geosem"), of("geosem-learning"));
    assert_eq!(learning.len(), episodes.len());
    let same = |a: &&geosem_bench::EpisodeRow, b: &&geosem_bench::EpisodeRow| {
        (a.steps, a.success, a.path_length) == (b.steps, b.success, b.path_length)
    };
    // The first episode of a world starts from the prior alone.
    for world in ["paper-office", "paper-cup"] {
        let first =
            |rs: &[&geosem_bench::EpisodeRow]| rs.iter().position(|r| r.world == world).unwrap();
        let (a, b) = (first(&plain), first(&learning));
        assert!(same(&plain[a], &learning[b]), "first episode in {world}");
    }
    // A later one starts from what the earlier ones learned.
    assert!(
        plain.iter().zip(&learning).any(|(a, b)| !same(a, b)),
        "learning changed no later episode"
    );
    // In suite order on one thread per world, whatever the job count.
    let again = run_suite(&episodes, &[PolicyKind::GeosemLearning], 1, &|_| {});
    assert_eq!(
        without_latency(&csv(&again)),
        without_latency(&csv(&learning
            .iter()
            .map(|r| (*r).clone())
            .collect::<Vec<_>>()))
    );
}

#[test]
fn suite_numbers_beyond_their_limits_are_refused_naming_the_limit() {
    let e = Suite::from_yaml_str(
        "entries:\n  - { world: paper-cup, starts: 4000000000 }\n",
        "s.yaml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("s.yaml:2: entries[0].starts:")
            && e.contains("4000000000")
            && e.contains("MAX_STARTS")
            && e.contains(&geosem_bench::MAX_STARTS.to_string()),
        "{e}"
    );
    let e = Suite::from_yaml_str(
        "name: x\nmin_shortest: .nan\nentries:\n  - { world: paper-cup }\n",
        "s.yaml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("s.yaml:2: min_shortest:") && e.contains("NaN"),
        "{e}"
    );
    let e = Suite::from_yaml_str(
        "max_steps: 4000000000\nentries:\n  - { world: paper-cup }\n",
        "s.yaml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("s.yaml:1: max_steps:") && e.contains("MAX_STEPS"),
        "{e}"
    );
    // Within each limit, but together too many episodes.
    let e = Suite::from_yaml_str(
        "entries:\n  - { generate: { kind: house, seeds: [0, 9000] }, starts: 1000 }\n",
        "s.yaml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("MAX_EPISODES"), "{e}");
}

#[test]
fn a_misspelt_suite_target_is_refused_before_planning_with_a_suggestion() {
    let e = Suite::from_yaml_str(
        "entries:\n  - { world: paper-cup, targets: [Cup, bottle] }\n",
        "s.yaml",
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("s.yaml:2: entries[0].targets[1]:") && e.contains("did you mean Bottle?"),
        "{e}"
    );
}

#[test]
fn a_target_missing_from_one_world_is_a_warning_and_the_rest_is_planned() {
    // paper-cup has no Laptop; the Cup episodes are still planned.
    let suite = Suite::from_yaml_str(
        "entries:\n  - { world: paper-cup, targets: [Cup, Laptop], starts: 1 }\n",
        "s.yaml",
        None,
    )
    .unwrap();
    let plan = suite.plan_with_warnings(0).unwrap();
    assert!(
        !plan.episodes.is_empty() && plan.episodes.iter().all(|e| e.target == "Cup"),
        "{:?}",
        plan.episodes.iter().map(|e| &e.target).collect::<Vec<_>>()
    );
    let w: Vec<String> = plan.warnings.iter().map(|w| w.to_string()).collect();
    assert!(
        w.len() == 1
            && w[0].starts_with("s.yaml:2: entries[0].targets")
            && w[0].contains("no Laptop"),
        "{w:?}"
    );
}
