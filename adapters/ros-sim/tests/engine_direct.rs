//! The brain the node uses (engine + colour-key detector + floor free space,
//! configured from `sim_world`), driven by the simulator directly, without
//! DDS: it decides on every frame without errors and keeps a map.

use geosem_engine::{Action, Outcome, StopReason};
use geosem_ros::brain::Brain;
use geosem_ros::NodeParams;
use geosem_ros_sim::brain::factory;

#[test]
fn engine_brain_drives_the_simulator_without_ros() {
    let world = geosem_sim::World::embedded("paper-cup").unwrap();
    let mut sim = geosem_sim::Sim::new(&world, 0).unwrap();
    let p = NodeParams {
        sim_world: "paper-cup".into(),
        ..NodeParams::default()
    };
    let mut brains = factory(&p).unwrap();
    let mut brain: Box<dyn Brain> = brains("Cup").unwrap();
    let mut outcome = Outcome::Start;
    let mut steps = 0;
    let found = loop {
        let d = brain
            .on_frame(&sim.render(), steps as f64, outcome)
            .unwrap();
        match d.action {
            Action::Stop(r) => break r == StopReason::Found,
            a => outcome = sim.execute(a),
        }
        steps += 1;
        if steps >= 40 {
            break false;
        }
    };
    // Whether a "found" is right is the engine's and the closed-loop test's
    // business; here: decisions on every frame, no errors, a map.
    eprintln!(
        "stopped found={found} after {steps} steps; success pose: {}",
        sim.is_success_pose("Cup")
    );
    assert!(brain.map().is_some_and(|m| !m.cells.is_empty()));
}
