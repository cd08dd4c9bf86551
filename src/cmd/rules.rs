//! `geosem rules test [DIR]`: run the rule unit tests on YAML fixtures.
//! The fast loop: when rules/policy.dl changed since this binary was built
//! (or on `--interpret`), the cases run on the file as it is now, by
//! geosem-dl's interpreter, without a rebuild.

use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use geosem_engine::fixtures::{fixture_files, render_report, run_file, FixtureContext};
use geosem_engine::InterpretedRules;
use geosem_engine::QuerySet;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
    /// Interpret rules/policy.dl instead of running the rules compiled
    /// into this binary (the default when the file changed since the build)
    #[arg(long)]
    pub interpret: bool,
}

pub(crate) fn run(cmd: RulesCmd) -> Result<()> {
    match cmd {
        RulesCmd::Test(args) => {
            super::warn_embedded_changed(args.ontology.is_none(), args.queries.is_none(), true);
            let params = super::load_params(args.params.as_deref())?;
            let config = geosem_engine::EngineConfig::default().with_params(&params);
            let rules = interpreted_rules(args.interpret, args.queries.as_deref(), &config.params)?;
            let rule_names: Vec<String> = match &rules {
                Some(r) => r.rules().to_vec(),
                None => geosem_engine::PolicyProgram::RULES
                    .iter()
                    .map(|r| r.to_string())
                    .collect(),
            };
            let ctx = FixtureContext {
                ontology_dir: args.ontology,
                queries_dir: args.queries,
                config,
                rules,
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
                let names: Vec<&str> = rule_names.iter().map(String::as_str).collect();
                let cov = geosem_engine::fixtures::coverage(&names, &all);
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

/// The rules file to interpret, when the command interprets one: on
/// `--interpret`, or when the file changed since this binary was built from
/// it (said on stderr). None: the compiled rules are the file's.
fn interpreted_rules(
    forced: bool,
    queries_dir: Option<&Path>,
    params: &BTreeMap<String, f64>,
) -> Result<Option<InterpretedRules>> {
    let stale = geosem_engine::stale_rules();
    if !forced && stale.is_none() {
        return Ok(None);
    }
    let path = geosem_engine::rules_built_from();
    let shown = shown(path);
    if stale.is_some() {
        eprintln!(
            "{shown} changed since this build: interpreting it (geosem run still needs a rebuild)"
        );
    }
    let queries = match queries_dir {
        Some(d) => QuerySet::load_dir(d)?,
        None => QuerySet::embedded()?,
    };
    // A compile error reads as the build would report it: FILE:LINE:COL: ...
    let rules = InterpretedRules::load(path, &shown, &queries, params)?;
    Ok(Some(rules))
}

/// `rules/policy.dl` for the checkout's rules file, as the build names it.
fn shown(path: &Path) -> String {
    let mut tail = path.iter().rev().take(2).collect::<Vec<_>>();
    tail.reverse();
    let tail: PathBuf = tail.into_iter().collect();
    if tail == Path::new("rules/policy.dl") {
        tail.display().to_string()
    } else {
        path.display().to_string()
    }
}
