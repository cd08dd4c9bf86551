//! geosem-bench: the navigation benchmark of geosem (issue 4).
//!
//! A [`Suite`] (a YAML file; the default one is embedded) expands into
//! [`Episode`]s: a world (embedded, a file, or generated on the fly by
//! geosem-sim's generator), a target, a start pose, and the shortest lattice
//! path to a success pose. Every [`PolicyKind`] runs exactly these episodes in
//! the simulator's one loop ([`geosem_sim::drive`], through
//! [`run::run_policy`]), in parallel over threads
//! ([`run::run_suite`]), and [`report`] turns the rows into a Markdown
//! table, a CSV with one row per episode and an SVG plot.
//!
//! ```no_run
//! use geosem_bench::{report, run_suite, PolicyKind, Suite};
//! let suite = Suite::default_suite()?;
//! let episodes = suite.plan(suite.seed)?;
//! let rows = run_suite(&episodes, &[PolicyKind::Geosem, PolicyKind::Frontier], 2, &|_| {});
//! println!("{}", report::markdown("default suite", &rows));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod policy;
pub mod report;
mod run;
mod suite;

pub use policy::{
    flatten_probabilities, EgoView, EpisodeStart, FreeSpaceSource, FreeSpaceSourceError, Policy,
    PolicyError, PolicyKind, PROBABILITY_RELATIONS,
};
pub use run::{
    progress_bar, run_policy, run_suite, run_suite_with, EndReason, EpisodeRow, RunOptions,
};
pub use suite::{Episode, Plan, Suite, SuiteError, DEFAULT_SUITE_YAML, MAX_STARTS};
