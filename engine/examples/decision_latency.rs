//! One decision with 50 detections and a 2,000-cell GeoSem map, N times
//! (default 3000; `N=30000`): mean, p50, p99 and max, overall and per
//! winning rule. The same loop as the criterion bench `decide_50_detections_2000_cells`:
//! every action succeeds, so the robot walks into new cells; the map starts
//! over when it has grown by 100 cells. `OUTCOME=start` keeps the robot in
//! place instead; `NO_LEARN=1` turns online learning off.
//! `cargo run --release -p geosem-engine --example decision_latency`
use geosem_engine::Outcome;
use std::time::{Duration, Instant};

#[path = "../benches/support/workload.rs"]
mod workload;

fn report(name: &str, v: &mut [Duration]) {
    if v.is_empty() {
        return;
    }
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
    let mut obs = workload::observation();
    let outcome = match std::env::var("OUTCOME").as_deref() {
        Ok("start") => Outcome::Start,
        _ => Outcome::Moved,
    };
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000);
    let mut engine = workload::engine_with_map();
    let cells = engine.map().len();
    let mut all = Vec::with_capacity(n);
    let mut per: std::collections::BTreeMap<String, Vec<Duration>> = Default::default();
    for _ in 0..n {
        if engine.map().len() > cells + 100 {
            engine = workload::engine_with_map();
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
