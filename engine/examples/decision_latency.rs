//! One decision with 50 detections and a GeoSem map of SIDE x SIDE cells
//! (default 45: 2,025 cells; `cargo run ... -- 316` for 99,856), N times
//! (default 3000; `N=30000`): mean, p50, p99 and max, overall and per
//! winning rule. The same loop as the criterion bench `decide_50_detections_2000_cells`:
//! every action succeeds, so the robot walks into new cells; the map starts
//! over when it has grown by 100 cells. `OUTCOME=start` keeps the robot in
//! place instead; `NO_LEARN=1` turns online learning off.
//!
//! `PHASES=1` also times, after each decision and outside it, what a
//! decision asks of the map and the rules at that state: the frontier scan,
//! the scan state, the travelled-graph distances (when the robot moved: the
//! engine caches them otherwise), converting the knowledge rows into a
//! program, and the rules on an empty frame with those rows; and what
//! ascent's always-on per-component timers cost one fixpoint.
//! `cargo run --release -p geosem-engine --example decision_latency -- 316`
use geosem_engine::Outcome;
use geosem_engine::PolicyProgram;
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

fn timed<T>(v: &mut Vec<Duration>, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = std::hint::black_box(f());
    v.push(t.elapsed());
    out
}

fn main() {
    let side: i32 = std::env::args()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .unwrap_or(workload::SIDE);
    let phases = std::env::var_os("PHASES").is_some();
    let mut obs = workload::observation();
    let outcome = match std::env::var("OUTCOME").as_deref() {
        Ok("start") => Outcome::Start,
        _ => Outcome::Moved,
    };
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000);
    let mut engine = workload::engine_with_side(side);
    let cells = engine.map().len();
    println!("map: {side} x {side}, {cells} cells, {n} decisions");
    let mut all = Vec::with_capacity(n);
    let mut per: std::collections::BTreeMap<String, Vec<Duration>> = Default::default();
    let mut phase: std::collections::BTreeMap<&str, Vec<Duration>> = Default::default();
    let mut last_at = None;
    for _ in 0..n {
        if engine.map().len() > cells + 100 {
            engine = workload::engine_with_side(side);
        }
        obs.time += 0.5;
        let t = Instant::now();
        let d = engine.decide(&obs, outcome).unwrap();
        let dt = t.elapsed();
        all.push(dt);
        per.entry(d.rule.clone()).or_default().push(dt);
        if phases {
            let map = engine.map();
            let clearance = engine.config().params.get("clearance").copied();
            let frontier = timed(phase.entry("map frontier").or_default(), || {
                map.frontier(clearance.unwrap_or(0.5)).len()
            });
            let radius = engine.config().scan_radius_m;
            timed(phase.entry("map scan_state").or_default(), || {
                map.scan_state(radius)
            });
            let at = (map.pose().x, map.pose().y, map.link_count());
            if frontier > 0 && last_at != Some(at) {
                timed(phase.entry("map distances (moved)").or_default(), || {
                    map.distances().len()
                });
            }
            last_at = Some(at);
            let rows = engine.knowledge_rows();
            timed(
                phase.entry("knowledge rows to program").or_default(),
                || {
                    let mut p = PolicyProgram::default();
                    for (r, v) in rows {
                        p.push_rows(r, v).unwrap();
                    }
                    p
                },
            );
            let snap = geosem_engine::Snapshot {
                target: "Cup".into(),
                ..Default::default()
            };
            let params = &engine.config().params;
            timed(phase.entry("rules, empty frame").or_default(), || {
                geosem_engine::evaluate(&snap, rows, params)
                    .unwrap()
                    .candidates
                    .len()
            });
        }
    }
    report("all", &mut all);
    for (r, mut v) in per {
        report(&r, &mut v);
    }
    for (r, mut v) in phase {
        report(&format!("phase {r}"), &mut v);
    }
    if phases {
        ascent_timers();
    }
}

/// What ascent's always-on timers cost a fixpoint: each strongly connected
/// component is timed (`Instant::now` and `elapsed`), and so is the index
/// update; ascent 0.8 has no switch to leave them out.
fn ascent_timers() {
    let mut p = PolicyProgram::default();
    p.run();
    let sccs = p
        .scc_times_summary()
        .lines()
        .filter(|l| l.starts_with("scc "))
        .count();
    let calls = 2 * sccs + 2;
    let reps = 1_000_000;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(Instant::now());
    }
    let per_call = t.elapsed() / reps;
    println!(
        "ascent timers: {sccs} components, {calls} clock reads per fixpoint, {per_call:?} a read: {:?} per fixpoint",
        per_call * calls as u32
    );
}
