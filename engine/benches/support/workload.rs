//! The workload of the decision bench and the `decision_latency` example
//! (both include this file): 50 detections of 10 classes across the view and
//! an engine whose GeoSem map is a square grid of travelled links (45 x 45,
//! 2,025 cells, unless a side is given). `NO_LEARN=1` turns online learning
//! off.

use geosem_engine::{BBox, Detection, Engine, FreeSpace, Observation};

const CLASSES: [&str; 10] = [
    "Bottle",
    "DiningTable",
    "Chair",
    "Sofa",
    "Laptop",
    "Book",
    "Bowl",
    "HousePlant",
    "Door",
    "Fridge",
];

/// Side of the default map's grid of cells.
pub(crate) const SIDE: i32 = 45;

/// One frame: 50 detections, free space in the three default areas.
pub(crate) fn observation() -> Observation {
    let detections = (0..50)
        .map(|i| {
            let x = (i * 6) as f32;
            Detection {
                class: CLASSES[i % CLASSES.len()].to_string(),
                confidence: 0.4 + (i % 5) as f32 * 0.1,
                bbox: BBox::new(x, 60.0, x + 20.0, 120.0 + (i % 7) as f32 * 10.0),
            }
        })
        .collect();
    Observation {
        time: 1.0,
        image_size: (320, 240),
        detections,
        free_space: FreeSpace {
            per_area: vec![2.0, 3.0, 1.5],
        },
    }
}

/// The embedded defaults looking for a cup, on the 2,025-cell map.
#[allow(dead_code)]
pub(crate) fn engine_with_map() -> Engine {
    engine_with_side(SIDE)
}

/// The embedded defaults looking for a cup, on a `side` x `side` map.
pub(crate) fn engine_with_side(side: i32) -> Engine {
    let mut engine = Engine::with_defaults("Cup").expect("embedded defaults load");
    if std::env::var_os("NO_LEARN").is_some() {
        engine.set_learn_online(false);
    }
    let map = engine.map_mut();
    for y in 0..side {
        for x in 0..side {
            if x + 1 < side {
                map.add_edge((x, y), (x + 1, y));
            }
            if y + 1 < side {
                map.add_edge((x, y), (x, y + 1));
            }
        }
    }
    engine
}
