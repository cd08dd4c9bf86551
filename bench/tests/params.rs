//! The bench's policies read the parameters they are given (`geosem bench
//! --params FILE`): a changed value changes what the engine policies do,
//! and the built-in file given explicitly changes nothing.

use geosem_bench::report::{csv, LATENCY_COLUMNS};
use geosem_bench::{run_suite_with, EpisodeRow, PolicyKind, RunOptions, Suite};
use geosem_engine::ParamFile;

/// One episode: paper-cup from its own start, where geosem finds the cup.
const ONE: &str = "\
name: one
seed: 3
max_steps: 60
entries:
  - { world: paper-cup, world_start: true, starts: 0 }
";

const ENGINE_POLICIES: [PolicyKind; 2] = [PolicyKind::Geosem, PolicyKind::GeosemNoKnowledge];

fn rows(params: Option<ParamFile>) -> Vec<EpisodeRow> {
    let suite = Suite::from_yaml_str(ONE, "one.yaml", None).unwrap();
    let episodes = suite.plan(suite.seed).unwrap();
    assert_eq!(episodes.len(), 1);
    let options = RunOptions {
        params,
        ..RunOptions::default()
    };
    run_suite_with(&episodes, &ENGINE_POLICIES, 2, &options, &|_| {})
}

/// The built-in parameters with the value of `name` set to `value`.
fn changed(name: &str, value: f64) -> ParamFile {
    let mut file = ParamFile::embedded().unwrap().clone();
    let spec = file.params.get_mut(name).unwrap();
    assert_ne!(spec.value, value, "{name} is changed");
    spec.value = value;
    file.path = format!("{name}-{value}.yaml");
    file
}

/// The CSV without the latency columns (they are measured, not decided).
fn decided(rows: &[EpisodeRow]) -> Vec<String> {
    let text = csv(rows);
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !LATENCY_COLUMNS.contains(&header[i]))
        .collect();
    text.lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| f[i]).collect::<Vec<_>>().join(",")
        })
        .collect()
}

#[test]
fn a_changed_parameter_changes_every_engine_policys_episode() {
    let built_in = rows(None);
    for r in &built_in {
        assert!(r.error.is_none(), "{}: {:?}", r.policy, r.error);
        assert!(
            r.success,
            "{} finds the cup with the built-in values",
            r.policy
        );
    }
    // A glimpse needs a certainty no detection has: the cup is never
    // approached, so no episode can take the same way.
    let blind = rows(Some(changed("glimpse_confidence", 1.0)));
    assert_eq!(blind.len(), built_in.len());
    for (a, b) in built_in.iter().zip(&blind) {
        assert_eq!(a.policy, b.policy);
        assert!(b.error.is_none(), "{}: {:?}", b.policy, b.error);
        assert_ne!(
            (a.steps, &a.actions),
            (b.steps, &b.actions),
            "{} ignores glimpse_confidence 1.0",
            a.policy
        );
        assert!(
            !b.success,
            "{} found the cup without glimpsing it",
            b.policy
        );
    }
}

#[test]
fn the_built_in_parameters_given_explicitly_change_nothing() {
    let given = rows(Some(ParamFile::embedded().unwrap().clone()));
    assert_eq!(decided(&rows(None)), decided(&given));
}
