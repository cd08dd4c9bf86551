//! Run the embedded worlds (or the ones named) with the default engine and
//! print one summary line each; `-v` prints every step.
use geosem_engine::knowledge::Knowledge;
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
                println!("{:>4} {}", s.step, s.decision);
            }
        })?;
        println!(
            "{name:<14} success {} declared_found {} steps {:>3} spl {:.2} dist {:.2}",
            r.success,
            r.declared_found,
            r.steps,
            r.spl(),
            r.distance_to_goal.unwrap_or(f64::NAN)
        );
    }
    Ok(())
}
