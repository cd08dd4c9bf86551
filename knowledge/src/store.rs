//! The store: load Turtle files atomically (a file that fails to parse adds
//! nothing), run prepared queries and updates.
//!
//! A [`Knowledge`] is either the embedded oxigraph store or, built with
//! [`Knowledge::remote`], a SPARQL 1.1 endpoint: then queries
//! ([`QueryFile::run`], [`Knowledge::select`]) and updates
//! ([`Knowledge::update`], so online learning) go to the endpoint, and the
//! local store stays empty. Cloning a `Knowledge` shares its store (oxigraph's
//! store is a handle): what the engine learns through one clone, another clone
//! can save.
//!
//! oxigraph's in-memory store never frees a removed quad (it keeps every
//! version for its readers), and every online-learning update replaces
//! counters, so a long-running robot would see its store, and every scan of
//! the learned graph, grow without end. The store is therefore compacted
//! (copied live quads only into a fresh store, swapped in for every clone)
//! after [`COMPACT_EVERY`] updates.

use crate::classes;
use crate::endpoint::SparqlEndpoint;
use crate::error::{KnowledgeError, Location};
use crate::journal::{Degraded, Journal, JournalState, Journaled};
use crate::learned_file::{self, LearnedGraph, Saved};
use crate::learning::{self, Blend, RelationExplanation, SceneEvidence, Table};
use crate::query::QueryFile;
use crate::relation::Relation;
use oxigraph::io::{RdfFormat, RdfParser};
use oxigraph::model::{GraphName, Quad};
use oxigraph::sparql::SparqlEvaluator;
use oxigraph::store::Store;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError, RwLock};

/// Updates between two compactions of the embedded store.
pub const COMPACT_EVERY: usize = 256;

/// One loaded source file, kept for `explain` and error messages.
#[derive(Debug, Clone)]
pub struct SourceFile {
    pub path: PathBuf,
    pub triples: usize,
}

/// The store all clones of one [`Knowledge`] share. Writers hold the lock
/// shared (oxigraph orders their transactions); compaction holds it
/// exclusively, so no write goes into a store being replaced.
struct Shared {
    store: RwLock<Store>,
    updates: AtomicUsize,
    /// What was loaded from each learned file: a save adds only the
    /// evidence learned since (held for the whole save, so saves of one
    /// store never interleave).
    learned_loaded: Mutex<BTreeMap<PathBuf, LearnedGraph>>,
}

/// The knowledge store. Clones share the store.
#[derive(Clone)]
pub struct Knowledge {
    shared: Arc<Shared>,
    sources: Vec<SourceFile>,
    /// Queries and updates go here instead of `store` when set.
    remote: Option<SparqlEndpoint>,
    /// Where learning the endpoint did not take is kept.
    journal: Option<Arc<JournalState>>,
}

/// The ontology shipped with geosem, embedded so the binary runs anywhere.
const EMBEDDED: &[(&str, &str)] = &[
    ("ontology/core.ttl", include_str!("../../ontology/core.ttl")),
    (
        "ontology/office.ttl",
        include_str!("../../ontology/office.ttl"),
    ),
    (
        "ontology/household.ttl",
        include_str!("../../ontology/household.ttl"),
    ),
    (
        "ontology/procthor.ttl",
        include_str!("../../ontology/procthor.ttl"),
    ),
    (
        "ontology/sizes.ttl",
        include_str!("../../ontology/sizes.ttl"),
    ),
];

