//! One decision with 50 detections and a 2,000-cell GeoSem map, N times
//! (default 3000; `N=30000`): mean, p50, p99 and max per winning rule.
//! `cargo run --release -p geosem-engine --example decision_latency`
use geosem_engine::{BBox, Detection, Engine, FreeSpace, Observation, Outcome};
fn main() {
    let classes = [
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
    let mut obs = Observation {
        time: 1.0,
        image_size: (320, 240),
        detections: (0..50)
            .map(|i| {
                let x = (i * 6) as f32;
                Detection {
                    class: classes[i % 10].into(),
                    confidence: 0.4 + (i % 5) as f32 * 0.1,
                    bbox: BBox::new(x, 60.0, x + 20.0, 120.0 + (i % 7) as f32 * 10.0),
                }
            })
            .collect(),
        free_space: FreeSpace {
            per_area: vec![2.0, 3.0, 1.5],
        },
    };
    let mut engine = Engine::with_defaults("Cup").unwrap();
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
    let mut per: std::collections::BTreeMap<String, Vec<std::time::Duration>> = Default::default();
    for _ in 0..std::env::var("N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000)
    {
        obs.time += 0.5;
        let t = std::time::Instant::now();
        let d = engine.decide(&obs, Outcome::Start).unwrap();
        per.entry(d.rule.clone()).or_default().push(t.elapsed());
    }
    for (r, mut v) in per {
        v.sort();
        let mean = v.iter().sum::<std::time::Duration>() / v.len() as u32;
        println!(
            "{r}: n {} mean {mean:?} p50 {:?} p99 {:?} max {:?}",
            v.len(),
            v[v.len() / 2],
            v[v.len() * 99 / 100],
            v[v.len() - 1]
        );
    }
}
