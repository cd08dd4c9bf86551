//! Every embedded world loads, validates, round-trips through YAML and is
//! solvable: a success pose for its target is reachable on the lattice.

use geosem_sim::{Sim, World, Zone};

#[test]
fn every_embedded_world_loads_and_validates() {
    let names = World::embedded_names();
    for required in ["paper-office", "paper-cup", "house-1", "house-2", "house-3"] {
        assert!(names.contains(&required), "{required} missing");
    }
    for name in names {
        let w = World::embedded(name).unwrap();
        assert_eq!(w.name, name);
        assert!(
            w.instances_of(&w.target).next().is_some(),
            "{name}: no {}",
            w.target
        );
        Sim::new(&w, 0).unwrap();
        for d in &w.doors {
            assert!(d.width >= 1.0, "{name}: door {} narrower than 1 m", d.id);
        }
        assert_eq!(w.robot.radius, 0.2);
    }
    assert!(World::embedded("nope").is_err());
}

#[test]
fn houses_have_four_to_seven_rooms() {
    for name in ["house-1", "house-2", "house-3"] {
        let w = World::embedded(name).unwrap();
        assert!(
            (4..=7).contains(&w.rooms.len()),
            "{name}: {} rooms",
            w.rooms.len()
        );
        for z in [
            Zone::Kitchen,
            Zone::LivingRoom,
            Zone::Bedroom,
            Zone::Bathroom,
        ] {
            assert!(w.rooms.iter().any(|r| r.zone == z), "{name} has no {z}");
        }
    }
}

#[test]
fn world_round_trips_through_yaml() {
    for name in World::embedded_names() {
        let w = World::embedded(name).unwrap();
        let yaml = w.to_yaml().unwrap();
        let back = World::from_yaml_str(&yaml, &format!("worlds/{name}.yaml")).unwrap();
        assert_eq!(back.objects, w.objects);
        assert_eq!(back.walls, w.walls);
        assert_eq!(back.doors, w.doors);
        assert_eq!(back.robot, w.robot);
        assert_eq!(back.camera, w.camera);
    }
}

#[test]
fn paper_office_starts_away_from_the_pantry_and_must_pass_a_door() {
    let w = World::embedded("paper-office").unwrap();
    assert_eq!(w.target, "Orange");
    let (x, y, _) = w.start_pose();
    assert_eq!(w.zone_at(x, y), Some(Zone::Office));
    let sim = Sim::new(&w, 0).unwrap();
    assert!(sim.visible_instances("Orange").is_empty());
    let orange = &w.objects[w.instances_of("Orange").next().unwrap()];
    assert_eq!(w.zone_at(orange.at[0], orange.at[1]), Some(Zone::Pantry));
    // Facing away: the pantry lies behind the robot's heading.
    let (_, _, yaw) = sim.pose();
    let to = (orange.at[0] - x, orange.at[1] - y);
    assert!(to.0 * yaw.cos() + to.1 * yaw.sin() < 0.0);
}

#[test]
fn paper_cup_hides_the_cup_behind_the_chair_and_shows_the_bottle() {
    let w = World::embedded("paper-cup").unwrap();
    let sim = Sim::new(&w, 0).unwrap();
    assert!(
        sim.visible_instances("Cup").is_empty(),
        "cup hidden at the start"
    );
    assert!(
        !sim.visible_instances("Bottle").is_empty(),
        "bottle visible at the start"
    );
    assert!(!sim.visible_instances("Chair").is_empty());
    assert!(!sim.visible_instances("Table").is_empty());
}

#[test]
fn every_embedded_world_has_a_reachable_success_pose() {
    for name in World::embedded_names() {
        let w = World::embedded(name).unwrap();
        let sim = Sim::new(&w, 0).unwrap();
        assert!(
            !sim.is_success_pose(&w.target),
            "{name}: solved at the start"
        );
        let d = sim.shortest_success_path(&w.target);
        assert!(
            d.is_some_and(|d| d > 1.0),
            "{name}: no reachable success pose ({d:?})"
        );
    }
}

#[test]
fn occupancy_grid_marks_walls_and_leaves_the_start_free() {
    let w = World::embedded("paper-cup").unwrap();
    let sim = Sim::new(&w, 0).unwrap();
    let g = sim.occupancy_grid(0.1);
    let (x, y, _) = w.start_pose();
    let (i, j) = g.cell_of(x, y).unwrap();
    assert!(g.is_free(i, j));
    let (wi, wj) = g.cell_of(0.0, 2.5).unwrap();
    assert!(!g.is_free(wi, wj), "outer wall is occupied");
    let dist = g.geodesic_from(x, y);
    let (ti, tj) = g.cell_of(4.5, 3.5).unwrap();
    assert!(dist[tj * g.width + ti].is_finite());
    let (hi, hj) = g.cell_of(3.0, 6.0).unwrap();
    assert!(
        dist[hj * g.width + hi].is_finite(),
        "hallway reachable through the door"
    );
}
