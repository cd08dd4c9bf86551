//! Worlds in which the task is impossible are refused when loaded, each with
//! file:line:field: a robot starting outside every room, an object outside
//! every room, a degenerate room polygon, and a target the camera can never
//! see from within the success distance. The embedded worlds still load.

use geosem_sim::{Problem, World, WorldError};

/// One room, 5 x 3 m, walled; a cup on a table (line 9 is the first object).
fn world(start: &str, rooms: &str, objects: &str) -> String {
    format!(
        "target: Cup\nrobot:\n  start: {start}\nrooms:\n{rooms}walls:\n  - {{ id: outer, points: [[0, 0], [5, 0], [5, 3], [0, 3]], closed: true }}\nobjects:\n{objects}"
    )
}

const ROOM: &str = "  - { id: lab, zone: Office, rect: [0, 0, 5, 3] }\n";
const START: &str = "{ x: 1, y: 1.5, yaw: 0 }";
const TABLE_AND_CUP: &str = "  - { id: table-1, class: Table, at: [3.5, 1.5], size: [1.2, 0.8], height: 0.75 }\n  - { id: cup-1, class: Cup, at: [3.5, 1.5], size: [0.08, 0.08], height: 0.12, on: table-1 }\n";

fn err(src: &str) -> WorldError {
    World::from_yaml_str(src, "worlds/x.yaml").unwrap_err()
}

#[test]
fn the_base_world_of_these_tests_loads() {
    World::from_yaml_str(&world(START, ROOM, TABLE_AND_CUP), "worlds/x.yaml").unwrap();
}

#[test]
fn a_robot_starting_outside_every_room_is_refused_with_the_start_line() {
    // Outside the walls too: nothing would make this start valid.
    let e = err(&world("{ x: 7, y: 1.5, yaw: 0 }", ROOM, TABLE_AND_CUP));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                line: 3,
                problem: Problem::OutsideEveryRoom { .. },
                ..
            }
        ),
        "{e:?}"
    );
    let m = e.to_string();
    assert!(
        m.starts_with("worlds/x.yaml:3: robot.start:") && m.contains("(7, 1.5) is in no room"),
        "{m}"
    );
}

#[test]
fn an_object_outside_every_room_is_refused_with_its_line_and_field() {
    let objects = format!(
        "{TABLE_AND_CUP}  - {{ id: lost-chair, class: Chair, at: [9, 9], size: [0.5, 0.5], height: 1 }}\n"
    );
    let e = err(&world(START, ROOM, &objects));
    let m = e.to_string();
    assert!(
        m.starts_with("worlds/x.yaml:11: objects[2] (lost-chair).at:") && m.contains("in no room"),
        "{m}"
    );
}

#[test]
fn degenerate_room_polygons_are_refused() {
    for (polygon, says) in [
        ("[[0, 0], [2, 0], [4, 0]]", "encloses no area"),
        (
            "[[0, 0], [5, 3], [5, 0], [0, 2]]",
            "touches or crosses itself",
        ),
        (
            "[[0, 0], [5, 0], [5, 0], [5, 3], [0, 3]]",
            "touches or crosses itself",
        ),
        ("[[0, 0], [5, 0]]", "at least 3 points"),
    ] {
        let rooms = format!("{ROOM}  - {{ id: odd, zone: Storage, polygon: {polygon} }}\n");
        let e = err(&world(START, &rooms, TABLE_AND_CUP));
        let m = e.to_string();
        assert!(
            m.starts_with("worlds/x.yaml:6: rooms[1] (odd).polygon:") && m.contains(says),
            "{polygon}: {m}"
        );
    }
}

#[test]
fn a_target_too_high_for_the_camera_is_refused_naming_the_object() {
    // A cup at 2.2 m: the default camera (0.8 m, pitched down 20 degrees)
    // sees at most about 1 m up within the 1.5 m success distance.
    let objects = "  - { id: cup-1, class: Cup, at: [3.5, 1.5], size: [0.08, 0.08], height: 0.12, elevation: 2.2 }\n";
    let e = err(&world(START, ROOM, objects));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                line: 9,
                problem: Problem::NeverVisible { .. },
                ..
            }
        ),
        "{e:?}"
    );
    let m = e.to_string();
    assert!(
        m.starts_with("worlds/x.yaml:9: objects[0] (cup-1):")
            && m.contains("the target Cup can never be seen")
            && m.contains("above the highest"),
        "{m}"
    );
    // The same cup at table height is fine.
    let low = objects.replace("elevation: 2.2", "elevation: 0.75");
    World::from_yaml_str(&world(START, ROOM, &low), "worlds/x.yaml").unwrap();
}

#[test]
fn a_target_too_far_back_on_a_high_shelf_is_refused() {
    // A deep shelf 0.9 m high, higher than the camera (0.8 m): a small cup
    // in its middle hides behind the shelf's front edge from every
    // distance within the success distance.
    let objects = "  - { id: shelf-1, class: ShelvingUnit, at: [3.5, 1.5], size: [2.4, 2.0], height: 0.9 }\n  - { id: cup-1, class: Cup, at: [3.5, 1.5], size: [0.08, 0.08], height: 0.1, on: shelf-1 }\n";
    let e = err(&world(START, ROOM, objects));
    let m = e.to_string();
    assert!(
        m.starts_with("worlds/x.yaml:10: objects[1] (cup-1):") && m.contains("can never be seen"),
        "{m}"
    );
    // At the shelf's front edge the same cup shows.
    let front = objects.replace(
        "at: [3.5, 1.5], size: [0.08, 0.08]",
        "at: [2.33, 1.5], size: [0.08, 0.08]",
    );
    World::from_yaml_str(&world(START, ROOM, &front), "worlds/x.yaml").unwrap();
}

#[test]
fn a_target_seen_by_one_instance_is_enough() {
    let objects = format!(
        "{TABLE_AND_CUP}  - {{ id: cup-2, class: Cup, at: [1, 0.2], size: [0.08, 0.08], height: 0.12, elevation: 2.2 }}\n"
    );
    World::from_yaml_str(&world(START, ROOM, &objects), "worlds/x.yaml").unwrap();
}

#[test]
fn every_embedded_world_passes_the_task_checks() {
    for name in World::embedded_names() {
        let w = World::embedded(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        w.validate_task().unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}
