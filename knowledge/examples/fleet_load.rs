//! Fleet load test on loopback (issue 18, item 4): N simulated robots in one
//! process, each deciding at 2 Hz against one shared SPARQL server.
//!
//! ```sh
//! cargo run --release -p geosem-knowledge --example fleet_load -- \
//!     --endpoint http://127.0.0.1:7878/ --robots 4 --seconds 30 [--timeout 5] [--hz 2]
//! ```
//!
//! A decision is what a robot of a fleet that learns together asks its
//! knowledge at each step: the blended belief that its target (a Cup) is in
//! the zone it believes it is in (`LocatedAt`, the prior blended with the
//! evidence summed over every robot's graph; [`Knowledge::blended`]), one
//! request bounded by the request timeout and answered from the kept rows
//! once the server is down (degraded mode). The scene it saw is queued for
//! its learning worker, which writes it into the robot's own graph off the
//! decision path, batching what queued meanwhile (as geosem-engine's
//! `Learner`). Reported per run: decision latency p50, p99 and max; updates
//! and scenes the server acknowledged per second; scenes journaled, and how
//! many of them were sent within the run once the server answered again
//! (the journal's background retry, every 10 s).
//!
//! Each robot is `load-<pid>-<i>`, learning into
//! `<https://geosem.dev/graph/learned/load-<pid>-<i>>`: drop those graphs
//! after a measurement (`geosem knowledge reset --knowledge URL --robot-id ID`
//! also drops the shared learned graph). The server must hold the ontology
//! (`geosem knowledge push`).

use geosem_knowledge::{Journal, Knowledge, KnowledgeError, Relation, SparqlEndpoint};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::{Duration, Instant};

const ZONES: [&str; 5] = ["Kitchen", "LivingRoom", "Office", "Bedroom", "Bathroom"];
const OBJECTS: [&str; 8] = [
    "Cup", "Bottle", "Laptop", "Book", "Chair", "Bowl", "Plant", "Keyboard",
];

struct Options {
    endpoint: String,
    robots: usize,
    seconds: f64,
    timeout: f64,
    hz: f64,
}

