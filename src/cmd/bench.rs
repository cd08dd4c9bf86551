//! `geosem bench`: a suite of episodes (world x target x start pose) run by
//! several policies on exactly the same episodes, in parallel, with a
//! progress bar; writes `summary.md`, `episodes.csv` and `summary.svg`.

use anyhow::{Context, Result};
use clap::Args;
use geosem_bench::{report, run, PolicyKind, Suite};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

#[derive(Args)]
pub struct BenchArgs {
    /// Suite file (default: the embedded bench/suites/default.yaml)
    #[arg(long)]
    pub suite: Option<PathBuf>,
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
}

pub fn run(args: BenchArgs) -> Result<()> {
    let started = Instant::now();
    let suite = match &args.suite {
        Some(p) => Suite::load(p)?,
        None => Suite::default_suite()?,
    };
    let policies = PolicyKind::parse_list(&args.policies)?;
    anyhow::ensure!(!policies.is_empty(), "--policies: no policy given");
    let seed = args.seed.unwrap_or(suite.seed);
    let plan = suite.plan_with_warnings(seed)?;
    for w in &plan.warnings {
        eprintln!("warning: {w}");
    }
    let mut episodes = plan.episodes;
    anyhow::ensure!(
        !episodes.is_empty(),
        "{}: no episode left to run (see the warnings above)",
        suite.source_file()
    );
    if let Some(n) = args.limit {
        episodes.truncate(n);
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    eprintln!(
        "geosem bench: suite `{}` ({}), {} episodes x {} policies, seed {seed}, {jobs} jobs (planned in {:.1} s)",
        suite.name,
        suite.source_file(),
        episodes.len(),
        policies.len(),
        started.elapsed().as_secs_f64()
    );
    let bar = run::progress_bar((episodes.len() * policies.len()) as u64);
    let successes = AtomicUsize::new(0);
    let rows = run::run_suite(&episodes, &policies, jobs, &|row| {
        if row.success {
            successes.fetch_add(1, Ordering::Relaxed);
        }
        bar.set_message(format!("{} successes", successes.load(Ordering::Relaxed)));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let title = format!(
        "geosem bench: suite `{}`, {} episodes, seed {seed}",
        suite.name,
        episodes.len()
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
    write(
        "summary.svg",
        &report::svg(&title, &report::summarize(&rows)),
    )?;
    say!("{}", report::summary_table(&report::summarize(&rows)));
    say!(
        "wall time {wall:.1} s; wrote {0}/summary.md, {0}/episodes.csv, {0}/summary.svg",
        args.out.display()
    );
    // The tables count an errored run as a failure; a script must still
    // see that something broke.
    let errors: Vec<&run::EpisodeRow> = rows.iter().filter(|r| r.error.is_some()).collect();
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
