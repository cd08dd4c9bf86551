//! `geosem rules test [DIR]`: run the rule unit tests on YAML fixtures.

use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use geosem_engine::fixtures::{fixture_files, render_report, run_file, FixtureContext};
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum RulesCmd {
    /// Run the fixture cases: one line per case; expected and actual side by side on failure
    Test(TestArgs),
}

#[derive(Args)]
pub struct TestArgs {
    /// A fixture file or a directory of them
    #[arg(default_value = "rules/tests")]
    pub dir: PathBuf,
    /// Ontology directory (default: the embedded ontology)
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// SPARQL query directory (default: the embedded rules/queries)
    #[arg(long)]
    pub queries: Option<PathBuf>,
}

pub fn run(cmd: RulesCmd) -> Result<()> {
    match cmd {
        RulesCmd::Test(args) => {
            super::refuse_stale_rules()?;
            super::warn_embedded_changed(args.ontology.is_none(), args.queries.is_none(), true);
            let ctx = FixtureContext {
                ontology_dir: args.ontology,
                queries_dir: args.queries,
                ..FixtureContext::default()
            };
            let mut all = Vec::new();
            let files = fixture_files(&args.dir)?;
            if files.is_empty() {
                bail!("{}: no *.yaml fixture files", args.dir.display());
            }
            for f in files {
                all.extend(run_file(&f, &ctx)?);
            }
            put!("{}", render_report(&all));
            let failed = all.iter().filter(|r| !r.passed()).count();
            if failed > 0 {
                bail!("{failed} rule test case(s) failed");
            }
            Ok(())
        }
    }
}
