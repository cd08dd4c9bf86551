//! A long episode in a large generated floor: decision latency against the
//! step number, and peak memory. The target's instances are taken out of
//! the world, so the robot explores until the step limit (or gives up).
//!
//! `cargo run --release -p geosem-sim --example long_episode -- [ROOMS] [STEPS] [SEED] [KIND]`
//! (defaults: 40 rooms, 10000 steps, seed 1, office). Prints, per block of
//! 1000 steps, the engine's decision time (p50, p99, max) and the GeoSem
//! map's size, then the resident memory's peak (`VmHWM`). `CSV=FILE` also
//! writes every step's `step,engine_us`.
use geosem_engine::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::generate::Kind;
use geosem_sim::{engine_config_for, run_episode, EpisodeOptions, GenerateOptions, Generator};
use std::time::Duration;

fn arg<T: std::str::FromStr>(n: usize, default: T) -> T {
    std::env::args()
        .nth(n)
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn status(field: &str) -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(field))
                .map(|l| l[field.len()..].trim().to_string())
        })
        .unwrap_or_else(|| "?".into())
}

fn quantiles(v: &mut [Duration]) -> (Duration, Duration, Duration) {
    v.sort();
    let q = |p: usize| v[(v.len() * p / 100).min(v.len() - 1)];
    (q(50), q(99), v[v.len() - 1])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let rooms: u32 = arg(1, 40);
    let steps: u32 = arg(2, 10_000);
    let seed: u64 = arg(3, 1);
    let kind: Kind = arg(4, "office".to_string()).parse()?;
    let mut world = Generator::embedded()?.generate(&GenerateOptions {
        kind,
        seed,
        rooms: Some(rooms),
        target: None,
    })?;
    world.max_steps = steps;
    let target = world.target.clone();
    let mut config = engine_config_for(&world);
    config.learn_online = false;
    let engine = Engine::new(
        config,
        Knowledge::embedded()?,
        QuerySet::embedded()?,
        &target,
    )?;
    let kinds = engine.target_classes();
    let before = world.objects.len();
    world.objects.retain(|o| !kinds.contains(&o.class));
    println!(
        "world {} ({} rooms), target {target}: {} of {before} objects taken out; {steps} steps",
        world.name,
        world.rooms.len(),
        before - world.objects.len()
    );
    let options = EpisodeOptions {
        target: Some(target),
        seed,
        max_steps: Some(steps),
        ..EpisodeOptions::default()
    };
    let mut times: Vec<Duration> = Vec::with_capacity(steps as usize);
    let result = run_episode(&world, engine, &options, |r| times.push(r.engine_time))?;
    println!(
        "steps {} (declared found {}, not found {}), map cells {}, wall {:.1} s",
        result.steps,
        result.declared_found,
        result.declared_not_found,
        result.landmarks.len(),
        result.wall_time.as_secs_f64()
    );
    if let Ok(path) = std::env::var("CSV") {
        let mut out = String::from("step,engine_us\n");
        for (i, t) in times.iter().enumerate() {
            out.push_str(&format!("{},{}\n", i + 1, t.as_micros()));
        }
        std::fs::write(path, out)?;
    }
    println!("steps       p50        p99        max");
    let mut blocks = Vec::new();
    for (b, chunk) in times.chunks(1000).enumerate() {
        let mut v = chunk.to_vec();
        let (p50, p99, max) = quantiles(&mut v);
        println!(
            "{:>5}-{:<5} {p50:>9.2?} {p99:>9.2?} {max:>9.2?}",
            b * 1000 + 1,
            b * 1000 + chunk.len()
        );
        blocks.push(p99);
    }
    let mut all = times.clone();
    if !all.is_empty() {
        let (p50, p99, max) = quantiles(&mut all);
        println!("all         {p50:>9.2?} {p99:>9.2?} {max:>9.2?}");
    }
    if let (Some(first), Some(last)) = (blocks.first(), blocks.last()) {
        println!(
            "p99 last block / first block: {:.2}",
            last.as_secs_f64() / first.as_secs_f64().max(1e-9)
        );
    }
    println!(
        "resident: peak {} (now {})",
        status("VmHWM:"),
        status("VmRSS:")
    );
    Ok(())
}
