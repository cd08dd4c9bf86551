//! The learned-graph file on disk: read and checked, merged and written so
//! that nothing learned is lost.
//!
//! - **One writer at a time.** Every save holds an advisory lock (`flock`,
//!   std's [`std::fs::File::lock`]) on a lock file beside the learned file,
//!   `.NAME.lock`. The lock is not on the learned file itself: a save renames
//!   a new file over it, and a lock held on the old inode would not exclude a
//!   writer that opened the new one. The lock file is never removed, for the
//!   same reason.
//! - **The second writer merges.** A store remembers the counts it loaded
//!   from a file (the baseline). Saving, under the lock, it
//!   reads what is on disk now and adds only its own new evidence, the delta
//!   since it loaded: `disk + (mine - loaded)` per counter. Counters nobody
//!   else changed are written as this store holds them, so a lone writer's
//!   file is exactly its store. A store that never loaded the file has no
//!   baseline and replaces it.
//! - **Atomic, and no litter.** The new file is written to `.NAME.tmp.PID`,
//!   fsynced and renamed over the target, and the directory is fsynced; a
//!   failed write removes its temporary file. Temporary files left by killed
//!   runs are removed by the next save: under the lock no other save is
//!   writing one, and a file whose process is still alive is spared unless
//!   it is older than [`STALE_AFTER`].
//! - **Counts are checked when read**: each `gs:count` is a finite,
//!   non-negative number, one per node, and the counters agree with each
//!   other (a pair is never seen more often than either of its objects, an
//!   object never more often than there were scenes, ...). An error names
//!   the file and line.
//! - **To a server and back.** [`crate::SparqlEndpoint::push_learned`]
//!   makes a file a robot's graph on a shared server (`geosem knowledge push
//!   --learned`), [`crate::SparqlEndpoint::pull_learned`] writes the sum over
//!   a server's learned graphs as a file (`geosem knowledge pull`).

use crate::error::{KnowledgeError, Location};
use crate::learning::{literal_value, LEARNED_GRAPH, LEARNED_NODE};
use crate::query::Value;
use oxigraph::io::{RdfFormat, RdfParser};
use oxigraph::model::{GraphName, Literal, NamedNode, Quad, Term};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The line that ends every learned file, followed by `N triples`.
pub(crate) const END_MARKER: &str = "# end of geosem learned graph: ";
const HEADER: &str = "# geosem learned graph <https://geosem.dev/graph/learned> (N-Triples).\n# Written by geosem after each episode; `geosem knowledge reset` drops it.\n";
const COUNT: &str = "<https://geosem.dev/ontology#count>";
/// A temporary file whose process still runs is removed once it is older
/// than this (its PID was reused, or a writer without the lock hung).
pub(crate) const STALE_AFTER: Duration = Duration::from_secs(600);
/// Slack for comparing counters summed in a different order.
const TOLERANCE: f64 = 1e-6;

/// One counter of the learned graph.
#[derive(Debug, Clone, PartialEq)]
struct Count {
    value: f64,
    /// The literal as written (N-Triples), kept so an unchanged counter is
    /// written back byte for byte.
    literal: String,
    /// 1-based line in the file it was read from (0: not from a file).
    line: u64,
}

/// The learned graph as lines: every triple but the counters, and each
/// node's counter.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct LearnedGraph {
    /// N-Triples lines of everything but `gs:count`.
    facts: BTreeSet<String>,
    /// Node (N-Triples form of the subject) -> its counter.
    counts: BTreeMap<String, Count>,
}

/// What a save did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Saved {
    pub path: PathBuf,
    /// Scenes another writer saved to the file after this store loaded it,
    /// now merged in (0 when nobody else wrote).
    pub merged_scenes: f64,
}

