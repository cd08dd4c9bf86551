//! Helpers shared by the integration tests: small synthetic worlds.

#![allow(dead_code)]

use geosem_sim::{Sim, World};

/// A closed 20 x 20 m room around the origin, the robot at the origin facing
/// +x, plus the given object lines (YAML flow mappings).
pub(crate) fn room_with(objects: &[&str]) -> World {
    room_with_camera(objects, "")
}

/// As [`room_with`], with a `camera:` line (empty: the default camera).
pub(crate) fn room_with_camera(objects: &[&str], camera: &str) -> World {
    let mut src = String::from(
        "target: Cup\nrobot: { start: { x: 0, y: 0, yaw: 0 } }\nwalls:\n  - { id: outer, points: [[-10, -10], [10, -10], [10, 10], [-10, 10]], closed: true }\n",
    );
    src.push_str(camera);
    src.push_str("objects:\n");
    for o in objects {
        src.push_str("  - ");
        src.push_str(o);
        src.push('\n');
    }
    if objects.is_empty() {
        src.push_str("  []\n");
    }
    World::from_yaml_str(&src, "test.yaml").unwrap()
}

pub(crate) fn sim_of(objects: &[&str]) -> Sim {
    Sim::new(&room_with(objects), 0).unwrap()
}

/// A level camera 1 m high: the projection numbers in the render tests
/// (horizon at row 120, focal 228.5 px) are worked out for it.
pub(crate) const LEVEL_CAMERA: &str = "camera: { height: 1.0, pitch: 0 }\n";

pub(crate) fn level_sim_of(objects: &[&str]) -> Sim {
    Sim::new(&room_with_camera(objects, LEVEL_CAMERA), 0).unwrap()
}

pub(crate) fn colour(class: &str) -> [u8; 3] {
    geosem_sim::Palette::default().colour(class).unwrap()
}

/// Rows in column `u` painted in `c`.
pub(crate) fn rows_with(img: &geosem_engine::RgbImage, u: u32, c: [u8; 3]) -> Vec<u32> {
    (0..img.height())
        .filter(|&v| img.get_pixel(u, v).0 == c)
        .collect()
}

/// Columns with at least one pixel painted in `c`.
pub(crate) fn columns_with(img: &geosem_engine::RgbImage, c: [u8; 3]) -> Vec<u32> {
    (0..img.width())
        .filter(|&u| !rows_with(img, u, c).is_empty())
        .collect()
}
