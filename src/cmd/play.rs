//! `geosem play`: people drive the simulated robot in the browser, from
//! its ego view with its five actions, and each game is saved; `geosem
//! play --report RESULTS` sets their times beside the robot's from the
//! same starts (the paper's Table 1) and plots them.

use super::watch::ServeArgs;
use anyhow::{bail, Context, Result};
use clap::Args;
use geosem_engine::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{engine_config_for, run_episode, top_down_of, EpisodeOptions, StartPose, World};
use geosem_web::report::{self, RobotResult, StartKey};
use geosem_web::{Mode, PlaySetup, RobotRun};
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Args, Clone)]
pub(crate) struct PlayArgs {
    /// A world file, or the name of an embedded world
    #[arg(long, default_value = "paper-cup")]
    pub world: String,
    /// The class to find (default: the world's target)
    #[arg(long)]
    pub target: Option<String>,
    /// Seed of the simulator
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Start pose `X,Y,YAW` (metres, degrees) instead of the world's
    #[arg(long, value_name = "X,Y,YAW")]
    pub start: Option<String>,
    /// Step limit (default: the world's max_steps)
    #[arg(long)]
    pub max_steps: Option<u32>,
    /// The results file: one JSON line per game (appended)
    #[arg(long, default_value = "out/play/results.jsonl")]
    pub results: PathBuf,
    /// Do not serve: print the table of people beside the robot for this results file, and write report.md and report.svg into --out
    #[arg(long, value_name = "RESULTS")]
    pub report: Option<PathBuf>,
    /// Where --report writes its table and plot
    #[arg(long, default_value = "out/play")]
    pub out: PathBuf,
    /// Ontology directory of the robot (default: the embedded ontology)
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// SPARQL query directory of the robot (default: the embedded rules/queries)
    #[arg(long)]
    pub queries: Option<PathBuf>,
    #[command(flatten)]
    pub serve: ServeArgs,
}

/// `X,Y,YAW` in metres and degrees.
pub(crate) fn parse_start(s: &str) -> Result<StartPose> {
    let v: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--start `{s}`: expected X,Y,YAW (numbers)"))?;
    match v[..] {
        [x, y, yaw] if v.iter().all(|n| n.is_finite()) => Ok(StartPose { x, y, yaw }),
        _ => bail!("--start `{s}`: expected three finite numbers X,Y,YAW"),
    }
}

/// The world named on the command line (or in a results file), at `start`.
fn world_at(source: &str, name: &str, start: Option<StartPose>) -> Result<World> {
    let mut world = if Path::new(source).exists() || World::embedded(source).is_ok() {
        super::run::load_world(source)?
    } else {
        super::run::load_world(name)
            .with_context(|| format!("world `{source}` of the results file"))?
    };
    if let Some(s) = start {
        world.robot.start = s;
    }
    Ok(world)
}

/// The robot's episode on the prior knowledge (what `geosem run` does
/// without a learned file).
fn robot_episode(
    world: &World,
    target: &str,
    seed: u64,
    max_steps: Option<u32>,
    ontology: Option<&Path>,
    queries: Option<&Path>,
) -> Result<geosem_sim::EpisodeResult> {
    let knowledge = match ontology {
        Some(d) => Knowledge::load_dir(d)?,
        None => Knowledge::embedded()?,
    };
    let queries = match queries {
        Some(d) => QuerySet::load_dir(d)?,
        None => QuerySet::embedded()?,
    };
    let engine = Engine::new(engine_config_for(world), knowledge, queries, target)?;
    let options = EpisodeOptions {
        target: Some(target.to_string()),
        seed,
        max_steps,
        ..EpisodeOptions::default()
    };
    Ok(run_episode(world, engine, &options, |_| {})?)
}

pub(crate) fn run(args: PlayArgs) -> Result<()> {
    if let Some(results) = &args.report {
        return report(&args, results);
    }
    let start = args.start.as_deref().map(parse_start).transpose()?;
    let world = world_at(&args.world, &args.world, start)?;
    let target = args.target.clone().unwrap_or_else(|| world.target.clone());
    let setup = PlaySetup::new(&world, &args.world, &target, args.seed, args.max_steps)?;
    let robot = {
        let (world, target) = (world.clone(), target.clone());
        let (seed, max_steps) = (args.seed, args.max_steps);
        let (ontology, queries) = (args.ontology.clone(), args.queries.clone());
        Box::new(move |_: &PlaySetup| {
            let r = robot_episode(
                &world,
                &target,
                seed,
                max_steps,
                ontology.as_deref(),
                queries.as_deref(),
            )
            .map_err(|e| format!("{e:#}"))?;
            let map = top_down_of(&world, &r, seed).map_err(|e| e.to_string())?;
            Ok(RobotRun {
                steps: r.steps,
                sim_time: r.sim_time,
                found: r.success,
                spl: r.spl(),
                path_length: r.path_length,
                map_png: geosem_web::png_bytes(&map),
            })
        })
    };
    let on_game: geosem_web::OnGame = Arc::new(|g, saved| match saved {
        Ok(()) => say!(
            "game:          {}: {} in {} actions, {:.1} s, SPL {:.3}",
            g.player,
            if g.found { "FOUND" } else { "not found" },
            g.steps,
            g.sim_time,
            g.spl
        ),
        Err(e) => eprintln!("error: game of {} not saved: {e}", g.player),
    });
    let server = args.serve.serve(Mode::Play {
        setup: Box::new(setup),
        results: args.results.clone(),
        robot,
        on_game: Some(on_game),
    })?;
    say!(
        "geosem play:   world `{}`, find `{target}`, start ({}, {}, {} deg)",
        world.name,
        world.robot.start.x,
        world.robot.start.y,
        world.robot.start.yaw
    );
    say!("open:          {}", server.url());
    say!(
        "results:       {} (one line per game; Ctrl-C to stop)",
        args.results.display()
    );
    server.wait();
    Ok(())
}

fn report(args: &PlayArgs, results: &Path) -> Result<()> {
    let games = geosem_web::load_results(results)?;
    let tables = report::tables(&games, |k: &StartKey| -> Result<RobotResult> {
        let world = world_at(&k.world_source, &k.world, Some(k.start))?;
        let r = robot_episode(
            &world,
            &k.target,
            k.seed,
            None,
            args.ontology.as_deref(),
            args.queries.as_deref(),
        )
        .with_context(|| format!("the robot on {} from {:?}", k.world, k.start))?;
        Ok(RobotResult {
            steps: r.steps,
            sim_time: r.sim_time,
            found: r.success,
            spl: r.spl(),
        })
    })?;
    let md = report::markdown(&tables);
    put!("{md}");
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let md_path = args.out.join("report.md");
    let svg_path = args.out.join("report.svg");
    std::fs::write(&md_path, &md).with_context(|| format!("cannot write {}", md_path.display()))?;
    std::fs::write(&svg_path, report::svg(&tables))
        .with_context(|| format!("cannot write {}", svg_path.display()))?;
    say!(
        "written:       {} and {}",
        md_path.display(),
        svg_path.display()
    );
    Ok(())
}