fn options() -> Result<Options, String> {
    let mut o = Options {
        endpoint: String::new(),
        robots: 1,
        seconds: 30.0,
        timeout: 5.0,
        hz: 2.0,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a}: a value is missing"));
        let number = |v: String| v.parse::<f64>().map_err(|e| format!("{a} {v}: {e}"));
        match a.as_str() {
            "--endpoint" => o.endpoint = value()?,
            "--robots" => o.robots = value()?.parse().map_err(|e| format!("--robots: {e}"))?,
            "--seconds" => o.seconds = number(value()?)?,
            "--timeout" => o.timeout = number(value()?)?,
            "--hz" => o.hz = number(value()?)?,
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    if o.endpoint.is_empty() || o.robots == 0 || o.seconds <= 0.0 || o.hz <= 0.0 {
        return Err(
            "usage: fleet_load --endpoint URL [--robots N] [--seconds S] [--timeout SECS] [--hz HZ]"
                .into(),
        );
    }
    Ok(o)
}

/// What the learning workers did, over all robots.
#[derive(Default)]
struct Counters {
    updates: AtomicUsize,
    scenes: AtomicUsize,
    journaled: AtomicUsize,
    failed: AtomicUsize,
}

use geosem_knowledge::SceneEvidence;

/// One robot's learning worker: the scenes queued meanwhile go in one update.
fn learner(mut k: Knowledge, rx: Receiver<SceneEvidence>, c: Arc<Counters>) {
    while let Ok(first) = rx.recv() {
        let mut batch = vec![first];
        batch.extend(rx.try_iter());
        match k.update_relations_batch(&batch) {
            Ok(()) => {
                c.updates.fetch_add(1, Ordering::Relaxed);
                c.scenes.fetch_add(batch.len(), Ordering::Relaxed);
            }
            Err(KnowledgeError::Journaled { scenes, .. }) => {
                c.journaled.fetch_add(scenes, Ordering::Relaxed);
            }
            Err(e) => {
                eprintln!("learning: {e}");
                c.failed.fetch_add(batch.len(), Ordering::Relaxed);
            }
        }
    }
}

/// One robot: decide at `hz` until `until`; the latency of each decision.
fn robot(k: Knowledge, i: usize, o: &Options, start: Instant, c: Arc<Counters>) -> Vec<Duration> {
    let (tx, rx) = channel();
    let worker = {
        let (k, c) = (k.clone(), c.clone());
        std::thread::spawn(move || learner(k, rx, c))
    };
    let period = Duration::from_secs_f64(1.0 / o.hz);
    // Robots start spread over one period, as a fleet's clocks are.
    let offset = period.mul_f64(i as f64 / o.robots as f64);
    let steps = (o.seconds * o.hz).floor() as u32;
    let mut latencies = Vec::new();
    for step in 0..steps {
        let tick = start + offset + period * step;
        if let Some(wait) = tick.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        let zone = ZONES[(i + step as usize / 10) % ZONES.len()];
        let t0 = Instant::now();
        let belief = k.blended(Relation::LocatedAt, "Cup", zone);
        latencies.push(t0.elapsed());
        if let Err(e) = belief {
            if step == 0 || !e.is_unreachable() {
                eprintln!("robot {i}, decision {step}: {e}");
            }
        }
        let seen: Vec<(String, f32)> = (0..3)
            .map(|j| {
                let class = OBJECTS[(i * 3 + step as usize + j * 2) % OBJECTS.len()];
                (class.to_string(), 0.5 + 0.1 * j as f32)
            })
            .collect();
        let _ = tx.send((seen, Some(zone.to_string())));
    }
    drop(tx);
    let _ = worker.join();
    latencies
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

fn main() {
    let o = match options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let journals = std::env::temp_dir().join(format!("geosem-fleet-load-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&journals) {
        eprintln!("{}: {e}", journals.display());
        std::process::exit(1);
    }
    let timeout = Duration::from_secs_f64(o.timeout);
    let mut fleet = Vec::new();
    for i in 0..o.robots {
        let robot = format!("load-{}-{i}", std::process::id());
        let k = SparqlEndpoint::new(&o.endpoint)
            .and_then(|e| e.with_timeout(timeout).with_robot(&robot))
            .and_then(Knowledge::remote)
            .map(|k| k.with_journal(Journal::new(journals.join(format!("{robot}.jsonl")))));
        match k {
            Ok(k) => fleet.push(k),
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        }
    }
    let counters = Arc::new(Counters::default());
    let start = Instant::now();
    let latencies: Vec<Duration> = std::thread::scope(|s| {
        let handles: Vec<_> = fleet
            .iter()
            .enumerate()
            .map(|(i, k)| {
                let (k, c, o) = (k.clone(), counters.clone(), &o);
                s.spawn(move || robot(k, i, o, start, c))
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    });
    let elapsed = start.elapsed().as_secs_f64();
    let mut sorted = latencies;
    sorted.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let (updates, scenes) = (
        counters.updates.load(Ordering::Relaxed),
        counters.scenes.load(Ordering::Relaxed),
    );
    let degraded = fleet.iter().filter(|k| k.degraded().is_some()).count();
    // Robots whose server answered again within the run (Journal::retrying_every).
    let recovered = fleet
        .iter()
        .filter(|k| k.degraded().is_some_and(|d| d.recovered))
        .count();
    let replayed: usize = fleet
        .iter()
        .filter_map(|k| k.degraded())
        .map(|d| d.replayed)
        .sum();
    println!(
        "robots {}: {} decisions at {} Hz in {elapsed:.1} s; decision p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms; \
         server took {updates} updates ({scenes} scenes): {:.1} updates/s, {:.1} scenes/s; \
         journaled {} scenes, failed {}; degraded robots {degraded}, of them back on the server {recovered} \
         (journaled scenes sent within the run: {replayed})",
        o.robots,
        sorted.len(),
        o.hz,
        ms(percentile(&sorted, 0.5)),
        ms(percentile(&sorted, 0.99)),
        ms(sorted.last().copied().unwrap_or_default()),
        updates as f64 / elapsed,
        scenes as f64 / elapsed,
        counters.journaled.load(Ordering::Relaxed),
        counters.failed.load(Ordering::Relaxed),
    );
    let _ = std::fs::remove_dir_all(&journals);
}
