//! Run the embedded worlds (or the ones named) with the default engine and
//! print one summary line each, with the latency p50/p99/max of a whole
//! decision (perception and engine) and of `Engine::decide_with_floor`
//! alone; `-v` prints every step. Run with `--release` for latency figures.
use geosem_engine::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{engine_config_for, run_episode, EpisodeOptions, World};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "-v");
    let names: Vec<String> = args.iter().filter(|a| *a != "-v").cloned().collect();
    let names = if names.is_empty() {
        World::embedded_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    } else {
        names
    };
    let (mut all, mut all_engine) = (Vec::new(), Vec::new());
    for name in names {
        let world = World::embedded(&name)?;
        let engine = Engine::new(
            engine_config_for(&world),
            Knowledge::embedded()?,
            QuerySet::embedded()?,
            &world.target,
        )?;
        let r = run_episode(&world, engine, &EpisodeOptions::default(), |s| {
            if verbose {
                println!(
                    "{:>4} {:>8.3} ms {}",
                    s.step,
                    s.engine_time.as_secs_f64() * 1e3,
                    s.decision
                );
            }
        })?;
        let mut lat = r.decision_latencies();
        let mut engine: Vec<_> = r.records.iter().map(|s| s.engine_time).collect();
        println!(
            "{name:<14} success {} declared_found {} steps {:>3} spl {:.2} dist {:.2}\n{:<14} decision {}\n{:<14} engine   {}",
            r.success,
            r.declared_found,
            r.steps,
            r.spl(),
            r.distance_to_target.unwrap_or(f64::NAN),
            "",
            percentiles(&mut lat),
            "",
            percentiles(&mut engine)
        );
        all.extend(lat);
        all_engine.extend(engine);
    }
    println!("{:<14} decision {}", "all", percentiles(&mut all));
    println!("{:<14} engine   {}", "", percentiles(&mut all_engine));
    Ok(())
}

/// "p50 A ms, p99 B ms, max C ms" of `lat`.
fn percentiles(lat: &mut [std::time::Duration]) -> String {
    if lat.is_empty() {
        return "none".into();
    }
    lat.sort_unstable();
    let ms = |q: f64| lat[((lat.len() - 1) as f64 * q).round() as usize].as_secs_f64() * 1e3;
    format!(
        "p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        ms(0.5),
        ms(0.99),
        ms(1.0)
    )
}