/// The names (relative to the checkout) of files of `dir` with extension
/// `ext` under `root` that are not the copies embedded as `embedded` (name,
/// text): changed, or new in the directory. Empty when `root/dir` is not
/// there (a binary away from its checkout). Unreadable files count as
/// changed.
pub fn changed_on_disk(
    root: &Path,
    embedded: &[(&str, &str)],
    dir: &str,
    ext: &str,
) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
        return Vec::new();
    };
    let mut changed = Vec::new();
    for (name, text) in embedded {
        match std::fs::read_to_string(root.join(name)) {
            Ok(now) if now == *text => {}
            _ => changed.push(name.to_string()),
        }
    }
    let mut added: Vec<String> = entries
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == ext))
        .map(|e| format!("{dir}/{}", e.file_name().to_string_lossy()))
        .filter(|name| !embedded.iter().any(|(n, _)| n == name))
        .collect();
    added.sort();
    changed.extend(added);
    changed
}

impl Knowledge {
    /// The ontology files of the checkout this binary was built from that
    /// differ from the embedded ontology ([`changed_on_disk`]).
    pub fn embedded_ontology_changed() -> Vec<String> {
        let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
        changed_on_disk(root, EMBEDDED, "ontology", "ttl")
    }

    /// An empty store.
    pub fn empty() -> Result<Self, KnowledgeError> {
        Ok(Knowledge {
            shared: Arc::new(Shared {
                store: RwLock::new(Store::new()?),
                updates: AtomicUsize::new(0),
                learned_loaded: Mutex::default(),
            }),
            sources: Vec::new(),
            remote: None,
            journal: None,
        })
    }

    /// The knowledge in a SPARQL 1.1 endpoint: queries and updates are sent
    /// there (nothing is sent yet). The ontology must already be in it.
    pub fn remote(endpoint: SparqlEndpoint) -> Result<Self, KnowledgeError> {
        let mut k = Knowledge::empty()?;
        k.remote = Some(endpoint);
        Ok(k)
    }

    /// Keep the learning updates the endpoint does not take in `journal`
    /// (a remote knowledge only; see [`crate::Journal`]). Clones made after
    /// this share the journal.
    pub fn with_journal(mut self, journal: Journal) -> Self {
        if let Some(endpoint) = &self.remote {
            self.journal = Some(JournalState::new(journal, endpoint.clone()));
        }
        self
    }

    /// Wait until the rows read from the endpoint so far are kept on disk
    /// (they are written in the background; see [`crate::Journal`]). `Err`
    /// says why the last write failed. Without a journal: `Ok` at once.
    pub fn flush_kept_rows(&self) -> Result<(), KnowledgeError> {
        match self.journal_state() {
            Some(state) => state.flush().map_err(KnowledgeError::KeptRows),
            None => Ok(()),
        }
    }

    /// The scenes this run kept in the journal because the endpoint failed.
    pub fn journaled(&self) -> Option<Journaled> {
        self.journal.as_ref().and_then(|j| j.journaled())
    }

    pub(crate) fn journal_state(&self) -> Option<&JournalState> {
        self.journal.as_deref()
    }

    /// Why and since when this run goes on without its server (see
    /// [`crate::Journal`]'s degraded mode); `None` while the endpoint takes
    /// every request, and always for the embedded store.
    pub fn degraded(&self) -> Option<Degraded> {
        self.journal.as_ref().and_then(|j| j.degraded())
    }

    /// Note that the endpoint could not be reached (`e`, e.g. from
    /// [`SparqlEndpoint::check_ontology`] or [`Journal::replay`]): with a
    /// journal the knowledge is degraded from now on and `true` is returned;
    /// `false` for any other error or without a journal (the caller fails).
    pub fn note_unreachable(&self, e: &KnowledgeError) -> bool {
        self.journal.as_ref().is_some_and(|j| j.note_unreachable(e))
    }

    /// Run the query `text` (columns `variables`, numbers at full precision)
    /// on `endpoint`; with a journal the rows are kept and, once the server
    /// is unreachable, answered from what was kept.
    pub(crate) fn read_remote(
        &self,
        endpoint: &SparqlEndpoint,
        text: &str,
        variables: &[String],
    ) -> Result<Vec<crate::Row>, KnowledgeError> {
        match self.journal_state() {
            Some(state) => state.read(endpoint, text, variables),
            None => endpoint.select_precise(text, variables).map(|t| t.rows),
        }
    }

