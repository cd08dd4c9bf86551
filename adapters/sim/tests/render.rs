//! The ego-view renderer draws known scenes with the expected colours in the
//! expected places.

mod common;
use common::*;

#[test]
fn box_straight_ahead_fills_the_middle_columns() {
    // A 1 m wide box whose near face is 2.5 m ahead spans 228.5 * 0.5 / 2.5 = 45.7 px each side.
    let sim = level_sim_of(&["{ id: a, class: Apple, at: [3, 0], size: [1, 1], height: 1.0 }"]);
    let img = sim.render();
    assert_eq!((img.width(), img.height()), (320, 240));
    let cols = columns_with(&img, colour("Apple"));
    let (first, last) = (*cols.first().unwrap(), *cols.last().unwrap());
    assert!((112..=116).contains(&first), "first column {first}");
    assert!((203..=207).contains(&last), "last column {last}");
    assert_eq!(cols.len() as u32, last - first + 1, "contiguous");
    // Base on the floor at 2.5 m: row 120 + 228.5 / 2.5 = 211.4; top at camera height: the horizon.
    let rows = rows_with(&img, 160, colour("Apple"));
    assert_eq!(*rows.first().unwrap(), 120);
    assert!((210..=212).contains(rows.last().unwrap()), "{rows:?}");
    // Floor below, wall above.
    let p = geosem_sim::Palette::default();
    assert_eq!(img.get_pixel(160, 239).0, p.floor);
    assert_eq!(img.get_pixel(10, 239).0, p.floor);
}

#[test]
fn tall_chair_hides_a_short_cup_behind_it() {
    let sim = level_sim_of(&[
        "{ id: chair, class: Chair, at: [2, 0], size: [0.6, 0.6], height: 1.0 }",
        "{ id: cup, class: Cup, at: [3, 0], size: [0.1, 0.1], height: 0.3 }",
    ]);
    let img = sim.render();
    assert!(columns_with(&img, colour("Cup")).is_empty());
    assert!(!columns_with(&img, colour("Chair")).is_empty());
    assert!(sim.visible_instances("Cup").is_empty());
}

#[test]
fn tall_lamp_behind_a_short_chair_shows_above_it() {
    let sim = level_sim_of(&[
        "{ id: chair, class: Chair, at: [2, 0], size: [0.6, 0.6], height: 0.9 }",
        "{ id: lamp, class: FloorLamp, at: [3, 0], size: [0.3, 0.3], height: 1.7 }",
    ]);
    let img = sim.render();
    let lamp = rows_with(&img, 160, colour("FloorLamp"));
    let chair = rows_with(&img, 160, colour("Chair"));
    assert!(!lamp.is_empty() && !chair.is_empty());
    assert!(
        lamp.iter().max() < chair.iter().min(),
        "lamp above the chair in the image"
    );
    // The lamp's lower part is hidden: it ends where the chair begins.
    assert_eq!(lamp.iter().max().unwrap() + 1, *chair.iter().min().unwrap());
}

#[test]
fn cup_on_a_table_is_drawn_over_the_table_top() {
    let sim = level_sim_of(&[
        "{ id: table, class: Table, at: [2.5, 0], size: [1.2, 0.8], height: 0.75 }",
        "{ id: cup, class: Cup, at: [2.5, 0], size: [0.1, 0.1], height: 0.12, on: table }",
    ]);
    let img = sim.render();
    let cup = rows_with(&img, 160, colour("Cup"));
    let table = rows_with(&img, 160, colour("Table"));
    assert!(!cup.is_empty(), "cup visible");
    // The table top continues right under the cup's base...
    assert_eq!(cup.iter().max().unwrap() + 1, *table.iter().min().unwrap());
    // ...and beside the cup it reaches higher: the cup hides the far part of the top.
    let beside = rows_with(&img, 150, colour("Table"));
    assert!(
        beside.iter().min() < cup.iter().max(),
        "{beside:?} vs {cup:?}"
    );
    // The cup is a floor obstacle only through its table.
    assert!(!sim.is_free(2.5, 0.0));
}

#[test]
fn door_frame_shows_posts_and_lintel_and_the_room_beyond() {
    let src = "target: Cup\nrobot: { start: { x: 0, y: 0, yaw: 0 } }\nwalls:\n  - { id: outer, points: [[-10, -10], [10, -10], [10, 10], [-10, 10]], closed: true }\n  - { id: w, from: [4, -10], to: [4, 10] }\ndoors:\n  - { id: d, at: [4, 0], width: 1.0 }\ncamera: { height: 1.0, pitch: 0 }\nobjects:\n  - { id: far, class: Sofa, at: [8, 0], size: [1, 2], height: 0.8 }\n";
    let world = geosem_sim::World::from_yaml_str(src, "door.yaml").unwrap();
    let sim = geosem_sim::Sim::new(&world, 0).unwrap();
    let img = sim.render();
    let door = colour("Door");
    // Lintel above the gap at 2.0..2.15 m, 4 m away: rows 120 - 228.5 * (1.0..1.15) / 4 = 54..62.
    let lintel = rows_with(&img, 160, door);
    assert!(
        !lintel.is_empty() && lintel.iter().all(|&v| (50..66).contains(&v)),
        "{lintel:?}"
    );
    // Posts left and right of the gap reach the floor.
    let cols = columns_with(&img, door);
    assert!(cols.iter().any(|&u| u < 135) && cols.iter().any(|&u| u > 185));
    // The sofa in the next room shows through the gap.
    assert!(!rows_with(&img, 160, colour("Sofa")).is_empty());
    // The detector reports the frame as one door.
    use geosem_engine::Detector;
    let found = sim.detector(Default::default()).detect(&img).unwrap();
    let doors: Vec<_> = found.iter().filter(|d| d.class == "Door").collect();
    assert_eq!(doors.len(), 1, "{found:?}");
    assert!(doors[0].bbox.x0 < 135.0 && doors[0].bbox.x1 > 185.0);
}

#[test]
fn rendering_is_deterministic_and_owner_buffer_matches_colours() {
    let sim =
        level_sim_of(&["{ id: a, class: Apple, at: [3, 0.5], size: [0.5, 0.5], height: 0.5 }"]);
    let f1 = sim.render_frame();
    let f2 = sim.render_frame();
    assert_eq!(f1.image, f2.image);
    let apple = colour("Apple");
    for (k, p) in f1.image.pixels().enumerate() {
        let owner = f1.owners[k];
        let is_apple = owner > 0
            && matches!(
                sim.scene().pieces[owner as usize - 1].kind,
                geosem_sim::PieceKind::Object(0)
            );
        assert_eq!(p.0 == apple, is_apple);
    }
}
