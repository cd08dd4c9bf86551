//! One decision of the engine with 50 detections and a 2,000-cell GeoSem
//! map: facts in, a fresh ascent program run to fixpoint, the action out.

use criterion::{criterion_group, criterion_main, Criterion};
use geosem_engine::Outcome;
use std::hint::black_box;
use std::time::{Duration, Instant};

#[path = "support/workload.rs"]
mod workload;

/// The map may grow this much before the bench starts over: every decision
/// here moves the robot, and a map that grew to criterion's 100,000 decisions
/// would measure something else than a 2,000-cell map.
const GROWTH: usize = 100;

fn decision(c: &mut Criterion) {
    let mut obs = workload::observation();
    let mut engine = workload::engine_with_map();
    let cells = engine.map().len();
    assert!(cells >= 2000, "map has {cells} cells");
    // Frames 0.5 s apart in event time, as a base moving step by step gives.
    c.bench_function("decide_50_detections_2000_cells", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                if engine.map().len() > cells + GROWTH {
                    engine = workload::engine_with_map();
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
