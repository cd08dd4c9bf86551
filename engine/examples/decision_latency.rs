//! One decision with 50 detections and a 2,000-cell GeoSem map, N times
//! (default 3000; `N=30000`): mean, p50, p99 and max, overall and per
//! winning rule. The same loop as the criterion bench `decide_50_detections_2000_cells`:
//! every action succeeds, so the robot walks into new cells; the map starts
//! over when it has grown by 100 cells. `OUTCOME=start` keeps the robot in
//! place instead; `NO_LEARN=1` turns online learning off.
//! `cargo run --release -p geosem-engine --example decision_latency`
use geosem_engine::{BBox, Detection, Engine, FreeSpace, Observation, Outcome};
use std::time::{Duration, Instant};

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

fn fresh_engine() -> Engine {
    let mut engine = Engine::with_defaults("Cup").unwrap();
    if std::env::var_os("NO_LEARN").is_some() {
        engine.set_learn_online(false);
    }
    let side = 45;
    for y in 0..side {
        for x in 0..side {
            if x + 1 < side {
                engine.map_mut().add_edge((x, y), (x + 1, y));
            }
            if y + 1 < side {
                engine.map_mut().add_edge((x, y), (x, y + 1));
            }
        }
    }
    engine
}

fn report(name: &str, v: &mut [Duration]) {
    v.sort();
    let mean = v.iter().sum::<Duration>() / v.len() as u32;
    println!(
        "{name}: n {} mean {mean:?} p50 {:?} p99 {:?} max {:?}",
        v.len(),
        v[v.len() / 2],
        v[v.len() * 99 / 100],
        v[v.len() - 1]
    );
}

fn main() {
    let mut obs = Observation {
        time: 1.0,
        image_size: (320, 240),
        detections: (0..50)
            .map(|i| {
                let x = (i * 6) as f32;
                Detection {
                    class: CLASSES[i % 10].into(),
                    confidence: 0.4 + (i % 5) as f32 * 0.1,
                    bbox: BBox::new(x, 60.0, x + 20.0, 120.0 + (i % 7) as f32 * 10.0),
                }
            })
            .collect(),
        free_space: FreeSpace {
            per_area: vec![2.0, 3.0, 1.5],
        },
    };
    let outcome = match std::env::var("OUTCOME").as_deref() {
        Ok("start") => Outcome::Start,
        _ => Outcome::Moved,
    };
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000);
    let mut engine = fresh_engine();
    let cells = engine.map().len();
    let mut all = Vec::with_capacity(n);
    let mut per: std::collections::BTreeMap<String, Vec<Duration>> = Default::default();
    for _ in 0..n {
        if engine.map().len() > cells + 100 {
            engine = fresh_engine();
        }
        obs.time += 0.5;
        let t = Instant::now();
        let d = engine.decide(&obs, outcome).unwrap();
        let dt = t.elapsed();
        all.push(dt);
        per.entry(d.rule.clone()).or_default().push(dt);
    }
    report("all", &mut all);
    for (r, mut v) in per {
        report(&r, &mut v);
    }
}
