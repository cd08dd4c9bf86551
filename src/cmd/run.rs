//! `geosem run`: one simulated episode, a line per step, a summary, and two
//! pictures (top-down map with the trajectory and landmark scores; the last
//! ego-view frame). With no arguments, `geosem` runs `paper-office`.

use anyhow::{Context, Result};
use clap::Args;
use geosem_engine::knowledge::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{engine_config_for, run_episode, top_down_of, EpisodeOptions, World};
use std::path::{Path, PathBuf};

#[derive(Args, Clone)]
pub struct RunArgs {
    /// A world file, or the name of an embedded world (paper-office, paper-cup, house-1, ...)
    #[arg(long, default_value = "paper-office")]
    pub world: String,
    /// The class to find (default: the world's target)
    #[arg(long)]
    pub target: Option<String>,
    /// Seed of the simulator's noise
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Where to write the pictures
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Step limit (default: the world's max_steps)
    #[arg(long)]
    pub max_steps: Option<u32>,
    /// Ontology directory (default: the embedded ontology)
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// SPARQL query directory (default: the embedded rules/queries)
    #[arg(long)]
    pub queries: Option<PathBuf>,
    /// Print only the summary
    #[arg(long, short)]
    pub quiet: bool,
}

impl Default for RunArgs {
    fn default() -> Self {
        RunArgs {
            world: "paper-office".into(),
            target: None,
            seed: 0,
            out: PathBuf::from("out"),
            max_steps: None,
            ontology: None,
            queries: None,
            quiet: false,
        }
    }
}

/// A world by file path or embedded name.
pub fn load_world(spec: &str) -> Result<World> {
    let path = Path::new(spec);
    if path.exists() {
        return Ok(World::load(path)?);
    }
    World::embedded(spec).with_context(|| {
        format!(
            "no world file `{spec}` and no embedded world of that name (embedded: {})",
            World::embedded_names().join(", ")
        )
    })
}

pub fn run(args: RunArgs) -> Result<()> {
    let world = load_world(&args.world)?;
    let target = args.target.clone().unwrap_or_else(|| world.target.clone());
    let knowledge = match &args.ontology {
        Some(d) => Knowledge::load_dir(d)?,
        None => Knowledge::embedded()?,
    };
    let queries = match &args.queries {
        Some(d) => QuerySet::load_dir(d)?,
        None => QuerySet::embedded()?,
    };
    let engine = Engine::new(engine_config_for(&world), knowledge, queries, &target)?;
    println!(
        "geosem: world `{}`, find `{target}` (seed {})",
        world.name, args.seed
    );
    let options = EpisodeOptions {
        target: Some(target.clone()),
        seed: args.seed,
        max_steps: args.max_steps,
        ..EpisodeOptions::default()
    };
    let quiet = args.quiet;
    let result = run_episode(&world, engine, &options, |r| {
        if !quiet {
            let outcome = match r.outcome {
                Some(geosem_engine::Outcome::Blocked) => " (blocked)",
                _ => "",
            };
            println!("{:>4}  {}{outcome}", r.step, r.decision);
        }
    })?;
    let verdict = if result.success {
        "FOUND"
    } else if result.declared_found {
        "declared found, but the target is not in view within the success distance"
    } else if result.declared_not_found {
        "target not found (the robot gave up)"
    } else {
        "step limit reached"
    };
    println!();
    println!("result:        {verdict}");
    println!("steps:         {}", result.steps);
    println!(
        "path length:   {:.2} m (shortest {})",
        result.path_length,
        result.shortest.map_or("-".into(), |s| format!("{s:.2} m"))
    );
    println!("SPL:           {:.3}", result.spl());
    println!(
        "simulated:     {:.1} s (paper: robot 117 s, humans 632 s on average)",
        result.sim_time
    );
    println!("wall time:     {:.2} s", result.wall_time.as_secs_f64());
    if let Some(d) = result.distance_to_goal {
        println!("to the target: {d:.2} m");
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let map_path = args.out.join(format!("{}-map.png", world.name));
    let frame_path = args.out.join(format!("{}-last-frame.png", world.name));
    top_down_of(&world, &result, args.seed)?
        .save(&map_path)
        .with_context(|| format!("cannot write {}", map_path.display()))?;
    result
        .last_frame
        .save(&frame_path)
        .with_context(|| format!("cannot write {}", frame_path.display()))?;
    println!(
        "pictures:      {} (top-down: trajectory, landmark scores blue->red)",
        map_path.display()
    );
    println!("               {} (last ego view)", frame_path.display());
    Ok(())
}
