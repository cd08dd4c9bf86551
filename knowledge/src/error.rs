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
    #[error("{location}: Turtle syntax error: {message}")]
    Turtle { location: Location, message: String },
    #[error("{location}: SPARQL syntax error: {message}")]
    Sparql { location: Location, message: String },
    #[error("{location}: {message}")]
    Query { location: Location, message: String },
    #[error("{location}: query failed: {message}")]
    Evaluation { location: Location, message: String },
    #[error("knowledge store: {0}")]
    Store(String),
    /// A JSON input file (ProcTHOR, Visual Genome) that does not parse.
    #[error("{location}: JSON error: {message}")]
    Json { location: Location, message: String },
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
    /// degraded ([`crate::journal`]) instead of failing.
    #[error("SPARQL endpoint {url}: {message}")]
    Unreachable { url: String, message: String },
    /// An endpoint URL refused before anything was sent (not loopback, not http://).
    #[error(transparent)]
    Reach(#[from] crate::reach::ReachError),
    /// Learning a SPARQL endpoint did not take, kept in the journal for the
    /// next run (see [`crate::journal`]).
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