    /// The endpoint, for a knowledge built with [`Knowledge::remote`].
    pub fn endpoint(&self) -> Option<&SparqlEndpoint> {
        self.remote.as_ref()
    }

    /// The embedded default ontology (`ontology/*.ttl` at build time).
    pub fn embedded() -> Result<Self, KnowledgeError> {
        let mut k = Knowledge::empty()?;
        for (name, text) in EMBEDDED {
            k.load_turtle(Path::new(name), text)?;
        }
        Ok(k)
    }

    /// Every `*.ttl` file of a directory, in name order. A directory with
    /// no Turtle file, or whose files declare no object class (nothing under
    /// `gs:Object`, as when core.ttl is left out), is an error: a robot
    /// would run on no knowledge at all.
    pub fn load_dir(dir: &Path) -> Result<Self, KnowledgeError> {
        let mut k = Knowledge::empty()?;
        let files = files_with_extension(dir, "ttl")?;
        let incomplete = |missing: &str| KnowledgeError::Incomplete {
            location: Location::file(dir),
            missing: missing.to_string(),
        };
        if files.is_empty() {
            return Err(incomplete("no *.ttl file in this ontology directory"));
        }
        for f in files {
            k.load_file(&f)?;
        }
        if k.object_classes()?.iter().all(|c| c == "Object") {
            return Err(incomplete(
                "no object class (nothing `rdfs:subClassOf gs:Object`; the ontology's core.ttl declares them)",
            ));
        }
        Ok(k)
    }

    /// Load one Turtle file into the default graph.
    pub fn load_file(&mut self, path: &Path) -> Result<(), KnowledgeError> {
        let text = std::fs::read_to_string(path).map_err(|source| KnowledgeError::Io {
            location: Location::file(path),
            source,
        })?;
        self.load_turtle(path, &text)
    }

    /// Parse `text` whole before inserting anything, so a syntax error leaves
    /// the store as it was.
    pub fn load_turtle(&mut self, path: &Path, text: &str) -> Result<(), KnowledgeError> {
        let quads = parse_turtle(path, text, GraphName::DefaultGraph)?;
        let n = quads.len();
        self.write(|s| s.extend(quads))?;
        self.sources.push(SourceFile {
            path: path.to_path_buf(),
            triples: n,
        });
        Ok(())
    }

