//! One decision of the engine with 50 detections and a 2,000-cell GeoSem
//! map: facts in, a fresh ascent program run to fixpoint, the action out.

use criterion::{criterion_group, criterion_main, Criterion};
use geosem_engine::{BBox, Detection, Engine, FreeSpace, Observation, Outcome};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The map may grow this much before the bench starts over: every decision
/// here moves the robot, and a map that grew to criterion's 100,000 decisions
/// would measure something else than a 2,000-cell map.
const CELLS: usize = 2000;
const GROWTH: usize = 100;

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

fn observation() -> Observation {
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

fn engine_with_map(cells: i32) -> Engine {
    let mut engine = Engine::with_defaults("Cup").expect("embedded defaults load");
    if std::env::var_os("GEOSEM_BENCH_NO_LEARN").is_some() {
        engine.set_learn_online(false);
    }
    let side = (cells as f64).sqrt().ceil() as i32;
    let map = engine.map_mut();
    let mut n = 0;
    'outer: for y in 0..side {
        for x in 0..side {
            if n + 1 >= cells {
                break 'outer;
            }
            if x + 1 < side {
                map.add_edge((x, y), (x + 1, y));
            }
            if y + 1 < side {
                map.add_edge((x, y), (x, y + 1));
            }
            n += 1;
        }
    }
    engine
}

fn decision(c: &mut Criterion) {
    let obs = observation();
    let mut engine = engine_with_map(CELLS as i32);
    assert!(
        engine.map().len() >= CELLS,
        "map has {} cells",
        engine.map().len()
    );
    // Frames 0.5 s apart in event time, as a base moving step by step gives.
    let mut obs = obs;
    c.bench_function("decide_50_detections_2000_cells", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                if engine.map().len() > CELLS + GROWTH {
                    engine = engine_with_map(CELLS as i32);
                }
                obs.time += 0.5;
                let start = Instant::now();
                black_box(
                    engine
                        .decide(black_box(&obs), Outcome::Moved)
                        .expect("decides"),
                );
                total += start.elapsed();
            }
            total
        })
    });
    let knowledge = engine.knowledge_rows().clone();
    let snapshot = geosem_engine::Snapshot {
        target: "Cup".into(),
        ..Default::default()
    };
    let params = engine.config().params.clone();
    c.bench_function("rules_only_empty_frame", |b| {
        b.iter(|| {
            black_box(geosem_engine::evaluate(&snapshot, &knowledge, &params).expect("evaluates"))
        })
    });
}

criterion_group!(benches, decision);
criterion_main!(benches);
