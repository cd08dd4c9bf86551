//! Whole episodes: the default policy and knowledge solve the paper's
//! real-world case, the way the paper tells it, and an episode is the same
//! every time for a seed.

use geosem_engine::knowledge::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{engine_config_for, run_episode, EpisodeOptions, EpisodeResult, World};

fn episode(name: &str, seed: u64) -> EpisodeResult {
    let world = World::embedded(name).unwrap();
    let engine = Engine::new(
        engine_config_for(&world),
        Knowledge::embedded().unwrap(),
        QuerySet::embedded().unwrap(),
        &world.target,
    )
    .unwrap();
    let options = EpisodeOptions {
        seed,
        ..EpisodeOptions::default()
    };
    run_episode(&world, engine, &options, |_| {}).unwrap()
}

#[test]
fn paper_cup_is_found_by_moving_toward_bottle_table_and_chair() {
    let r = episode("paper-cup", 0);
    assert!(r.success, "not found after {} steps", r.steps);
    let rules: Vec<&str> = r.records.iter().map(|s| s.decision.rule.as_str()).collect();
    assert_eq!(rules.first(), Some(&"relational_objects"), "{rules:?}");
    assert!(
        rules.contains(&"bypass_obstacle"),
        "goes around the chair: {rules:?}"
    );
    assert_eq!(rules.last(), Some(&"target_found"), "{rules:?}");
    assert!(r.spl() > 0.5, "SPL {}", r.spl());
}

#[test]
fn an_episode_is_deterministic_for_a_seed() {
    let a = episode("paper-cup", 7);
    let b = episode("paper-cup", 7);
    let actions = |r: &EpisodeResult| {
        r.records
            .iter()
            .map(|s| s.decision.action)
            .collect::<Vec<_>>()
    };
    assert_eq!(actions(&a), actions(&b));
    assert_eq!(a.path_length, b.path_length);
}

#[test]
fn paper_office_orange_is_found_through_the_doors() {
    let r = episode("paper-office", 0);
    assert!(r.success, "not found after {} steps", r.steps);
    let rules: Vec<&str> = r.records.iter().map(|s| s.decision.rule.as_str()).collect();
    assert!(
        rules.contains(&"zone_low_passage"),
        "leaves the office through a door: {rules:?}"
    );
    assert_eq!(rules.last(), Some(&"target_found"), "{rules:?}");
}
