//! Discrete actuation: lattice arithmetic, blocked moves, simulated time,
//! and the robot never overlapping a collider.

mod common;
use common::*;
use geosem_engine::{Action, Outcome};
use geosem_sim::{Sim, World};
use rand::{Rng, SeedableRng};

#[test]
fn forward_moves_one_step_and_diagonal_moves_step_times_sqrt2() {
    let mut sim = sim_of(&[]);
    assert_eq!(sim.execute(Action::Forward), Outcome::Moved);
    let (x, y, yaw) = sim.pose();
    assert!((x - 0.25).abs() < 1e-6 && y.abs() < 1e-6 && yaw.abs() < 1e-6);
    assert!((sim.sim_time() - 0.5).abs() < 1e-9, "0.25 m at 0.5 m/s");
    sim.execute(Action::RotateLeft);
    assert!((sim.sim_time() - 1.0).abs() < 1e-9, "45 deg at 90 deg/s");
    assert_eq!(sim.heading_index(), 1);
    sim.execute(Action::Forward);
    let (x2, y2, _) = sim.pose();
    let d = ((x2 - x).powi(2) + (y2 - y).powi(2)).sqrt();
    assert!((d - 0.25 * 2f32.sqrt()).abs() < 1e-5, "diagonal step {d}");
    assert!(
        (x2 - 0.5).abs() < 1e-6 && (y2 - 0.25).abs() < 1e-6,
        "stays on the lattice"
    );
    let p = sim.lattice_pose();
    assert_eq!((p.x, p.y, p.heading), (2, 1, 1));
    sim.execute(Action::Backward);
    sim.execute(Action::RotateRight);
    sim.execute(Action::RotateRight);
    assert_eq!(sim.heading_index(), 7);
    let (x3, y3, _) = sim.pose();
    assert!((x3 - 0.25).abs() < 1e-6 && y3.abs() < 1e-6);
    // Eight left turns come back to the start heading.
    for _ in 0..8 {
        sim.execute(Action::RotateLeft);
    }
    assert_eq!(sim.heading_index(), 7);
}

#[test]
fn lattice_follows_the_start_yaw() {
    let w = World::from_yaml_str(
        "target: Cup\nrobot: { start: { x: 1, y: 2, yaw: 90 } }\n",
        "yaw.yaml",
    )
    .unwrap();
    let mut sim = Sim::new(&w, 0).unwrap();
    sim.execute(Action::Forward);
    let (x, y, yaw) = sim.pose();
    assert!((x - 1.0).abs() < 1e-6 && (y - 2.25).abs() < 1e-6);
    assert!((yaw - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    assert_eq!(sim.lattice_to_world(sim.lattice_pose()), sim.pose());
}

#[test]
fn blocked_move_leaves_pose_and_time_unchanged() {
    // Box face 0.6 m ahead: two steps fit (0.5 + 0.2 radius would touch), the third is blocked.
    let mut sim = sim_of(&["{ id: b, class: Sofa, at: [1.1, 0], size: [1, 2], height: 0.8 }"]);
    assert_eq!(sim.execute(Action::Forward), Outcome::Moved);
    let pose = sim.pose();
    let t = sim.sim_time();
    let len = sim.path_length();
    assert_eq!(sim.execute(Action::Forward), Outcome::Blocked);
    assert_eq!(sim.pose(), pose);
    assert_eq!(sim.sim_time(), t);
    assert_eq!(sim.path_length(), len);
    assert_eq!(sim.trajectory().len(), 2);
    // Rotations and backward moves are still possible.
    assert_eq!(sim.execute(Action::Backward), Outcome::Moved);
}

#[test]
fn diagonal_move_is_blocked_by_a_box_corner_on_the_way() {
    // A box whose corner sits on the diagonal path.
    let mut sim =
        sim_of(&["{ id: b, class: Sofa, at: [0.5, 0.5], size: [0.3, 0.3], height: 0.8 }"]);
    sim.execute(Action::RotateLeft);
    let before = sim.pose();
    assert_eq!(sim.execute(Action::Forward), Outcome::Blocked);
    assert_eq!(sim.pose(), before);
}

#[test]
fn robot_is_never_inside_a_wall_in_any_embedded_world() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    for name in World::embedded_names() {
        let world = World::embedded(name).unwrap();
        let mut sim = Sim::new(&world, 1).unwrap();
        let r = world.robot.radius;
        let mut blocked = 0;
        for step in 0..400 {
            // Bias to forward so the robot actually reaches walls.
            let action = match rng.random_range(0..10) {
                0..=5 => Action::Forward,
                6 => Action::Backward,
                7 | 8 => Action::RotateLeft,
                _ => Action::RotateRight,
            };
            let before = sim.pose();
            let out = sim.execute(action);
            if out == Outcome::Blocked {
                blocked += 1;
                assert_eq!(
                    sim.pose(),
                    before,
                    "{name} step {step}: blocked move changed the pose"
                );
            }
            let c = sim.clearance();
            assert!(
                c >= r,
                "{name} step {step}: clearance {c} < radius {r} at {:?}",
                sim.pose()
            );
        }
        assert!(blocked > 0, "{name}: random walk never hit anything");
    }
}
