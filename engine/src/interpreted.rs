//! The rules file run by geosem-dl's interpreter instead of the program
//! compiled into this binary: what `geosem rules test` uses when
//! rules/policy.dl changed since the build (or on `--interpret`), so an
//! edit of the rules is tested without a rebuild. The file is checked
//! against the same contract the build checks it against
//! (engine/build_support/contract.rs), so it fails with the build's
//! messages; the engine's decisions always use the compiled program.

use crate::QuerySet;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

// `param_names` reads params.yaml's text; a run has the loaded names.
#[allow(dead_code)]
mod contract {
    include!("../build_support/contract.rs");

    /// The contract the build checks the rules against.
    pub(super) fn of_engine(queries: Vec<String>, params: Vec<String>) -> geosem_dl::Contract {
        contract(queries, params)
    }
}

/// A rules file that could not be interpreted.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RulesError {
    #[error("{path}: cannot read the rules: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file does not compile: the build's messages, `FILE:LINE:COL: ...`.
    #[error(transparent)]
    Compile(#[from] geosem_dl::CompileError),
}

/// A checked rules file, ready to evaluate facts
/// ([`crate::facts::evaluate_interpreted`]).
#[derive(Debug, Clone)]
pub struct InterpretedRules {
    program: geosem_dl::interp::Program,
}

impl InterpretedRules {
    /// Read and check the rules file `path` (`shown` names it in messages,
    /// `rules/policy.dl`), against the relations `queries` fill and the
    /// parameters `params` gives.
    pub fn load(
        path: &Path,
        shown: &str,
        queries: &QuerySet,
        params: &BTreeMap<String, f64>,
    ) -> Result<InterpretedRules, RulesError> {
        let source = std::fs::read_to_string(path).map_err(|source| RulesError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_source(shown, &source, queries, params)
    }

    /// [`InterpretedRules::load`] for rules given as text.
    pub fn from_source(
        shown: &str,
        source: &str,
        queries: &QuerySet,
        params: &BTreeMap<String, f64>,
    ) -> Result<InterpretedRules, RulesError> {
        let mut query_names: Vec<String> =
            queries.queries().iter().map(|q| q.name.clone()).collect();
        query_names.sort();
        query_names.dedup();
        let contract = contract::of_engine(query_names, params.keys().cloned().collect());
        let program = geosem_dl::interpret(shown, source, &contract)?;
        Ok(InterpretedRules { program })
    }

    /// The rule names of the `candidate` heads (`*`: any text), sorted.
    pub fn rules(&self) -> &[String] {
        self.program.rules()
    }

    /// Every relation with its arity, in the order of the file.
    pub fn relations(&self) -> Vec<(String, usize)> {
        self.program
            .relations()
            .iter()
            .map(|r| (r.name.clone(), r.columns.len()))
            .collect()
    }

    pub(crate) fn program(&self) -> &geosem_dl::interp::Program {
        &self.program
    }
}
