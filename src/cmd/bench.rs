//! `geosem bench`: a suite of episodes (world x target x start pose) run by
//! several policies on exactly the same episodes, in parallel, with a
//! progress bar; writes `summary.md`, `episodes.csv` and `summary.svg`.

use anyhow::{Context, Result};
use clap::Args;
use geosem_bench::{report, PolicyKind, Suite};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

#[derive(Args)]
pub(crate) struct BenchArgs {
    /// Suite: an embedded one (`default`, `wide`) or a suite file; repeat to run several in one bench (`--suite default --suite wide`), each with its own rows in summary.md. Default: `default`
    #[arg(long, value_name = "NAME|FILE")]
    pub suite: Vec<String>,
    /// Detector noise for every episode, e.g. `confusion=0.2` or `miss=0.2,false_positive=0.05` (keys: miss, miss_frames, confusion, false_positive; rates in [0, 1]). Replaces the suites' and worlds' own
    #[arg(long, value_name = "SPEC")]
    pub noise: Option<geosem_sim::Noise>,
    #[command(flatten)]
    pub actuation: super::run::ActuationArgs,
    /// Comma-separated policies: geosem, geosem-learning (learns across the episodes of a world), geosem-no-knowledge, frontier, random, oracle (or `all`)
    #[arg(long, default_value = "all")]
    pub policies: String,
    /// Worker threads (default: every core)
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Where to write summary.md, episodes.csv and summary.svg
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// Seed of start poses and of the random policy (default: the suite's)
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run only the first N episodes of the suite
    #[arg(long)]
    pub limit: Option<usize>,
    /// Where the policies' free floor comes from: `truth` (the simulator's floor boundary from its owner buffer, flat renders) or `appearance` (geosem-freespace's appearance estimator on textured, lit renders)
    #[arg(long, value_name = "truth|appearance", default_value = "truth")]
    pub free_space: geosem_bench::FreeSpaceSource,
    /// Parameters file of every policy (default: rules/params.yaml of the
    /// checkout, else the one built in)
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

pub(crate) fn run(args: BenchArgs) -> Result<()> {
    super::refuse_stale_rules()?;
    super::warn_embedded_changed(true, true, false);
    let started = Instant::now();
    let names = if args.suite.is_empty() {
        vec!["default".to_string()]
    } else {
        args.suite.clone()
    };
    let mut suites = Vec::new();
    for n in &names {
        let mut suite = Suite::resolve(n)?;
        if let Some(noise) = args.noise {
            suite.noise = Some(noise);
        }
        anyhow::ensure!(
            !suites.iter().any(|s: &Suite| s.name == suite.name),
            "--suite {n}: a suite named `{}` is already in this bench",
            suite.name
        );
        suites.push(suite);
    }
    let params = super::load_params(args.params.as_deref())?;
    let policies = PolicyKind::parse_list(&args.policies)?;
    anyhow::ensure!(!policies.is_empty(), "--policies: no policy given");
    // Episodes of all suites, numbered on: the first suite's rows are the
    // same as when it runs alone.
    let mut episodes = Vec::new();
    let mut seeds = Vec::new();
    for suite in &suites {
        let seed = args.seed.unwrap_or(suite.seed);
        // Only the worlds the first --limit episodes need are built.
        let plan = suite.plan_first(seed, args.limit)?;
        for w in &plan.warnings {
            eprintln!("warning: {w}");
        }
        let planned = plan.episodes;
        for mut e in planned {
            e.index = episodes.len();
            let actuation = args.actuation.resolve(e.world.actuation)?;
            if actuation != e.world.actuation {
                std::sync::Arc::make_mut(&mut e.world).actuation = actuation;
            }
            episodes.push(e);
        }
        seeds.push(format!("{} seed {seed}", suite.name));
    }
    anyhow::ensure!(
        !episodes.is_empty(),
        "no episode left to run (see the warnings above)"
    );
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let noise = args.noise.map_or_else(
        || {
            suites
                .iter()
                .map(|s| s.noise.map_or("the worlds' own".into(), |n| n.spec()))
                .collect::<Vec<_>>()
                .join(" / ")
        },
        |n| n.spec(),
    );
    // Said only when set, so a noise-free bench's summary reads as before.
    let mut actuation = args
        .actuation
        .resolve(None)?
        .map(|a| format!(", actuation {a}"))
        .unwrap_or_default();
    if args.free_space != geosem_bench::FreeSpaceSource::Truth {
        actuation.push_str(&format!(", free space {}", args.free_space));
    }
    if let Some(p) = &args.params {
        actuation.push_str(&format!(", params {}", p.display()));
    }
    let suite_list = suites
        .iter()
        .map(|s| format!("`{}` ({})", s.name, s.source_file()))
        .collect::<Vec<_>>()
        .join(", ");
    eprintln!(
        "geosem bench: suite {suite_list}, {} episodes x {} policies, {}, noise {noise}{actuation}, {jobs} jobs (planned in {:.1} s)",
        episodes.len(),
        policies.len(),
        seeds.join(", "),
        started.elapsed().as_secs_f64()
    );
    let bar = geosem_bench::progress_bar((episodes.len() * policies.len()) as u64);
    let successes = AtomicUsize::new(0);
    let options = geosem_bench::RunOptions {
        free_space: args.free_space,
        params: Some(params),
    };
    let rows = geosem_bench::run_suite_with(&episodes, &policies, jobs, &options, &|row| {
        if row.success {
            successes.fetch_add(1, Ordering::Relaxed);
        }
        bar.set_message(format!("{} successes", successes.load(Ordering::Relaxed)));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let title = format!(
        "geosem bench: suite {}, {} episodes, {}, noise {noise}{actuation}",
        suites
            .iter()
            .map(|s| format!("`{}`", s.name))
            .collect::<Vec<_>>()
            .join(" + "),
        episodes.len(),
        seeds.join(", ")
    );
    let mut md = report::markdown(&title, &rows);
    md.push_str(&format!(
        "\nWall time {wall:.1} s with {jobs} jobs ({} episode runs).\n",
        rows.len()
    ));
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let write = |name: &str, text: &str| -> Result<()> {
        let p = args.out.join(name);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))
    };
    write("summary.md", &md)?;
    write("episodes.csv", &report::csv(&rows))?;
    // One group of bars per policy and suite.
    let names = report::suites(&rows);
    let mut plot = Vec::new();
    for name in &names {
        let rs: Vec<_> = rows.iter().filter(|r| &r.suite == name).cloned().collect();
        let summaries = report::summarize(&rs);
        if names.len() > 1 {
            say!("suite `{name}`:");
        }
        say!("{}", report::summary_table(&summaries));
        for mut p in summaries {
            if names.len() > 1 {
                p.policy = format!("{name}: {}", p.policy);
            }
            plot.push(p);
        }
    }
    write("summary.svg", &report::svg(&title, &plot))?;
    say!(
        "wall time {wall:.1} s; wrote {0}/summary.md, {0}/episodes.csv, {0}/summary.svg",
        args.out.display()
    );
    // The tables count an errored run as a failure; a script must still
    // see that something broke.
    let errors: Vec<&geosem_bench::EpisodeRow> =
        rows.iter().filter(|r| r.error.is_some()).collect();
    if let Some(first) = errors.first() {
        anyhow::bail!(
            "{} of {} episode runs failed with an error (episodes.csv has each); the first: episode {} ({}, {}): {}",
            errors.len(),
            rows.len(),
            first.episode,
            first.policy,
            first.world,
            first.error.as_deref().unwrap_or("")
        );
    }
    Ok(())
}
