//! Errors of the knowledge store, each naming the file and, where the parser
//! gives it, the line and column.

use std::fmt;
use std::path::PathBuf;

/// A place in a source file: 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: PathBuf,
    pub line: Option<u64>,
    pub column: Option<u64>,
}

impl Location {
    pub fn file(file: impl Into<PathBuf>) -> Self {
        Location {
            file: file.into(),
            line: None,
            column: None,
        }
    }
    pub fn at(file: impl Into<PathBuf>, line: u64, column: u64) -> Self {
        Location {
            file: file.into(),
            line: Some(line),
            column: Some(column),
        }
    }
}

impl KnowledgeError {
    /// The endpoint could not be reached or did not answer in time
    /// ([`KnowledgeError::Unreachable`]), as opposed to answering wrongly.
    pub fn is_unreachable(&self) -> bool {
        matches!(self, KnowledgeError::Unreachable { .. })
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(col) = self.column {
                write!(f, ":{col}")?;
            }
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum KnowledgeError {
    #[error("{location}: cannot read: {source}")]
    Io {
        location: Location,
        #[source]
        source: std::io::Error,
    },
    #[error("{location}: cannot write: {source}")]
    Write {
        location: Location,
        #[source]
        source: std::io::Error,
    },
    /// The advisory lock that serialises writers of a learned file.
    #[error("{location}: cannot lock: {source}")]
    Lock {
        location: Location,
        #[source]
        source: std::io::Error,
    },
    #[error("{location}: Turtle syntax error: {source}")]
    Turtle {
        location: Location,
        #[source]
        source: Box<oxigraph::io::RdfSyntaxError>,
    },
    #[error("{location}: SPARQL syntax error: {source}")]
    Sparql {
        location: Location,
        #[source]
        source: oxigraph::sparql::SparqlSyntaxError,
    },
    #[error("{location}: {message}")]
    Query { location: Location, message: String },
    /// A query the embedded store could not evaluate.
    #[error("{location}: query failed: {source}")]
    Evaluation {
        location: Location,
        #[source]
        source: oxigraph::sparql::QueryEvaluationError,
    },
    /// An update the embedded store could not apply.
    #[error("{location}: query failed: {source}")]
    UpdateEvaluation {
        location: Location,
        #[source]
        source: Box<oxigraph::sparql::UpdateEvaluationError>,
    },
    /// A query file sent to an endpoint that failed or answered wrongly
    /// (not [`KnowledgeError::Unreachable`]: that stays itself, so a run
    /// with a journal goes on degraded).
    #[error("{location}: query failed: {source}")]
    RemoteQuery {
        location: Location,
        #[source]
        source: Box<KnowledgeError>,
    },
    /// The embedded oxigraph store failed.
    #[error("knowledge store: {0}")]
    Store(#[from] oxigraph::store::StorageError),
    /// A journal entry or the kept rows could not be written as JSON;
    /// `what` says which.
    #[error("knowledge store: {what}: {source}")]
    Encode {
        what: &'static str,
        #[source]
        source: serde_json::Error,
    },
    /// The last background write of the rows kept for a degraded run
    /// failed ([`crate::Knowledge::flush_kept_rows`]).
    #[error("knowledge store: {0}")]
    KeptRows(#[source] std::sync::Arc<KnowledgeError>),
    /// An update the engine's background learner could not make (the
    /// first one since the last flush).
    #[error("knowledge store: updateRelations: {0}")]
    Learning(#[source] Box<KnowledgeError>),
    /// The engine's background learner has no thread to run on.
    #[error("knowledge store: the learning worker could not be started")]
    LearnerNotStarted,
    /// The engine's background learner ended before it answered.
    #[error("knowledge store: the learning worker stopped")]
    LearnerStopped,
    /// A JSON input file (ProcTHOR, Visual Genome) that does not parse.
    #[error("{location}: JSON error: {message}")]
    Json { location: Location, message: String },
    /// A file that is not JSON (or not the JSON expected); `hint` says
    /// which file it is and what to do.
    #[error("{location}: JSON error: {source}{hint}")]
    JsonSyntax {
        location: Location,
        #[source]
        source: serde_json::Error,
        hint: &'static str,
    },
    /// A YAML file that is not the YAML expected; `field` names what it
    /// should hold.
    #[error("{location}: {field}: {source}")]
    Yaml {
        location: Location,
        field: String,
        #[source]
        source: Box<serde_saphyr::Error>,
    },
    /// A journal entry whose scenes make no valid update.
    #[error("{location}: scenes: {source}")]
    JournalScenes {
        location: Location,
        #[source]
        source: Box<KnowledgeError>,
    },
    /// Input that parses but holds a value geosem cannot use; `field` names it.
    #[error("{location}: {field}: {message}")]
    Data {
        location: Location,
        field: String,
        message: String,
    },
    /// The learned-graph file exists but is not a complete geosem learned graph
    /// (truncated, or not written by geosem). Start with `--ignore-learned` to
    /// run on the prior only, or `geosem knowledge reset` to drop it.
    #[error("{location}: learned knowledge file is damaged: {message} (run with --ignore-learned to use the prior only, or `geosem knowledge reset`)")]
    Learned { location: Location, message: String },
    /// A SPARQL 1.1 Protocol endpoint that failed or answered something unexpected.
    #[error("SPARQL endpoint {url}: {message}")]
    Endpoint { url: String, message: String },
    /// A SPARQL endpoint that could not be reached or did not answer in
    /// time: connection refused or cut, no answer within the request
    /// timeout, or a gateway's 502/503/504. A run with a journal then runs
    /// degraded ([`crate::Journal`]) instead of failing.
    #[error("SPARQL endpoint {url}: {message}")]
    Unreachable { url: String, message: String },
    /// An endpoint URL refused before anything was sent (not loopback, not http://).
    #[error(transparent)]
    Reach(#[from] crate::reach::ReachError),
    /// Learning a SPARQL endpoint did not take, kept in the journal for the
    /// next run (see [`crate::Journal`]).
    #[error("SPARQL endpoint {url}: {scenes} scene update(s) not sent ({cause}); kept in {}, replayed by the next run with this endpoint", journal.display())]
    Journaled {
        url: String,
        journal: PathBuf,
        scenes: usize,
        cause: String,
    },
    /// A class or zone name that is not a valid geosem local name.
    #[error(
        "{name:?} is not a valid class name (letters, digits and `_`, starting with a letter)"
    )]
    Name { name: String },
    /// A directory without what geosem needs from it (an ontology with no
    /// Turtle file or no object classes, a query directory missing the query
    /// of a relation); `missing` says what.
    #[error("{location}: incomplete: {missing}")]
    Incomplete { location: Location, missing: String },
    /// A valid name that the knowledge has no class of (a misspelt target);
    /// `suggestions` are the nearest known names, nearest first.
    #[error("{}", crate::classes::unknown_class_message(name, what, suggestions))]
    UnknownClass {
        name: String,
        /// What was expected: "object class", "object or zone class".
        what: String,
        suggestions: Vec<String>,
    },
}

#[cfg(test)]
mod tests {
    use super::KnowledgeError;
    use crate::{Knowledge, QueryFile};
    use std::error::Error as _;
    use std::path::Path;

    #[test]
    fn a_turtle_syntax_error_keeps_the_parsers_error_and_says_where() {
        let mut k = Knowledge::empty().unwrap();
        let e = k
            .load_turtle(
                Path::new("bad.ttl"),
                "@prefix gs: <https://geosem.dev/ontology#> .\ngs:a gs:b",
            )
            .unwrap_err();
        let KnowledgeError::Turtle { location, source } = &e else {
            panic!("not a Turtle error: {e:?}");
        };
        assert_eq!(location.line, Some(2), "{e}");
        assert_eq!(
            e.to_string(),
            format!("{location}: Turtle syntax error: {source}")
        );
        assert!(e.source().is_some(), "{e}");
    }

    #[test]
    fn a_sparql_syntax_error_keeps_the_parsers_error_and_says_where() {
        let e = QueryFile::parse(Path::new("q.rq"), "SELECT ?x WHERE {\n  ?x ?y\n").unwrap_err();
        let KnowledgeError::Sparql { location, source } = &e else {
            panic!("not a SPARQL syntax error: {e:?}");
        };
        assert!(location.line.is_some(), "{e}");
        assert_eq!(
            e.to_string(),
            format!("{location}: SPARQL syntax error: {source}")
        );
    }

    #[test]
    fn a_failed_update_keeps_the_stores_error() {
        let k = Knowledge::empty().unwrap();
        let create = "CREATE GRAPH <https://geosem.dev/graph/x>";
        k.update(Path::new("<test>"), create).unwrap();
        let e = k.update(Path::new("<test>"), create).unwrap_err();
        assert!(
            matches!(e, KnowledgeError::UpdateEvaluation { .. }),
            "{e:?}"
        );
        let source = e.source().expect("the store's error").to_string();
        assert_eq!(e.to_string(), format!("<test>: query failed: {source}"));
    }

    #[test]
    fn a_learner_error_keeps_the_update_error_it_reports() {
        let cause = KnowledgeError::Name {
            name: "9lives".into(),
        };
        let said = cause.to_string();
        let e = KnowledgeError::Learning(Box::new(cause));
        assert_eq!(
            e.to_string(),
            format!("knowledge store: updateRelations: {said}")
        );
        // A program can match on the cause, not only read it.
        let KnowledgeError::Learning(inner) = &e else {
            unreachable!()
        };
        assert!(matches!(**inner, KnowledgeError::Name { .. }), "{inner:?}");
        assert_eq!(e.source().map(|s| s.to_string()), Some(said));
    }
}
