//! Free space read from the floor boundary matches the true distance.

mod common;
use common::*;
use geosem_engine::{FreeSpaceEstimator, SceneLayout};
use geosem_sim::{Sim, World};

fn facing_wall_at(d: f32) -> Sim {
    // A wall 0.1 thick whose near face is d metres ahead of the robot.
    let src = format!(
        "target: Cup\nrobot: {{ start: {{ x: 0, y: 0, yaw: 0 }} }}\nwalls:\n  - {{ id: outer, points: [[-10, -10], [20, -10], [20, 10], [-10, 10]], closed: true }}\n  - {{ id: ahead, from: [{x}, -10], to: [{x}, 10] }}\n",
        x = d + 0.05
    );
    Sim::new(&World::from_yaml_str(&src, "wall.yaml").unwrap(), 0).unwrap()
}

#[test]
fn free_space_ahead_is_within_ten_percent_of_the_wall_distance() {
    for d in [2.0f32, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0] {
        let sim = facing_wall_at(d);
        let fs = sim
            .free_space_estimator()
            .estimate(&sim.render(), &SceneLayout::default());
        assert_eq!(fs.per_area.len(), 3);
        let mid = fs.per_area[1];
        assert!((mid - d).abs() <= 0.10 * d, "wall at {d}: estimated {mid}");
        // Side areas see the same wall farther away along their bearings.
        assert!(fs.per_area[0] >= mid * 0.98 && fs.per_area[2] >= mid * 0.98);
    }
}

#[test]
fn obstacle_in_the_blind_zone_reads_zero_and_open_floor_reads_infinite() {
    // The default camera (0.8 m high, tilted 20 degrees down, 70 degree
    // hfov at 4:3) sees the floor from 0.8 / tan(20 + 27.8 deg) = 0.73 m on.
    let sim = facing_wall_at(0.5);
    let fs = sim.free_space_estimator();
    let blind = fs.blind_distance(320, 240);
    assert!(blind > 0.65 && blind < 0.8, "blind zone {blind}");
    let est = fs.estimate(&sim.render(), &SceneLayout::default());
    assert_eq!(est.per_area[1], 0.0);

    // No walls at all: the floor reaches the horizon.
    let open = World::from_yaml_str(
        "target: Cup\nrobot: { start: { x: 0, y: 0 } }\n",
        "open.yaml",
    )
    .unwrap();
    let sim = Sim::new(&open, 0).unwrap();
    let est = sim
        .free_space_estimator()
        .estimate(&sim.render(), &SceneLayout::default());
    assert!(est.per_area.iter().all(|d| d.is_infinite()));
}

#[test]
fn free_space_sees_an_object_as_an_obstacle() {
    let sim = sim_of(&["{ id: s, class: Sofa, at: [3.5, 0], size: [1, 3], height: 0.8 }"]);
    let est = sim
        .free_space_estimator()
        .estimate(&sim.render(), &SceneLayout::default());
    assert!((est.per_area[1] - 3.0).abs() < 0.3, "{:?}", est.per_area);
}
