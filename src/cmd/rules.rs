//! `geosem rules test [DIR]`: run the rule unit tests on YAML fixtures.

use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use geosem_engine::fixtures::{fixture_files, render_report, run_file, FixtureContext};
use std::path::PathBuf;

#[derive(Subcommand)]
pub(crate) enum RulesCmd {
    /// Run the fixture cases: one line per case; expected and actual side by side on failure
    Test(TestArgs),
}

#[derive(Args)]
pub(crate) struct TestArgs {
    /// A fixture file or a directory of them
    #[arg(default_value = "rules/tests")]
    pub dir: PathBuf,
    /// Ontology directory (default: the embedded ontology)
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// SPARQL query directory (default: the embedded rules/queries)
    #[arg(long)]
    pub queries: Option<PathBuf>,
    /// Parameters file (default: rules/params.yaml of the checkout, else
    /// the one built in); a case's `params:` overrides it
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Also list each rule with the cases where it won, fired without
    /// winning, or never fired; fail when a rule wins in no case
    #[arg(long)]
    pub coverage: bool,
}

pub(crate) fn run(cmd: RulesCmd) -> Result<()> {
    match cmd {
        RulesCmd::Test(args) => {
            super::refuse_stale_rules()?;
            super::warn_embedded_changed(args.ontology.is_none(), args.queries.is_none(), true);
            let params = super::load_params(args.params.as_deref())?;
            let ctx = FixtureContext {
                ontology_dir: args.ontology,
                queries_dir: args.queries,
                config: geosem_engine::EngineConfig::default().with_params(&params),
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
            let never_won: Vec<String> = if args.coverage {
                let cov =
                    geosem_engine::fixtures::coverage(geosem_engine::PolicyProgram::RULES, &all);
                put!("\n{}", geosem_engine::fixtures::render_coverage(&cov));
                cov.into_iter()
                    .filter(|c| c.won.is_empty())
                    .map(|c| c.rule)
                    .collect()
            } else {
                Vec::new()
            };
            if failed > 0 {
                bail!("{failed} rule test case(s) failed");
            }
            if !never_won.is_empty() {
                bail!(
                    "{} rule(s) win in no case: {} (write a case where each wins)",
                    never_won.len(),
                    never_won.join(", ")
                );
            }
            Ok(())
        }
    }
}
