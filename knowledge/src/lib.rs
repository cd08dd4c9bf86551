//! geosem-knowledge: what the robot knows about objects, zones and their
//! relations, as OWL/Turtle in an in-memory oxigraph store.
//!
//! The ontology files (`ontology/*.ttl`) are loaded into the default graph.
//! SPARQL query files (`rules/queries/*.rq`) read the store; the engine binds
//! `?target` and turns each result row into a fact of the policy. oxigraph
//! does no inference: queries walk the class hierarchy with
//! `rdfs:subClassOf*` property paths.

pub mod classes;
mod endpoint;
mod error;
mod journal;
mod learned_file;
mod learning;
pub mod procthor;
mod query;
mod reach;
mod relation;
mod store;
pub mod visual_genome;

pub use endpoint::{SparqlEndpoint, DEFAULT_TIMEOUT, PRIOR_GRAPH};
pub use error::{KnowledgeError, Location};
pub use journal::{Degraded, Journal, Journaled};
pub use learned_file::{Moved, Saved};
pub use learning::{
    blend, default_learned_path, robot_graph, Blend, PriorStatement, RelationExplanation,
    SceneEvidence, Table, LEARNED_GRAPH, PRIOR_WEIGHT, SCENES_QUERY,
};
pub use query::{QueryFile, Row, Value};
pub use reach::{Reach, ReachError};
pub use relation::{Relation, Statement};
pub use store::{changed_on_disk, files_with_extension, Knowledge, SourceFile, COMPACT_EVERY};

/// The geosem ontology namespace.
pub const GS: &str = "https://geosem.dev/ontology#";

/// The IRI of a class or property local name in the geosem namespace.
pub fn gs(local: &str) -> String {
    format!("{GS}{local}")
}

/// The local name of an IRI in the geosem namespace, or the IRI itself.
pub fn local_name(iri: &str) -> &str {
    iri.strip_prefix(GS).unwrap_or(iri)
}

/// The shared data directory: `$GEOSEM_SHARED`, else `../shared` next to the
/// repository this crate was built from, else `../shared` from the current
/// directory.
pub fn shared_dir() -> std::path::PathBuf {
    if let Some(dir) = std::env::var_os("GEOSEM_SHARED") {
        return dir.into();
    }
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let beside_repo = repo.join("..").join("shared");
    if beside_repo.is_dir() {
        return beside_repo;
    }
    std::path::PathBuf::from("../shared")
}
