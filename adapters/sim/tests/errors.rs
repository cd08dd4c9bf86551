//! World errors name the file, line and field, and never panic.

use geosem_sim::{Problem, World, WorldError};

const BASE: &str = "target: Cup\nrobot:\n  start: { x: 1, y: 1, yaw: 0 }\nwalls:\n  - { id: w1, from: [0, 0], to: [5, 0] }\n  - { id: w2, from: [0, 3], to: [5, 3] }\n";

fn err(src: &str) -> WorldError {
    World::from_yaml_str(src, "worlds/x.yaml").unwrap_err()
}

#[test]
fn unknown_field_is_a_parse_error_with_file_and_line() {
    let e = err(&format!("{BASE}objects:\n  - {{ id: a, class: Cup, at: [2, 2], size: [1, 1], height: 1, colour: red }}\n"));
    let msg = e.to_string();
    assert!(matches!(e, WorldError::Parse { line: 8, .. }), "{e:?}");
    assert!(msg.starts_with("worlds/x.yaml:8:"), "{msg}");
    assert!(msg.contains("colour"), "{msg}");
    assert!(!msg.contains("at line"), "location given once: {msg}");
    let e = err("target: Cup\nrobto: {}\n");
    assert!(e.to_string().starts_with("worlds/x.yaml:2:"), "{e}");
}

#[test]
fn object_in_a_wall_names_the_object_line_and_wall() {
    let e = err(&format!(
        "{BASE}objects:\n  - {{ id: t, class: Table, at: [2, 1.5], size: [1, 1], height: 1 }}\n  - {{ id: chair-1, class: Chair, at: [3, 2.9], size: [0.5, 0.5], height: 1 }}\n"
    ));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::ObjectInWall { .. },
                line: 9,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "worlds/x.yaml:9: objects[1] (chair-1): inside wall w2"
    );
}

#[test]
fn door_off_any_wall_is_an_error() {
    let e = err(&format!(
        "{BASE}doors:\n  - {{ id: d1, at: [2, 1.5], width: 1.0 }}\n"
    ));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::GapOffWall,
                line: 8,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("worlds/x.yaml:8: doors[0] (d1).at: "),
        "{e}"
    );
    // On the wall line but hanging over its end.
    let e = err(&format!(
        "{BASE}openings:\n  - {{ id: o1, at: [4.9, 0], width: 1.0 }}\n"
    ));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::GapOffWall,
                ..
            }
        ),
        "{e:?}"
    );
    // A door on the wall is fine.
    World::from_yaml_str(
        &format!("{BASE}doors:\n  - {{ id: d1, at: [2, 0], width: 1.0 }}\n"),
        "ok.yaml",
    )
    .unwrap();
}

#[test]
fn robot_starting_in_collision_is_an_error() {
    let e = err(&format!(
        "{BASE}objects:\n  - {{ id: s, class: Sofa, at: [1.3, 1], size: [0.5, 0.5], height: 1 }}\n"
    ));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::RobotInCollision(_),
                line: 3,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("object s"), "{e}");
    let near_wall = BASE.replace("{ x: 1, y: 1, yaw: 0 }", "{ x: 1, y: 0.2, yaw: 0 }");
    assert!(matches!(
        err(&near_wall),
        WorldError::Invalid {
            problem: Problem::RobotInCollision(_),
            ..
        }
    ));
}

#[test]
fn missing_support_and_bad_numbers_are_errors() {
    let e = err(&format!("{BASE}objects:\n  - {{ id: c, class: Cup, at: [2, 2], size: [0.1, 0.1], height: 0.1, on: table-9 }}\n"));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::MissingSupport(_),
                line: 8,
                ..
            }
        ),
        "{e:?}"
    );
    let e = err(&format!("{BASE}objects:\n  - {{ id: c, class: Cup, at: [.nan, 2], size: [0.1, 0.1], height: 0.1 }}\n"));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::NotFinite(_),
                ..
            }
        ),
        "{e:?}"
    );
    let e = err(&format!(
        "{BASE}objects:\n  - {{ id: c, class: Cup, at: [2, 2], size: [-0.1, 0.1], height: 0.1 }}\n"
    ));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::NotPositive(_),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("objects[0] (c).size"), "{e}");
    let e = err(&BASE.replace("yaw: 0 }", "yaw: 0 }\n  rotation_step: 30"));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::OutOfRange { .. },
                ..
            }
        ),
        "{e:?}"
    );
    let e = err(&format!("{BASE}objects:\n  - {{ id: a, class: Cup, at: [2, 2], size: [0.1, 0.1], height: 0.1, on: b }}\n  - {{ id: b, class: Cup, at: [2, 2], size: [0.1, 0.1], height: 0.1, on: a }}\n"));
    assert!(
        matches!(
            &e,
            WorldError::Invalid {
                problem: Problem::SupportCycle,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn garbage_input_never_panics() {
    let inputs = [
        "",
        "---",
        "[1, 2, 3]",
        "target: [",
        "target: Cup\nrobot: 7\n",
        "target: Cup\nrobot: { start: { x: 1e999, y: 0 } }\n",
        "target: Cup\nrobot: { start: { x: 0, y: 0 } }\ncamera: { image: [0, 0] }\n",
        "target: Cup\nrobot: { start: { x: 0, y: 0 } }\nwalls: [{ id: w, points: [[0, 0]] }]\n",
        "target: Cup\nrobot: { start: { x: 0, y: 0 } }\nwalls: [{ id: w, from: [0, 0], to: [0, 0] }]\n",
        "target: Cup\nrobot: { start: { x: 0, y: 0 } }\nrooms: [{ id: r, zone: Attic, rect: [0, 0, 1, 1] }]\n",
        "target: Cup\nrobot: { start: { x: 0, y: 0 } }\nobjects: [{ id: a, class: Cup, at: [0, 0], size: [1e30, 1e30], height: 1 }]\n",
        "\u{0}\u{1}\u{2}",
        "a: &x [*x]",
    ];
    for src in inputs {
        let r = World::from_yaml_str(src, "g.yaml");
        if let Err(e) = &r {
            assert!(e.to_string().starts_with("g.yaml"), "{e}");
        }
    }
    let mut seed = 1u64;
    let base = std::str::from_utf8(include_bytes!("../worlds/paper-cup.yaml")).unwrap();
    for _ in 0..200 {
        // Cut the file at pseudo-random points: truncated and spliced YAML.
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let a = (seed >> 33) as usize % base.len();
        let b = (seed >> 13) as usize % base.len();
        let (a, b) = (a.min(b), a.max(b));
        if base.is_char_boundary(a) && base.is_char_boundary(b) {
            let s = format!("{}{}", &base[..a], &base[b..]);
            let _ = World::from_yaml_str(&s, "cut.yaml");
        }
    }
}

#[test]
fn missing_world_file_is_an_io_error() {
    let e = World::load("/nonexistent/w.yaml").unwrap_err();
    assert!(matches!(e, WorldError::Io { .. }));
    assert!(e.to_string().starts_with("/nonexistent/w.yaml"));
}