impl LearnedGraph {
    /// The learned graph of a store's quads (those of [`LEARNED_GRAPH`]).
    pub(crate) fn from_quads<'a>(
        quads: impl IntoIterator<Item = &'a Quad>,
    ) -> Result<Self, KnowledgeError> {
        let mut g = LearnedGraph::default();
        for q in quads {
            g.add(q, 0, Path::new("<learned graph>"))?;
        }
        Ok(g)
    }

    fn add(&mut self, q: &Quad, line: u64, path: &Path) -> Result<(), KnowledgeError> {
        let subject = q.subject.to_string();
        let predicate = q.predicate.to_string();
        let object = q.object.to_string();
        if predicate != COUNT {
            self.facts
                .insert(format!("{subject} {predicate} {object} ."));
            return Ok(());
        }
        let at = |message: String| KnowledgeError::Learned {
            location: Location::at(path, line.max(1), 1),
            message,
        };
        let value = match &q.object {
            Term::Literal(l) => match literal_value(l.value(), l.datatype().as_str()) {
                Value::Number(n) => n,
                _ => {
                    return Err(at(format!(
                        "the count of {subject} is not a number: {object}"
                    )))
                }
            },
            _ => {
                return Err(at(format!(
                    "the count of {subject} is not a number: {object}"
                )))
            }
        };
        if !value.is_finite() || value < 0.0 {
            return Err(at(format!(
                "the count of {subject} is {value}: a count is a finite number >= 0"
            )));
        }
        if let Some(first) = self.counts.get(&subject) {
            return Err(at(format!(
                "a second count for {subject} (the first is on line {})",
                first.line
            )));
        }
        self.counts.insert(
            subject,
            Count {
                value,
                literal: object,
                line,
            },
        );
        Ok(())
    }

    /// Parse a learned file fully (end marker, one triple per line, counts
    /// checked); returns its quads too, for loading.
    pub(crate) fn parse(path: &Path, text: &str) -> Result<(Vec<Quad>, Self), KnowledgeError> {
        let lines: Vec<&str> = text.lines().collect();
        let n_lines = lines.len() as u64;
        let damaged = |line: u64, message: String| KnowledgeError::Learned {
            location: Location::at(path, line.max(1), 1),
            message,
        };
        if !text.ends_with('\n') {
            return Err(damaged(
                n_lines,
                "the last line is incomplete (truncated file)".into(),
            ));
        }
        let Some(last) = lines.last() else {
            return Err(damaged(1, "the file is empty".into()));
        };
        let Some(count) = last
            .strip_prefix(END_MARKER)
            .and_then(|r| r.strip_suffix(" triples"))
            .and_then(|n| n.parse::<usize>().ok())
        else {
            return Err(damaged(
                n_lines,
                format!("no end marker `{END_MARKER}N triples` on the last line (truncated or not written by geosem)"),
            ));
        };
        let graph = GraphName::NamedNode(NamedNode::new_unchecked(LEARNED_GRAPH));
        let mut quads = Vec::new();
        let mut g = LearnedGraph::default();
        for (i, line) in lines.iter().enumerate() {
            let number = i as u64 + 1;
            let trimmed = line.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                continue;
            }
            // N-Triples holds one triple per line: parsing line by line
            // gives every triple, and so every count, its line number.
            for q in RdfParser::from_format(RdfFormat::NTriples)
                .with_default_graph(graph.clone())
                .for_slice(line.as_bytes())
            {
                match q {
                    Ok(q) => {
                        g.add(&q, number, path)?;
                        quads.push(q);
                    }
                    Err(e) => {
                        let column = e.location().map_or(1, |r| r.start.column + 1);
                        return Err(KnowledgeError::Learned {
                            location: Location::at(path, number, column),
                            message: e.to_string(),
                        });
                    }
                }
            }
        }
        if quads.len() != count {
            return Err(damaged(
                n_lines,
                format!(
                    "the end marker says {count} triples, the file holds {}",
                    quads.len()
                ),
            ));
        }
        g.check_consistent(path)?;
        Ok((quads, g))
    }

    /// The counter of a learned node (`scenes`, `seen/Cup`, ...), 0 if none.
    fn count_of(&self, node: &str) -> (f64, u64) {
        self.counts
            .get(&format!("<{LEARNED_NODE}{node}>"))
            .map_or((0.0, 0), |c| (c.value, c.line))
    }

    /// Scenes processed.
    pub(crate) fn scenes(&self) -> f64 {
        self.count_of("scenes").0
    }

    /// Counters that bound each other (see the module docs of
    /// [`crate::learning`]): every scene adds at most 1 to a sighting or a
    /// pair and exactly 1 to its zone and to the scene count.
    fn check_consistent(&self, path: &Path) -> Result<(), KnowledgeError> {
        for (node, c) in &self.counts {
            let Some(key) = node
                .strip_prefix('<')
                .and_then(|n| n.strip_suffix('>'))
                .and_then(|n| n.strip_prefix(LEARNED_NODE))
            else {
                continue;
            };
            let parts: Vec<&str> = key.split('/').collect();
            let bounds: Vec<(String, String)> = match parts.as_slice() {
                ["seen", a] => vec![("scenes".into(), format!("the sightings of {a}"))],
                ["zone", z] => vec![("scenes".into(), format!("the visits to {z}"))],
                ["CoLocatedWith", a, b] => vec![
                    (format!("seen/{a}"), format!("CoLocatedWith({a}, {b})")),
                    (format!("seen/{b}"), format!("CoLocatedWith({a}, {b})")),
                ],
                ["LocatedAt", a, z] => vec![
                    (format!("seen/{a}"), format!("LocatedAt({a}, {z})")),
                    (format!("zone/{z}"), format!("LocatedAt({a}, {z})")),
                ],
                _ => Vec::new(),
            };
            for (bound, what) in bounds {
                let (limit, limit_line) = self.count_of(&bound);
                if c.value > limit + TOLERANCE * (1.0 + limit) {
                    let limit_at = if limit_line > 0 {
                        format!(" (line {limit_line})")
                    } else {
                        " (no such node)".into()
                    };
                    return Err(KnowledgeError::Learned {
                        location: Location::at(path, c.line.max(1), 1),
                        message: format!(
                            "inconsistent counts: {what} is counted {} times, more than <{LEARNED_NODE}{bound}> = {limit}{limit_at}",
                            c.value
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// The file's text: header, sorted triples, end marker.
    pub(crate) fn to_text(&self) -> String {
        let mut lines: BTreeSet<String> = self.facts.clone();
        for (node, c) in &self.counts {
            lines.insert(format!("{node} {COUNT} {} .", c.literal));
        }
        let mut out = String::from(HEADER);
        for l in &lines {
            out.push_str(l);
            out.push('\n');
        }
        let _ = writeln!(out, "{END_MARKER}{} triples", lines.len());
        out
    }

    /// What to write when `self` (the disk now) gets `mine`'s evidence
    /// beyond `loaded` (what `mine` started from).
    pub(crate) fn merged(&self, loaded: &LearnedGraph, mine: &LearnedGraph) -> LearnedGraph {
        let mut out = LearnedGraph {
            facts: self.facts.union(&mine.facts).cloned().collect(),
            counts: BTreeMap::new(),
        };
        let nodes: BTreeSet<&String> = self.counts.keys().chain(mine.counts.keys()).collect();
        for node in nodes {
            let (d, b, m) = (
                self.counts.get(node),
                loaded.counts.get(node),
                mine.counts.get(node),
            );
            let value = |c: Option<&Count>| c.map_or(0.0, |c| c.value);
            let same = |x: Option<&Count>, y: Option<&Count>| value(x) == value(y);
            let c = if same(m, b) {
                // Not changed here: the disk's, if it has it.
                d.cloned()
            } else if same(d, b) {
                // Not changed by anyone else: exactly this store's.
                m.cloned()
            } else {
                let v = (value(d) + value(m) - value(b)).max(0.0);
                Some(Count {
                    value: v,
                    literal: Literal::from(v).to_string(),
                    line: 0,
                })
            };
            if let Some(c) = c {
                out.counts.insert(node.clone(), c);
            }
        }
        out
    }
}

/// The lock file of a learned file: `.NAME.lock` beside it.
pub(crate) fn lock_path(path: &Path) -> PathBuf {
    sibling(path, "lock")
}

fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let name = file_name(path);
    directory(path).join(format!(".{name}.{suffix}"))
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "learned".into())
}

fn directory(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

fn write_error(location: &Path) -> impl FnOnce(std::io::Error) -> KnowledgeError {
    let location = location.to_path_buf();
    move |source| KnowledgeError::Write {
        location: Location::file(location),
        source,
    }
}

/// The exclusive lock on `path`'s lock file, released when dropped.
pub(crate) struct FileLock {
    _file: std::fs::File,
}

/// Take the exclusive lock for writing `path` (waits for another writer),
/// creating its directory and lock file if needed.
pub(crate) fn lock(path: &Path) -> Result<FileLock, KnowledgeError> {
    let dir = directory(path);
    std::fs::create_dir_all(&dir).map_err(write_error(&dir))?;
    let lock = lock_path(path);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock)
        .map_err(write_error(&lock))?;
    file.lock().map_err(|source| KnowledgeError::Lock {
        location: Location::file(&lock),
        source,
    })?;
    Ok(FileLock { _file: file })
}

/// Remove the temporary files that saves of `path` left behind when they
/// were killed. Call with the lock held. Returns how many were removed.
pub(crate) fn clean_stale_temps(path: &Path) -> usize {
    let prefix = format!(".{}.tmp.", file_name(path));
    let Ok(entries) = std::fs::read_dir(directory(path)) else {
        return 0;
    };
    let proc_works = Path::new("/proc/self").exists();
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(&prefix)
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid == std::process::id() {
            continue;
        }
        let alive = proc_works && Path::new(&format!("/proc/{pid}")).exists();
        let old = e
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age > STALE_AFTER);
        if (!alive || old) && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Write `bytes` to `path` so that a crash leaves the old or the new file;
/// a failed write leaves no temporary file. Takes no lock (see [`lock`]).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), KnowledgeError> {
    let dir = directory(path);
    std::fs::create_dir_all(&dir).map_err(write_error(&dir))?;
    let tmp = sibling(path, &format!("tmp.{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(write_error(&tmp)(e));
    }
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(write_error(path)(e));
    }
    // Make the rename itself durable.
    std::fs::File::open(&dir)
        .and_then(|d| d.sync_all())
        .map_err(write_error(&dir))?;
    Ok(())
}

/// Fail now, not after an episode, if `path` could not be saved: takes the
/// lock, removes stale temporary files, and writes (then removes) a
/// temporary file as large as the learned file is now, plus a margin.
pub(crate) fn check_writable(path: &Path) -> Result<(), KnowledgeError> {
    let _lock = lock(path)?;
    clean_stale_temps(path);
    let size = std::fs::metadata(path).map_or(0, |m| m.len());
    let probe = sibling(path, &format!("tmp.{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::File::create(&probe)?;
        let block = vec![0u8; 64 * 1024];
        let mut left = size + 4096;
        while left > 0 {
            let n = left.min(block.len() as u64) as usize;
            f.write_all(&block[..n])?;
            left -= n as u64;
        }
        f.sync_all()
    })();
    let _ = std::fs::remove_file(&probe);
    written.map_err(write_error(&probe))
}

/// What [`crate::SparqlEndpoint::push_learned`] and [`crate::SparqlEndpoint::pull_learned`]
/// moved.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Moved {
    /// Triples written.
    pub triples: usize,
    /// Scenes those triples count.
    pub scenes: f64,
}

/// The learned graphs of a server: the shared one and every robot's.
const LEARNED_GRAPHS: &str = "FILTER(?g = <https://geosem.dev/graph/learned> || STRSTARTS(STR(?g), \"https://geosem.dev/graph/learned/\"))";

/// [`crate::SparqlEndpoint::push_learned`].
pub(crate) fn push_learned(
    endpoint: &crate::SparqlEndpoint,
    path: &Path,
) -> Result<Moved, KnowledgeError> {
    let text = std::fs::read_to_string(path).map_err(|source| KnowledgeError::Io {
        location: Location::file(path),
        source,
    })?;
    let (_, graph) = LearnedGraph::parse(path, &text)?;
    let g = endpoint.learned_graph();
    let mut body = String::new();
    for fact in &graph.facts {
        body.push_str(fact);
        body.push('\n');
    }
    for (node, c) in &graph.counts {
        let _ = writeln!(body, "{node} {COUNT} {} .", c.literal);
    }
    let mut update = format!("DROP SILENT GRAPH <{g}>");
    if !body.is_empty() {
        let _ = write!(update, " ;\nINSERT DATA {{ GRAPH <{g}> {{\n{body}}} }}");
    }
    endpoint.update(&update)?;
    Ok(Moved {
        triples: graph.facts.len() + graph.counts.len(),
        scenes: graph.scenes(),
    })
}

/// [`crate::SparqlEndpoint::pull_learned`].
pub(crate) fn pull_learned(
    endpoint: &crate::SparqlEndpoint,
    path: &Path,
) -> Result<Moved, KnowledgeError> {
    let facts = endpoint.select(&format!(
        "SELECT DISTINCT (STR(?s) AS ?S) (STR(?p) AS ?P) (STR(?o) AS ?O) WHERE {{ GRAPH ?g {{ ?s ?p ?o }} {LEARNED_GRAPHS} FILTER(?p != {COUNT} && isIRI(?s) && isIRI(?o)) }}"
    ))?;
    let counts = endpoint.select_precise(
        &format!("SELECT (STR(?s) AS ?S) (SUM(?c) AS ?n) WHERE {{ GRAPH ?g {{ ?s {COUNT} ?c }} {LEARNED_GRAPHS} FILTER(isIRI(?s)) }} GROUP BY ?s"),
        &["S".to_string(), "n".to_string()],
    )?;
    let text_of = |t: &crate::Table, r: usize, v: &str| -> Result<String, KnowledgeError> {
        t.get(r, v)
            .and_then(Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| KnowledgeError::Endpoint {
                url: endpoint.url().to_string(),
                message: format!("pulling the learned graphs: row {r} has no text ?{v}"),
            })
    };
    let mut graph = LearnedGraph::default();
    for r in 0..facts.rows.len() {
        let (s, p, o) = (
            text_of(&facts, r, "S")?,
            text_of(&facts, r, "P")?,
            text_of(&facts, r, "O")?,
        );
        graph.facts.insert(format!("<{s}> <{p}> <{o}> ."));
    }
    for r in 0..counts.rows.len() {
        let node = format!("<{}>", text_of(&counts, r, "S")?);
        let value = counts
            .get(r, "n")
            .and_then(Value::as_f64)
            .unwrap_or(f64::NAN);
        let literal = format!("\"{value:e}\"^^<http://www.w3.org/2001/XMLSchema#double>");
        graph.counts.insert(
            node,
            Count {
                value,
                literal,
                line: 0,
            },
        );
    }
    // What a run would refuse is not written (a NaN, inconsistent counts).
    let text = graph.to_text();
    LearnedGraph::parse(path, &text)?;
    let _lock = lock(path)?;
    write_atomic(path, text.as_bytes())?;
    Ok(Moved {
        triples: graph.facts.len() + graph.counts.len(),
        scenes: graph.scenes(),
    })
}
