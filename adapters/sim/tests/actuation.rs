//! Actuation noise: open loop drifts off the commanded pose, closed loop
//! (steps ended on odometry) stays on it and pays in time, a stall is
//! blocked when closed and unnoticed when open, and a noise-free spec moves
//! exactly as no spec.

mod common;
use common::*;
use geosem_engine::{Action, Outcome};
use geosem_sim::{Actuation, Sim, World};

fn sim_with(actuation: Actuation, seed: u64) -> Sim {
    let mut w = room_with(&[]);
    w.actuation = Some(actuation);
    Sim::new(&w, seed).unwrap()
}

const DRIVE: [Action; 8] = [
    Action::Forward,
    Action::Forward,
    Action::RotateLeft,
    Action::Forward,
    Action::RotateRight,
    Action::Forward,
    Action::Forward,
    Action::Forward,
];

#[test]
fn no_actuation_noise_moves_exactly_as_no_actuation_spec() {
    let mut plain = sim_of(&[]);
    let mut spec = sim_with(
        Actuation {
            open_loop: true,
            ..Actuation::default()
        },
        7,
    );
    for a in DRIVE {
        assert_eq!(plain.execute(a), spec.execute(a));
        assert_eq!(plain.pose(), spec.pose());
        assert_eq!(plain.sim_time(), spec.sim_time());
    }
    assert!(spec.actuation().is_none());
}

#[test]
fn open_loop_slip_leaves_the_robot_short_of_its_commanded_pose() {
    let slip = Actuation {
        slip: 0.2,
        angle: 3.0,
        open_loop: true,
        ..Actuation::default()
    };
    let mut sim = sim_with(slip, 1);
    for a in DRIVE {
        assert_eq!(sim.execute(a), Outcome::Moved);
    }
    let (x, y, yaw) = sim.pose();
    let (cx, cy, cyaw) = sim.lattice_to_world(sim.lattice_pose());
    let off = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt();
    assert!(off > 0.05, "open loop drifts: {off} m");
    assert!(sim.path_length() < 6.0 * 0.25, "{}", sim.path_length());
    assert_ne!(yaw, cyaw);
    // Same seed, same actions: same drift (replays and pictures agree).
    let mut again = sim_with(slip, 1);
    for a in DRIVE {
        again.execute(a);
    }
    assert_eq!(again.pose(), sim.pose());
}

#[test]
fn closed_loop_slip_costs_time_not_position() {
    let mut exact = sim_of(&[]);
    let mut sim = sim_with(
        Actuation {
            slip: 0.2,
            ..Actuation::default()
        },
        1,
    );
    for a in DRIVE {
        assert_eq!(sim.execute(a), exact.execute(a));
    }
    let (x, y, _) = sim.pose();
    let (ex, ey, _) = exact.pose();
    assert!((x - ex).abs() < 1e-5 && (y - ey).abs() < 1e-5);
    assert_eq!(
        sim.odometry_pose(),
        sim.lattice_to_world(sim.lattice_pose())
    );
    assert!(
        sim.sim_time() > exact.sim_time() * 1.05,
        "{} vs {}",
        sim.sim_time(),
        exact.sim_time()
    );
}

#[test]
fn a_stalled_step_is_blocked_closed_loop_and_unnoticed_open_loop() {
    let stall = Actuation {
        stall: 1.0,
        ..Actuation::default()
    };
    let mut closed = sim_with(stall, 0);
    assert_eq!(closed.execute(Action::Forward), Outcome::Blocked);
    assert_eq!(closed.execute(Action::RotateLeft), Outcome::Blocked);
    assert_eq!(closed.lattice_pose().x, 0);
    assert_eq!(closed.lattice_pose().heading, 0);
    let mut open = sim_with(
        Actuation {
            open_loop: true,
            ..stall
        },
        0,
    );
    assert_eq!(open.execute(Action::Forward), Outcome::Moved);
    assert_eq!(open.lattice_pose().x, 1, "the commanded pose moved");
    assert_eq!(open.pose().0, 0.0, "the robot did not");
}

#[test]
fn next_step_stalls_foretells_each_stalled_step_without_drawing_it() {
    let noisy = Actuation {
        stall: 0.3,
        slip: 0.1,
        odometry: 0.05,
        ..Actuation::default()
    };
    let mut sim = sim_with(noisy, 3);
    let mut reference = sim_with(noisy, 3);
    let mut stalls = 0;
    for a in DRIVE.iter().cycle().take(40) {
        let foretold = sim.next_step_stalls();
        assert_eq!(
            foretold,
            sim.next_step_stalls(),
            "asking twice draws nothing"
        );
        let before = sim.lattice_pose();
        let o = sim.execute(*a);
        // Asking changed nothing: the same seed without asking moves alike.
        assert_eq!(o, reference.execute(*a));
        assert_eq!(sim.pose(), reference.pose());
        if foretold {
            stalls += 1;
            assert_eq!(o, Outcome::Blocked, "{a}");
            assert_eq!(sim.lattice_pose(), before, "{a}");
        }
    }
    assert!(stalls > 0, "no stall in 40 steps at 30 %");
    assert!(!sim_of(&[]).next_step_stalls());
}

#[test]
fn an_actuation_out_of_range_in_a_world_file_is_named_with_its_line() {
    let e = World::from_yaml_str(
        "target: Cup\nrobot: { start: { x: 0, y: 0, yaw: 0 } }\nactuation: { slip: 0.9 }\n",
        "slip.yaml",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("actuation.slip"), "{e}");
    assert!(e.contains("slip.yaml:3"), "{e}");
    let w = World::from_yaml_str(
        "target: Cup\nrobot: { start: { x: 0, y: 0, yaw: 0 } }\nactuation: { slip: 0.05, open_loop: true }\n",
        "ok.yaml",
    )
    .unwrap();
    assert_eq!(
        w.actuation,
        Some(Actuation {
            slip: 0.05,
            open_loop: true,
            ..Actuation::default()
        })
    );
}
