//! Dump the rows the policy queries give for every object class as the
//! target, sorted, and the slowest run of each query: to check that a change
//! of `rules/queries/*.rq` keeps the rows (diff two dumps) and stays fast.
//!
//! `cargo run --release -p geosem-knowledge --example policy_rows -- rules/queries [LEARNED.nt | synth:N]`

use geosem_knowledge::{Knowledge, QueryFile, Value};
use std::path::Path;
use std::time::{Duration, Instant};

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = args.next().unwrap_or_else(|| "rules/queries".into());
    let mut k = Knowledge::embedded().expect("embedded ontology");
    let mut targets: Vec<String> = k.object_classes().expect("classes").into_iter().collect();
    targets.sort();
    match args.next() {
        // `synth:N`: N made-up scenes of five objects in one of four zones.
        Some(s) if s.starts_with("synth:") => {
            let n: usize = s["synth:".len()..].parse().expect("synth:N");
            let zones = ["Kitchen", "LivingRoom", "Office", "Bedroom"];
            let mut x: u64 = 7;
            let mut next = |m: usize| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (x >> 33) as usize % m
            };
            for _ in 0..n {
                let objects: Vec<(String, f32)> = (0..5)
                    .map(|_| {
                        (
                            targets[next(targets.len())].clone(),
                            0.5 + next(50) as f32 / 100.0,
                        )
                    })
                    .collect();
                let zone = zones[next(zones.len())];
                k.update_relations(&objects, Some(zone)).expect("update");
            }
        }
        Some(learned) => {
            k.load_learned(Path::new(&learned)).expect("learned graph");
        }
        None => {}
    }
    for name in ["rel", "target_zone", "located_at"] {
        let path = Path::new(&dir).join(format!("{name}.rq"));
        let q = QueryFile::load(&path).expect("query");
        let mut slowest = (Duration::ZERO, String::new());
        let mut total = Duration::ZERO;
        for t in &targets {
            let start = Instant::now();
            let rows = q.run(&k, &[("target", t)]).expect("run");
            let took = start.elapsed();
            total += took;
            if took > slowest.0 {
                slowest = (took, t.clone());
            }
            let mut lines: Vec<String> = rows
                .iter()
                .map(|r| {
                    r.iter()
                        .map(|v| match v {
                            Value::Number(n) => format!("{n:?}"),
                            other => format!("{other:?}"),
                        })
                        .collect::<Vec<_>>()
                        .join(" ")
                })
                .collect();
            lines.sort();
            for l in lines {
                println!("{name} {t} {l}");
            }
        }
        eprintln!(
            "{name}: slowest {:?} (target {}), mean {:?} over {} targets",
            slowest.0,
            slowest.1,
            total / targets.len().max(1) as u32,
            targets.len()
        );
    }
}
