//! The SPARQL side of the policy: every `rules/queries/<name>.rq` fills the
//! Datalog input relation `<name>` with its rows, `?target` bound to the
//! target class. A query whose name or column count does not match a
//! relation of rules/policy.dl is refused when it is loaded, naming the file.

use crate::facts::KnowledgeRows;
use crate::policy::PolicyProgram;
use geosem_knowledge::{Knowledge, KnowledgeError, Location, QueryFile};
use std::path::Path;

const EMBEDDED: &[(&str, &str)] = &[
    (
        "rules/queries/located_at.rq",
        include_str!("../../rules/queries/located_at.rq"),
    ),
    (
        "rules/queries/object_size.rq",
        include_str!("../../rules/queries/object_size.rq"),
    ),
    (
        "rules/queries/obstacle_class.rq",
        include_str!("../../rules/queries/obstacle_class.rq"),
    ),
    (
        "rules/queries/passage_class.rq",
        include_str!("../../rules/queries/passage_class.rq"),
    ),
    (
        "rules/queries/rel.rq",
        include_str!("../../rules/queries/rel.rq"),
    ),
    (
        "rules/queries/restricted_class.rq",
        include_str!("../../rules/queries/restricted_class.rq"),
    ),
    (
        "rules/queries/restricted_zone.rq",
        include_str!("../../rules/queries/restricted_zone.rq"),
    ),
    (
        "rules/queries/target_class.rq",
        include_str!("../../rules/queries/target_class.rq"),
    ),
    (
        "rules/queries/target_zone.rq",
        include_str!("../../rules/queries/target_zone.rq"),
    ),
];

/// The loaded query files.
#[derive(Debug, Clone)]
pub struct QuerySet {
    queries: Vec<QueryFile>,
}

impl QuerySet {
    /// The query files of the checkout this binary was built from that
    /// differ from the embedded ones ([`geosem_knowledge::changed_on_disk`]).
    pub fn embedded_changed() -> Vec<String> {
        let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
        geosem_knowledge::changed_on_disk(root, EMBEDDED, "rules/queries", "rq")
    }

    /// The queries shipped in rules/queries/, embedded at build time.
    pub fn embedded() -> Result<Self, KnowledgeError> {
        let queries = EMBEDDED
            .iter()
            .map(|(path, text)| checked(QueryFile::parse(Path::new(path), text)?))
            .collect::<Result<_, _>>()?;
        Ok(QuerySet { queries })
    }

    /// Every `*.rq` of a directory.
    pub fn load_dir(dir: &Path) -> Result<Self, KnowledgeError> {
        let files = geosem_knowledge::files_with_extension(dir, "rq")?;
        let queries: Vec<QueryFile> = files
            .iter()
            .map(|f| checked(QueryFile::load(f)?))
            .collect::<Result<_, _>>()?;
        // A relation with no query stays empty and the policy runs on
        // nothing: every relation the shipped queries fill needs its file.
        let missing: Vec<String> = EMBEDDED
            .iter()
            .filter_map(|(path, _)| Path::new(path).file_name()?.to_str())
            .filter(|file| {
                !queries
                    .iter()
                    .any(|q| q.path.file_name() == Some(file.as_ref()))
            })
            .map(str::to_string)
            .collect();
        if !missing.is_empty() {
            return Err(KnowledgeError::Incomplete {
                location: Location::file(dir),
                missing: format!(
                    "no {} (each fills the relation of rules/policy.dl it is named after)",
                    missing.join(", ")
                ),
            });
        }
        Ok(QuerySet { queries })
    }

    pub fn queries(&self) -> &[QueryFile] {
        &self.queries
    }

    /// Run every query for `target`.
    pub fn rows_for(
        &self,
        knowledge: &Knowledge,
        target: &str,
    ) -> Result<KnowledgeRows, KnowledgeError> {
        let mut out = KnowledgeRows::new();
        for q in &self.queries {
            let rows = q.run(knowledge, &[("target", target)])?;
            out.insert(q.name.clone(), rows);
        }
        Ok(out)
    }
}

/// A query must feed a declared relation with as many columns as it projects.
fn checked(q: QueryFile) -> Result<QueryFile, KnowledgeError> {
    match PolicyProgram::RELATIONS.iter().find(|(n, _)| *n == q.name) {
        None => Err(KnowledgeError::Query {
            location: Location::file(&q.path),
            message: format!(
                "no relation `{}` in rules/policy.dl for this query to fill (the file name names the relation)",
                q.name
            ),
        }),
        Some((_, arity)) if *arity != q.variables.len() => Err(KnowledgeError::Query {
            location: Location::file(&q.path),
            message: format!(
                "relation `{}` has {arity} columns but the query selects {} (?{})",
                q.name,
                q.variables.len(),
                q.variables.join(" ?")
            ),
        }),
        Some(_) => Ok(q),
    }
}
