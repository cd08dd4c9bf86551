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
    o.rooms = Some(41);
    assert!(g.generate(&o).unwrap_err().to_string().contains("41"));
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

/// The sixteen target classes of the wide suite.
const WIDE_TARGETS: [&str; 16] = [
    "Cup",
    "Mug",
    "Bottle",
    "Apple",
    "Banana",
    "Orange",
    "Book",
    "Bowl",
    "Plate",
    "Pillow",
    "Vase",
    "Towel",
    "RemoteControl",
    "Keyboard",
    "Laptop",
    "Toaster",
];

/// Objects that count as the world's target by the ontology's class
/// hierarchy (a mug is a cup), not by the generator's own model.
fn target_instances(world: &World) -> Vec<usize> {
    let counts = geosem_engine::classes_counting_as(&world.target);
    world
        .objects
        .iter()
        .enumerate()
        .filter(|(_, o)| o.class == world.target || counts.contains(&o.class))
        .map(|(i, _)| i)
        .collect()
}

fn wide(kind: Kind, rooms: u32, seed: u64, target: Option<&str>) -> World {
    let g = Generator::embedded().expect("placement models parse");
    let world = g
        .generate(&GenerateOptions {
            kind,
            seed,
            rooms: Some(rooms),
            target: target.map(str::to_string),
        })
        .unwrap_or_else(|e| panic!("{kind} seed {seed} rooms {rooms}: {e}"));
    check_solvable(&world);
    assert_eq!(
        target_instances(&world).len(),
        1,
        "{}: exactly one {}",
        world.name,
        world.target
    );
    world
}

#[test]
fn apartments_open_door_to_door_with_no_corridor_and_one_target() {
    for (rooms, seeds) in [(3, 0..3), (6, 0..3), (9, 0..2)] {
        for seed in seeds {
            let w = wide(Kind::Apartment, rooms, seed, None);
            assert_eq!(w.rooms.len(), rooms as usize, "{}", w.name);
            assert!(
                w.rooms.iter().all(|r| r.zone != geosem_sim::Zone::Corridor),
                "{}: a corridor",
                w.name
            );
            // A spanning tree of passages at least.
            assert!(
                w.doors.len() + w.openings.len() >= rooms as usize - 1,
                "{}",
                w.name
            );
        }
    }
}

#[test]
fn corridor_floors_line_five_to_twelve_rooms_along_a_corridor_of_at_most_44_m() {
    let mut longest: f32 = 0.0;
    let mut l_shaped = 0;
    for (rooms, seeds) in [(5, 0..3), (8, 0..3), (12, 0..4)] {
        for seed in seeds {
            let w = wide(Kind::Corridor, rooms, seed, None);
            let corridor: Vec<_> = w
                .rooms
                .iter()
                .filter(|r| r.zone == geosem_sim::Zone::Corridor)
                .collect();
            assert!(!corridor.is_empty(), "{}", w.name);
            l_shaped += (corridor.len() == 2) as u32;
            assert_eq!(w.rooms.len() - corridor.len(), rooms as usize, "{}", w.name);
            let length: f32 = corridor
                .iter()
                .map(|r| {
                    let [x0, y0, x1, y1] = r.rect.expect("rectangles");
                    (x1 - x0).abs().max((y1 - y0).abs())
                })
                .sum();
            assert!(length <= 44.0 + 2.5, "{}: corridor {length} m", w.name);
            longest = longest.max(length);
        }
    }
    assert!(longest >= 25.0, "the longest corridor is only {longest} m");
    assert!(l_shaped > 0, "no L-shaped corridor in 10 floors");
}

#[test]
fn wide_targets_stand_mostly_on_shelves_and_cabinets_up_to_096_m() {
    let (mut on_shelf, mut n) = (0, 0);
    for seed in 0..24u64 {
        let kind = if seed % 2 == 0 {
            Kind::Apartment
        } else {
            Kind::Corridor
        };
        let rooms = if kind == Kind::Apartment { 5 } else { 6 };
        let w = wide(kind, rooms, seed, None);
        let t = &w.objects[target_instances(&w)[0]];
        let support =
            t.on.as_ref()
                .and_then(|s| w.objects.iter().find(|o| &o.id == s))
                .expect("the target stands on something");
        n += 1;
        if ["ShelvingUnit", "Dresser"].contains(&support.class.as_str()) {
            on_shelf += 1;
            assert!(
                (0.6..=0.96).contains(&support.height),
                "{}: {} {} m",
                w.name,
                support.class,
                support.height
            );
        }
    }
    let share = on_shelf as f64 / n as f64;
    assert!((0.5..=0.9).contains(&share), "{on_shelf} of {n} on shelves");
}

#[test]
fn every_one_of_the_sixteen_targets_can_be_generated_in_both_wide_kinds() {
    for (k, t) in WIDE_TARGETS.iter().enumerate() {
        let kind = if k % 2 == 0 {
            Kind::Apartment
        } else {
            Kind::Corridor
        };
        let w = wide(kind, 6, k as u64, Some(t));
        assert_eq!(&w.target, t);
    }
    let g = Generator::embedded().unwrap();
    for kind in [Kind::Apartment, Kind::Corridor] {
        let classes = g.target_classes_of(kind);
        for t in WIDE_TARGETS {
            assert!(classes.iter().any(|c| c == t), "{kind}: no {t}");
        }
    }
}

#[test]
fn the_wide_placement_model_is_not_the_knowledge_base() {
    let src = geosem_sim::generate::WIDE_PLACEMENT_YAML;
    assert!(src.contains("It is NOT derived from the robot's knowledge base"));
    let g = Generator::embedded().unwrap();
    let mut o = GenerateOptions::new(Kind::Corridor, 1);
    o.rooms = Some(4);
    let e = g.generate(&o).unwrap_err().to_string();
    assert!(e.contains("5..=12"), "{e}");
}
