//! Whole episodes: the default policy and knowledge solve the paper's
//! real-world case, the way the paper tells it, and an episode is the same
//! every time for a seed.

use geosem_engine::Knowledge;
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

/// Plays a fixed list of actions (then gives up), noting the event time of
/// each frame; fails on the frame `fail_at` when set.
struct Scripted {
    actions: Vec<geosem_engine::Action>,
    times: Vec<f64>,
    fail_at: Option<u32>,
}

impl Scripted {
    fn new(actions: &[geosem_engine::Action]) -> Scripted {
        Scripted {
            actions: actions.to_vec(),
            times: Vec::new(),
            fail_at: None,
        }
    }
}

impl geosem_sim::Driver for Scripted {
    type Decision = geosem_engine::Action;
    type Error = String;

    fn decide(
        &mut self,
        view: &geosem_sim::EgoView<'_>,
        _outcome: geosem_engine::Outcome,
    ) -> Result<geosem_sim::Decided<geosem_engine::Action>, String> {
        if self.fail_at == Some(view.step) {
            return Err(format!("scripted failure at step {}", view.step));
        }
        self.times.push(view.time);
        let k = self.times.len() - 1;
        let action = self
            .actions
            .get(k)
            .copied()
            .unwrap_or(geosem_engine::Action::Stop(
                geosem_engine::StopReason::NotFound,
            ));
        Ok(geosem_sim::Decided {
            decision: action,
            engine_time: None,
        })
    }
}

fn drive_options(world: &World, max_steps: Option<u32>) -> geosem_sim::DriveOptions {
    geosem_sim::DriveOptions {
        target: world.target.clone(),
        max_steps,
        shortest: None,
        clock: geosem_sim::Clock::Motion,
    }
}

#[test]
fn a_stop_away_from_the_goal_is_declared_found_but_scores_nothing() {
    use geosem_engine::{Action, StopReason};
    let world = World::embedded("paper-cup").unwrap();
    let mut sim = geosem_sim::Sim::new(&world, 0).unwrap();
    assert!(!sim.is_success_pose(&world.target), "starts at the goal");
    let script = [
        Action::RotateLeft,
        Action::RotateLeft,
        Action::Stop(StopReason::Found),
    ];
    let mut driver = Scripted::new(&script);
    let mut seen = Vec::new();
    let r = geosem_sim::drive(&mut sim, &drive_options(&world, None), &mut driver, |s| {
        seen.push(s.decision)
    })
    .unwrap();
    assert_eq!(seen, script);
    assert_eq!(r.steps, 3);
    assert!(r.declared_found && !r.declared_not_found && !r.success);
    assert_eq!(r.spl(), 0.0);
    // Turned on the spot: no path, no progress, the goal as far as at the start.
    assert_eq!(r.path_length, 0.0);
    assert!(r.shortest.is_some_and(|l| l > 0.0), "{:?}", r.shortest);
    assert_eq!(r.distance_to_goal, r.shortest);
    assert_eq!(r.soft_spl(), 0.0);
    assert!(r.motion_time > 0.0 && r.sim_time >= r.motion_time);
    assert_eq!(r.records.last().and_then(|s| s.outcome), None);
}

#[test]
fn the_event_time_of_the_bench_clock_is_the_motion_alone() {
    use geosem_engine::Action;
    let world = World::embedded("paper-cup").unwrap();
    let mut sim = geosem_sim::Sim::new(&world, 0).unwrap();
    let mut driver = Scripted::new(&[Action::RotateLeft, Action::Forward, Action::RotateRight]);
    geosem_sim::drive(&mut sim, &drive_options(&world, None), &mut driver, |_| {}).unwrap();
    let mut twin = geosem_sim::Sim::new(&world, 0).unwrap();
    let mut motion = vec![0.0];
    for a in [Action::RotateLeft, Action::Forward, Action::RotateRight] {
        twin.execute(a);
        motion.push(twin.sim_time());
    }
    assert_eq!(driver.times, motion);
}

#[test]
fn a_driver_that_fails_aborts_the_episode_after_the_steps_it_took() {
    use geosem_engine::Action;
    let world = World::embedded("paper-cup").unwrap();
    let mut sim = geosem_sim::Sim::new(&world, 0).unwrap();
    let mut driver = Scripted::new(&[Action::RotateLeft; 5]);
    driver.fail_at = Some(3);
    let mut steps = 0;
    let aborted = geosem_sim::drive(&mut sim, &drive_options(&world, None), &mut driver, |_| {
        steps += 1
    })
    .unwrap_err();
    assert_eq!(aborted.error, "scripted failure at step 3");
    assert_eq!(steps, 2);
    assert_eq!(sim.steps(), 2, "nothing executed for the failed frame");
}

#[test]
fn a_step_limit_of_zero_decides_nothing_and_keeps_the_start_view() {
    let world = World::embedded("paper-cup").unwrap();
    let mut sim = geosem_sim::Sim::new(&world, 0).unwrap();
    let start = sim.render();
    let mut driver = Scripted::new(&[]);
    let r = geosem_sim::drive(
        &mut sim,
        &drive_options(&world, Some(0)),
        &mut driver,
        |_| {},
    )
    .unwrap();
    assert_eq!(r.steps, 0);
    assert!(r.records.is_empty() && driver.times.is_empty());
    assert!(!r.declared_found && !r.declared_not_found && !r.success);
    assert_eq!(r.last_frame, start);
}
