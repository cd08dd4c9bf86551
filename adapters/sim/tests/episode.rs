//! Whole episodes: the default policy and knowledge solve the paper's
//! real-world case, the way the paper tells it, and an episode is the same
//! every time for a seed.

use geosem_engine::knowledge::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{engine_config_for, run_episode, EpisodeOptions, EpisodeResult, World};

fn episode(name: &str, seed: u64) -> EpisodeResult {
    episode_with(name, seed, false)
}

/// Without the floor grid: the paper's Algorithm 1 alone (its narrative).
fn paper_episode(name: &str, seed: u64) -> EpisodeResult {
    episode_with(name, seed, true)
}

fn episode_with(name: &str, seed: u64, no_floor_grid: bool) -> EpisodeResult {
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
        no_floor_grid,
        ..EpisodeOptions::default()
    };
    run_episode(&world, engine, &options, |_| {}).unwrap()
}

#[test]
fn paper_cup_is_found_by_moving_toward_bottle_table_and_chair() {
    let r = paper_episode("paper-cup", 0);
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
    let r = paper_episode("paper-office", 0);
    assert!(r.success, "not found after {} steps", r.steps);
    let rules: Vec<&str> = r.records.iter().map(|s| s.decision.rule.as_str()).collect();
    assert!(
        rules.contains(&"zone_low_passage"),
        "leaves the office through a door: {rules:?}"
    );
    assert_eq!(rules.last(), Some(&"target_found"), "{rules:?}");
}

#[test]
fn with_the_floor_grid_both_paper_scenes_are_solved() {
    let cup = episode("paper-cup", 0);
    assert!(cup.success, "paper-cup not found after {} steps", cup.steps);
    let rules: Vec<&str> = cup
        .records
        .iter()
        .map(|s| s.decision.rule.as_str())
        .collect();
    assert_eq!(rules.first(), Some(&"relational_objects"), "{rules:?}");
    assert_eq!(rules.last(), Some(&"target_found"), "{rules:?}");
    assert!(cup.spl() > 0.5, "SPL {}", cup.spl());
    let office = episode("paper-office", 0);
    assert!(
        office.success,
        "paper-office not found after {} steps",
        office.steps
    );
    let rules: Vec<&str> = office
        .records
        .iter()
        .map(|s| s.decision.rule.as_str())
        .collect();
    assert!(rules.contains(&"explore_frontier"), "{rules:?}");
}

fn noisy_actions(seed: u64, noise: &str) -> Vec<geosem_engine::Action> {
    let world = World::embedded("house-1").unwrap();
    let engine = Engine::new(
        engine_config_for(&world),
        Knowledge::embedded().unwrap(),
        QuerySet::embedded().unwrap(),
        &world.target,
    )
    .unwrap();
    let noise: geosem_sim::Noise = noise.parse().unwrap();
    let options = EpisodeOptions {
        seed,
        max_steps: Some(80),
        detector: geosem_sim::ColourKeyOptions::default().with_noise(&noise, seed),
        ..EpisodeOptions::default()
    };
    let r = run_episode(&world, engine, &options, |_| {}).unwrap();
    r.records.iter().map(|s| s.decision.action).collect()
}

#[test]
fn the_seed_changes_the_detector_noise_and_the_episode() {
    // As `geosem run --world house-1 --seed 1|2 --noise miss=0.2` builds it.
    let one = noisy_actions(1, "miss=0.2");
    assert_eq!(one, noisy_actions(1, "miss=0.2"), "same seed, same episode");
    assert_ne!(
        one,
        noisy_actions(2, "miss=0.2"),
        "seeds 1 and 2 gave one episode"
    );
    // No noise: the seed changes nothing.
    assert_eq!(noisy_actions(1, "none"), noisy_actions(2, "none"));
}
