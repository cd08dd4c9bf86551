//! The world generator: every world validates, is solvable from its start,
//! and the same seed gives the same world.

use geosem_sim::generate::{GenerateOptions, Generator, Kind, DOOR_WIDTH, GRID};
use geosem_sim::{Sim, World};

fn check_solvable(world: &World) {
    world.validate().expect("generated world validates");
    let sim = Sim::new(world, 0).expect("simulator builds");
    assert!(
        sim.shortest_success_path(&world.target).is_some(),
        "{}: no success pose reachable",
        world.name
    );
    for d in &world.doors {
        assert!(
            d.width >= DOOR_WIDTH,
            "{}: door {} too narrow",
            world.name,
            d.id
        );
        for c in d.at {
            assert!(
                ((c / GRID).round() * GRID - c).abs() < 1e-4,
                "{}: door {} off the grid",
                world.name,
                d.id
            );
        }
    }
    let s = world.robot.start;
    assert!(
        ((s.x / GRID).round() * GRID - s.x).abs() < 1e-4
            && ((s.y / GRID).round() * GRID - s.y).abs() < 1e-4
    );
}

fn many(kind: Kind, rooms: u32, seeds: std::ops::Range<u64>) {
    let g = Generator::embedded().expect("placement model parses");
    for seed in seeds {
        let world = g
            .generate(&GenerateOptions {
                kind,
                seed,
                rooms: Some(rooms),
                target: None,
            })
            .unwrap_or_else(|e| panic!("{kind} seed {seed} rooms {rooms}: {e}"));
        assert_eq!(world.rooms.len(), rooms as usize, "{kind} seed {seed}");
        assert!(
            world.doors.len() >= rooms as usize - 1,
            "{kind} seed {seed}: every room needs a door"
        );
        check_solvable(&world);
    }
}

#[test]
fn small_houses_validate_and_are_solvable() {
    many(Kind::House, 3, 0..6);
}

#[test]
fn large_houses_validate_and_are_solvable() {
    many(Kind::House, 10, 0..3);
}

#[test]
fn small_offices_validate_and_are_solvable() {
    many(Kind::Office, 3, 0..6);
}

#[test]
fn large_offices_validate_and_are_solvable() {
    many(Kind::Office, 10, 0..3);
}

#[test]
fn same_seed_gives_the_same_world_and_other_seeds_differ() {
    let g = Generator::embedded().unwrap();
    let o = GenerateOptions::new(Kind::House, 42);
    let a = g.generate(&o).unwrap();
    let b = g.generate(&o).unwrap();
    assert_eq!(a.to_yaml().unwrap(), b.to_yaml().unwrap());
    let c = g.generate(&GenerateOptions::new(Kind::House, 43)).unwrap();
    assert_ne!(a.to_yaml().unwrap(), c.to_yaml().unwrap());
}

#[test]
fn a_generated_world_file_reads_back_as_the_same_world() {
    let w = geosem_sim::generate::generate(&GenerateOptions {
        kind: Kind::Office,
        seed: 5,
        rooms: Some(4),
        target: Some("Book".into()),
    })
    .unwrap();
    assert_eq!(w.target, "Book");
    let back = World::from_yaml_str(&w.to_yaml().unwrap(), "office-5.yaml").unwrap();
    assert_eq!(back.objects, w.objects);
    assert_eq!(back.doors, w.doors);
    assert_eq!(back.robot, w.robot);
}

#[test]
fn unknown_targets_and_room_counts_are_errors() {
    let g = Generator::embedded().unwrap();
    let mut o = GenerateOptions::new(Kind::House, 1);
    o.target = Some("Unicorn".into());
    assert!(g.generate(&o).unwrap_err().to_string().contains("Unicorn"));
    o.target = None;
    o.rooms = Some(11);
    assert!(g.generate(&o).unwrap_err().to_string().contains("11"));
}

#[test]
fn the_placement_model_is_not_the_knowledge_base() {
    let src = geosem_sim::generate::PLACEMENT_YAML;
    assert!(src.contains("deliberately NOT derived from the\n# robot's knowledge base"));
    // A model with a class the palette cannot draw is refused, naming it.
    let bad = src.replacen("class: Sofa", "class: Hovercraft", 1);
    let e = Generator::from_yaml_str(&bad, "p.yaml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("p.yaml") && e.contains("Hovercraft"), "{e}");
}
