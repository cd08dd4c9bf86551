//! Online learning must not make the robot worse in the building it learns.
//! Regression for issue 7: the first blend counted every view that showed
//! one object without another as evidence against their relation, and the
//! second episode in the paper's office hit the step limit where the first
//! had found the target.

use geosem_engine::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{engine_config_for, run_episode, EpisodeOptions, EpisodeResult, World};

fn episode(world: &World, knowledge: &Knowledge) -> EpisodeResult {
    let mut config = engine_config_for(world);
    config.learn_online = true;
    let engine = Engine::new(
        config,
        knowledge.clone(),
        QuerySet::embedded().unwrap(),
        &world.target,
    )
    .unwrap();
    // The engine flushes what it learned into the shared store when the
    // episode drops it.
    run_episode(world, engine, &EpisodeOptions::default(), |_| {}).unwrap()
}

#[test]
fn learning_in_a_world_does_not_make_the_next_episodes_worse() {
    for name in ["paper-cup", "paper-office"] {
        let world = World::embedded(name).unwrap();
        let knowledge = Knowledge::embedded().unwrap();
        let first = episode(&world, &knowledge);
        assert!(first.success, "{name}: the first episode failed");
        let learned = knowledge.learned_ntriples().unwrap();
        assert!(
            learned.lines().count() > 10,
            "{name}: nothing learned in the first episode:\n{learned}"
        );
        let mut steps = vec![first.steps];
        for _ in 0..3 {
            let r = episode(&world, &knowledge);
            steps.push(r.steps);
            assert!(
                r.success && r.steps <= first.steps + first.steps / 10,
                "{name}: steps per episode while learning {steps:?} (success {})",
                r.success
            );
        }
        eprintln!("{name}: steps per episode while learning {steps:?}");
    }
}