    /// The underlying oxigraph store (a handle: cheap to clone). A handle
    /// kept across a compaction reads the store as it was.
    pub fn store(&self) -> Store {
        self.shared
            .store
            .read()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// What each learned file held when this store loaded it.
    pub(crate) fn learned_baselines(&self) -> MutexGuard<'_, BTreeMap<PathBuf, LearnedGraph>> {
        self.shared
            .learned_loaded
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    /// Change the store; counts as one update toward the next compaction.
    pub(crate) fn write<T>(
        &self,
        change: impl FnOnce(&Store) -> Result<T, oxigraph::store::StorageError>,
    ) -> Result<T, KnowledgeError> {
        let out = {
            let store = self
                .shared
                .store
                .read()
                .unwrap_or_else(PoisonError::into_inner);
            change(&store)?
        };
        self.updated()?;
        Ok(out)
    }

    fn updated(&self) -> Result<(), KnowledgeError> {
        if self.shared.updates.fetch_add(1, Ordering::Relaxed) + 1 >= COMPACT_EVERY {
            self.compact()?;
        }
        Ok(())
    }

    /// Copy the live quads into a fresh store and swap it in, dropping what
    /// removed quads oxigraph still holds. Done every [`COMPACT_EVERY`]
    /// updates; callable any time.
    pub fn compact(&self) -> Result<(), KnowledgeError> {
        let mut store = self
            .shared
            .store
            .write()
            .unwrap_or_else(PoisonError::into_inner);
        self.shared.updates.store(0, Ordering::Relaxed);
        let fresh = Store::new()?;
        let quads = store.iter().collect::<Result<Vec<Quad>, _>>()?;
        fresh.extend(quads)?;
        *store = fresh;
        Ok(())
    }

    pub fn sources(&self) -> &[SourceFile] {
        &self.sources
    }

    /// Local names of every class under `gs:Object` (the ones a detection
    /// may carry).
    pub fn object_classes(&self) -> Result<std::collections::HashSet<String>, KnowledgeError> {
        self.classes_under("gs:Object")
    }

    /// Local names of every class under `gs:Zone` (rooms and areas).
    pub fn zone_classes(&self) -> Result<std::collections::HashSet<String>, KnowledgeError> {
        self.classes_under("gs:Zone")
    }

    /// Local names of every class under `gs:Structure` (doors, walls,
    /// windows: found in every zone, so online learning leaves them out).
    pub fn structure_classes(&self) -> Result<std::collections::HashSet<String>, KnowledgeError> {
        self.classes_under("gs:Structure")
    }

    fn classes_under(
        &self,
        root: &str,
    ) -> Result<std::collections::HashSet<String>, KnowledgeError> {
        let q = QueryFile::parse(
            Path::new("<classes>"),
            &format!(
                "PREFIX gs: <https://geosem.dev/ontology#>\n\
                 PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>\n\
                 SELECT DISTINCT ?c WHERE {{ ?c rdfs:subClassOf* {root} }}"
            ),
        )?;
        Ok(q.run(self, &[])?
            .into_iter()
            .filter_map(|r| {
                r.into_iter()
                    .next()
                    .and_then(|v| v.as_str().map(str::to_string))
            })
            .collect())
    }

    /// Run any SELECT query and return a table.
    pub fn select(&self, origin: &Path, sparql: &str) -> Result<Table, KnowledgeError> {
        learning::select(self, origin, sparql)
    }

    /// `Ok` when `name` is an object class (a class under `gs:Object`, what a
    /// target or a detection may be); else [`KnowledgeError::UnknownClass`]
    /// with the nearest object classes.
    pub fn check_class(&self, name: &str) -> Result<(), KnowledgeError> {
        classes::check_in(name, &self.object_classes()?, "object class")
    }

    /// `Ok` when `name` is an object class or a zone class (either side of
    /// a relation, as `knowledge explain` takes them).
    pub fn check_object_or_zone(&self, name: &str) -> Result<(), KnowledgeError> {
        let mut known = self.object_classes()?;
        known.extend(self.zone_classes()?);
        classes::check_in(name, &known, "object or zone class")
    }

    /// Record one processed scene (Algorithm 1's `updateRelations`): the
    /// objects seen together, as (ontology class, detector confidence), and
    /// the zone the robot believes it is in. Updates the learned graph only.
    pub fn update_relations(
        &mut self,
        objects: &[(String, f32)],
        zone: Option<&str>,
    ) -> Result<(), KnowledgeError> {
        self.update_relations_batch(&[(objects.to_vec(), zone.map(str::to_string))])
    }

    /// [`Knowledge::update_relations`] for several scenes in one update, as
    /// if recorded in turn (a learner that fell behind catches up at once).
    /// With an endpoint and a journal ([`Knowledge::with_journal`]), an
    /// update the endpoint does not take is journaled and the error is
    /// [`KnowledgeError::Journaled`].
    pub fn update_relations_batch(
        &mut self,
        scenes: &[SceneEvidence],
    ) -> Result<(), KnowledgeError> {
        learning::update_relations_batch(self, scenes)
    }

    /// The blended belief in (relation, subject, object), see
    /// [`crate::blend`].
    pub fn blended(
        &self,
        relation: Relation,
        subject: &str,
        object: &str,
    ) -> Result<Blend, KnowledgeError> {
        learning::blended(self, relation, subject, object)
    }

    /// Prior statements, learned evidence and blended probability for every
    /// relation between `object` and `target` (both directions).
    pub fn explain(
        &self,
        object: &str,
        target: &str,
    ) -> Result<RelationExplanation, KnowledgeError> {
        learning::explain(self, object, target)
    }

    /// Drop everything learned (the prior stays).
    pub fn reset_learned(&mut self) -> Result<(), KnowledgeError> {
        learning::reset_learned(self)
    }

    /// The learned graph as N-Triples, with the end marker.
    pub fn learned_ntriples(&self) -> Result<String, KnowledgeError> {
        Ok(learning::learned_snapshot(self)?.to_text())
    }

    /// Save the learned graph to `path` without losing what another run
    /// saved there meanwhile (see `learned_file.rs`): under the file's
    /// lock, what is on disk now plus this store's evidence since it loaded
    /// `path`, written atomically. A store that did not load `path` replaces
    /// it.
    pub fn save_learned(&self, path: &Path) -> Result<Saved, KnowledgeError> {
        learning::save_learned(self, path)
    }

    /// Fail before an episode, not after it, if `path` cannot be saved
    /// (see `learned_file.rs`).
    pub fn check_learned_writable(&self, path: &Path) -> Result<(), KnowledgeError> {
        learned_file::check_writable(path)
    }

    /// Replace the learned graph with the one saved in `path`. A missing file
    /// is no error (nothing learned yet: returns `Ok(false)`). A damaged file
    /// gives a located error and leaves the store as it was. What was loaded
    /// is remembered, so [`Knowledge::save_learned`] adds to `path` only what
    /// is learned after this.
    pub fn load_learned(&mut self, path: &Path) -> Result<bool, KnowledgeError> {
        learning::load_learned(self, path)
    }

    /// Run a SPARQL UPDATE (used by online learning).
    pub fn update(&self, origin: &Path, sparql: &str) -> Result<(), KnowledgeError> {
        if let Some(endpoint) = &self.remote {
            return endpoint.update(sparql);
        }
        let prepared = SparqlEvaluator::new()
            .parse_update(sparql)
            .map_err(|e| crate::query::syntax_error(origin, e))?;
        {
            let store = self
                .shared
                .store
                .read()
                .unwrap_or_else(PoisonError::into_inner);
            prepared
                .on_store(&store)
                .execute()
                .map_err(|e| KnowledgeError::UpdateEvaluation {
                    location: Location::file(origin),
                    source: Box::new(e),
                })?;
        }
        self.updated()
    }
}

/// Parse Turtle into quads of `graph`; errors carry the 1-based line and column.
pub(crate) fn parse_turtle(
    path: &Path,
    text: &str,
    graph: GraphName,
) -> Result<Vec<Quad>, KnowledgeError> {
    let parser = RdfParser::from_format(RdfFormat::Turtle)
        .with_default_graph(graph)
        .for_slice(text.as_bytes());
    let mut quads = Vec::new();
    for q in parser {
        match q {
            Ok(q) => quads.push(q),
            Err(e) => {
                // Parsing a slice can only fail on syntax: the error is an
                // `RdfSyntaxError` with a 0-based position range.
                let location = match e.location() {
                    Some(r) => Location::at(path, r.start.line + 1, r.start.column + 1),
                    None => Location::file(path),
                };
                return Err(KnowledgeError::Turtle {
                    location,
                    source: Box::new(e),
                });
            }
        }
    }
    Ok(quads)
}

/// The files of `dir` whose extension is `ext`, sorted by path: the
/// ontology's `*.ttl` and the queries' `*.rq` are read in this order.
pub fn files_with_extension(dir: &Path, ext: &str) -> Result<Vec<PathBuf>, KnowledgeError> {
    let entries = std::fs::read_dir(dir).map_err(|source| KnowledgeError::Io {
        location: Location::file(dir),
        source,
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    files.sort();
    Ok(files)
}
