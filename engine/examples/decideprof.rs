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
    for cells in [1usize, 2000] {
        let mut engine = Engine::with_defaults("Cup").unwrap();
        engine.set_learn_online(std::env::var_os("LEARN").is_some());
        let side = (cells as f64).sqrt().ceil() as i32;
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
        let n = 200;
        let mut lat = Vec::new();
        for _ in 0..n {
            obs.time += 0.5;
            let t = std::time::Instant::now();
            std::hint::black_box(engine.decide(&obs, Outcome::Moved).unwrap());
            lat.push(t.elapsed());
        }
        lat.sort();
        println!(
            "cells {} p50 {:?} p99 {:?} last rule {}",
            engine.map().len(),
            lat[n / 2],
            lat[n * 99 / 100],
            engine.decide(&obs, Outcome::Moved).unwrap().rule
        );
    }
}
