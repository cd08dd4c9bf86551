//! The endpoint journal: learning a SPARQL endpoint did not take, kept on
//! disk until it can be sent.
//!
//! With `--knowledge URL` the learning updates go to the endpoint. When one
//! fails (the server is down, answers 502, or does not answer within the
//! request timeout), that update's scenes and every later one of the run are
//! appended to the journal instead of being sent ([`crate::Knowledge::with_journal`]),
//! and the next run with the same endpoint sends them first
//! ([`Journal::replay`]). The run that journaled says so and fails.
//!
//! The journal is JSON Lines, one entry per failed update:
//! `{"endpoint": URL, "scenes": [[[[class, confidence], ...], zone], ...]}`.
//! It keeps the scenes, not SPARQL text, so replaying checks the class names
//! again and sends exactly the update the engine would have sent. Entries for
//! another endpoint stay until a run with that endpoint replays them.
//! Appends and replays hold the same kind of lock as the learned file
//! ([`crate::learned_file::lock`]); an append that fails is cut off again, so
//! the file never holds a partial entry unless the process was killed in the
//! middle of one.
//!
//! An update that timed out may still have been applied by the server:
//! replaying it then counts those scenes twice. SPARQL 1.1 updates carry no
//! request id to tell; the journal errs on the side of not losing evidence.
//!
//! # Degraded mode
//!
//! The journal's knowledge also keeps the last rows it read: every query
//! the server answers is remembered in `NAME.rows.json` beside the journal
//! ([`Journal::rows_path`]; per endpoint URL and query text, the latest
//! answer only). When the server cannot be reached or does not answer
//! within the request timeout ([`KnowledgeError::Unreachable`]), the
//! knowledge is *degraded* for the rest of the run: a query is answered
//! from those rows at once, without trying the server again (so a decision
//! waits on a dead server at most one timeout, once), and the learning goes
//! to the journal, as above. [`crate::Knowledge::degraded`] says since when
//! and why; `geosem run` says so once and exits with its own code. A query
//! never answered before has no rows to fall back on: an error, at once.
//!
//! The rows are written by a background thread, not by the decision that
//! read them: a slow disk (an fsync under load) never holds a decision up.
//! A crash loses at most the answers of the last moments; the file keeps
//! the earlier ones. The same thread asks an unreachable server again every
//! [`Journal::retry`] (10 s unless [`Journal::retrying_every`] says
//! otherwise); once it answers, it replays the journal and the run goes
//! back to the server: queries are answered by it again and learning is
//! sent to it. What the run journaled and did not get to send waits for the
//! next run. A run that went degraded stays reported as degraded
//! ([`Degraded::recovered`] says it came back).

use crate::endpoint::SparqlEndpoint;
use crate::error::{KnowledgeError, Location};
use crate::learned_file::{lock, write_atomic};
use crate::learning::{
    default_learned_path, scenes_update, scenes_update_into, SceneEvidence, LEARNED_GRAPH,
};
use crate::query::Row;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// File name of the default journal, beside the default learned file.
pub(crate) const DEFAULT_JOURNAL_NAME: &str = "endpoint-journal.jsonl";

/// One failed update.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Entry {
    endpoint: String,
    /// The robot's learned graph the scenes were for (none: the shared
    /// `<https://geosem.dev/graph/learned>`, as journals before issue 18).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    graph: Option<String>,
    scenes: Vec<SceneEvidence>,
}

/// Endpoint URL -> query text -> its last rows.
type RowCache = BTreeMap<String, BTreeMap<String, Vec<Row>>>;

/// A journal file (it need not exist yet), and how often a run whose
/// server went away asks it again.
#[derive(Debug, Clone, PartialEq)]
pub struct Journal {
    path: PathBuf,
    retry: Option<Duration>,
}

/// How often a degraded run asks its server again unless
/// [`Journal::retrying_every`] says otherwise.
pub(crate) const DEFAULT_RETRY: Duration = Duration::from_secs(10);

/// What a run journaled: the file and the scenes in it from this run.
#[derive(Debug, Clone, PartialEq)]
pub struct Journaled {
    pub path: PathBuf,
    pub scenes: usize,
    /// Why the endpoint did not take the first of them.
    pub cause: String,
}

impl Journal {
    pub fn new(path: impl Into<PathBuf>) -> Journal {
        Journal {
            path: path.into(),
            retry: Some(DEFAULT_RETRY),
        }
    }

    /// While the server cannot be reached, ask it again every `every` (in
    /// the background; no decision waits for it) and, once it answers,
    /// send the journal and go back to the server. `None`: not within the
    /// run; the next run replays.
    pub fn retrying_every(mut self, every: Option<Duration>) -> Journal {
        self.retry = every.filter(|d| !d.is_zero());
        self
    }

    /// See [`Journal::retrying_every`].
    pub fn retry(&self) -> Option<Duration> {
        self.retry
    }

    /// `endpoint-journal.jsonl` in the directory of the default learned
    /// file (`$GEOSEM_LEARNED`, else `.geosem/learned.nt`).
    pub fn default_path() -> PathBuf {
        let learned = default_learned_path();
        match learned.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.join(DEFAULT_JOURNAL_NAME),
            _ => PathBuf::from(DEFAULT_JOURNAL_NAME),
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the last rows read from each endpoint are kept: the journal's
    /// path with the extension `rows.json` (`endpoint-journal.rows.json`).
    pub fn rows_path(&self) -> PathBuf {
        self.path.with_extension("rows.json")
    }

    /// Every endpoint's remembered rows (no file: none).
    fn read_rows(&self) -> Result<RowCache, KnowledgeError> {
        let path = self.rows_path();
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(RowCache::new()),
            Err(source) => {
                return Err(KnowledgeError::Io {
                    location: Location::file(&path),
                    source,
                })
            }
        };
        serde_json::from_str(&text).map_err(|e| KnowledgeError::JsonSyntax {
            location: Location::at(&path, e.line() as u64, e.column() as u64),
            source: e,
            hint: " (the rows kept for a degraded run; delete the file, the next run against a live server writes it again)",
        })
    }

    /// The rows remembered for `endpoint` (query text -> rows).
    fn rows_of(&self, endpoint: &str) -> Result<BTreeMap<String, Vec<Row>>, KnowledgeError> {
        Ok(self.read_rows()?.remove(endpoint).unwrap_or_default())
    }

    /// Remember `answers` (query text -> rows) as the latest answers of
    /// `endpoint` (under the journal's lock; written atomically, merged with
    /// what other runs keep in the file). A damaged file is replaced.
    fn remember_rows(
        &self,
        endpoint: &str,
        answers: BTreeMap<String, Vec<Row>>,
    ) -> Result<(), KnowledgeError> {
        if answers.is_empty() {
            return Ok(());
        }
        let path = self.rows_path();
        let _lock = lock(&path)?;
        let mut cache = self.read_rows().unwrap_or_default();
        let slot = cache.entry(endpoint.to_string()).or_default();
        let before = slot.clone();
        slot.extend(answers);
        if *slot == before {
            return Ok(());
        }
        let text = serde_json::to_string(&cache).map_err(|source| KnowledgeError::Encode {
            what: "rows kept for a degraded run",
            source,
        })?;
        write_atomic(&path, text.as_bytes())
    }

    fn write_error(&self, source: std::io::Error) -> KnowledgeError {
        KnowledgeError::Write {
            location: Location::file(&self.path),
            source,
        }
    }

    /// Append the scenes of one update meant for `endpoint`, and fsync.
    pub fn append(&self, endpoint: &str, scenes: &[SceneEvidence]) -> Result<(), KnowledgeError> {
        self.append_for(endpoint, None, scenes)
    }

    /// [`Journal::append`] for the learned graph `graph` (a robot's).
    pub fn append_for(
        &self,
        endpoint: &str,
        graph: Option<&str>,
        scenes: &[SceneEvidence],
    ) -> Result<(), KnowledgeError> {
        let _lock = lock(&self.path)?;
        let mut line = serde_json::to_string(&Entry {
            endpoint: endpoint.to_string(),
            graph: graph.filter(|g| *g != LEARNED_GRAPH).map(str::to_string),
            scenes: scenes.to_vec(),
        })
        .map_err(|source| KnowledgeError::Encode {
            what: "journal entry",
            source,
        })?;
        line.push('\n');
        let mut f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .map_err(|e| self.write_error(e))?;
        let before = f.metadata().map_err(|e| self.write_error(e))?.len();
        if let Err(e) = f.write_all(line.as_bytes()).and_then(|()| f.sync_all()) {
            // No partial entry: cut back to where this one started.
            let _ = f.set_len(before);
            return Err(self.write_error(e));
        }
        Ok(())
    }

    /// Every entry with its line, in order (no file: none).
    fn entries(&self) -> Result<Vec<(u64, Entry)>, KnowledgeError> {
        let text = match std::fs::read_to_string(&self.path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(source) => {
                return Err(KnowledgeError::Io {
                    location: Location::file(&self.path),
                    source,
                })
            }
        };
        let mut out = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let number = i as u64 + 1;
            if line.trim().is_empty() {
                continue;
            }
            let entry: Entry =
                serde_json::from_str(line).map_err(|e| KnowledgeError::JsonSyntax {
                    location: Location::at(&self.path, number, e.column() as u64),
                    source: e,
                    hint: " (a journal entry; an incomplete last line is an update cut off by a killed run)",
                })?;
            // The scenes must make a valid update (class names checked).
            scenes_update(&entry.scenes).map_err(|e| KnowledgeError::JournalScenes {
                location: Location::at(&self.path, number, 1),
                source: Box::new(e),
            })?;
            out.push((number, entry));
        }
        Ok(out)
    }

    /// Scenes waiting for `endpoint` (the URL as given to the endpoint).
    pub fn pending(&self, endpoint: &str) -> Result<usize, KnowledgeError> {
        Ok(self
            .entries()?
            .iter()
            .filter(|(_, e)| e.endpoint == endpoint)
            .map(|(_, e)| e.scenes.len())
            .sum())
    }

    /// Send every scene waiting for `endpoint` in one update and, once the
    /// endpoint took it, drop those entries (the file goes when nothing is
    /// left). Returns the number of scenes sent. On failure the journal is
    /// left as it was.
    pub fn replay(&self, endpoint: &SparqlEndpoint) -> Result<usize, KnowledgeError> {
        if !self.path.exists() {
            return Ok(0);
        }
        let _lock = lock(&self.path)?;
        let entries = self.entries()?;
        let (mine, others): (Vec<_>, Vec<_>) = entries
            .into_iter()
            .partition(|(_, e)| e.endpoint == endpoint.url());
        // One update per learned graph, in the order first journaled.
        let mut by_graph: Vec<(String, Vec<SceneEvidence>)> = Vec::new();
        for (_, e) in mine {
            let graph = e.graph.unwrap_or_else(|| LEARNED_GRAPH.to_string());
            match by_graph.iter_mut().find(|(g, _)| *g == graph) {
                Some((_, s)) => s.extend(e.scenes),
                None => by_graph.push((graph, e.scenes)),
            }
        }
        let sent: usize = by_graph.iter().map(|(_, s)| s.len()).sum();
        if sent == 0 {
            return Ok(0);
        }
        let mut updates = Vec::new();
        for (graph, scenes) in &by_graph {
            if let Some(update) = scenes_update_into(scenes, graph)? {
                updates.push(update);
            }
        }
        // All graphs in one request: the server takes all or none.
        if !updates.is_empty() {
            endpoint.update(&updates.join(" ;\n"))?;
        }
        if others.is_empty() {
            std::fs::remove_file(&self.path).map_err(|e| self.write_error(e))?;
        } else {
            let mut text = String::new();
            for (_, e) in &others {
                let line = serde_json::to_string(e).map_err(|source| KnowledgeError::Encode {
                    what: "journal entry",
                    source,
                })?;
                text.push_str(&line);
                text.push('\n');
            }
            write_atomic(&self.path, text.as_bytes())?;
        }
        Ok(sent)
    }
}

/// A run that went on without its server: why, and what it did instead.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Degraded {
    /// The endpoint's first failure in this run.
    pub cause: String,
    /// Queries answered from the rows kept from an earlier answer.
    pub cached_reads: usize,
    /// Scenes this run kept in the journal.
    pub journaled: usize,
    /// Of those, the scenes sent when the server answered again in this
    /// run ([`Journal::retrying_every`]).
    pub replayed: usize,
    /// The server answered again and took the journal: the run ended
    /// reading from and learning into it.
    pub recovered: bool,
    /// Scenes neither sent nor journaled (the journal could not be written).
    pub lost: usize,
    pub journal: PathBuf,
    pub rows: PathBuf,
}

/// A remote [`crate::Knowledge`]'s journal and what this run put in it (shared by
/// clones, like the store). Its background worker ([`keeper`]) writes the
/// kept rows and, while the server is unreachable, asks it again.
#[derive(Debug)]
pub(crate) struct JournalState {
    inner: Arc<Inner>,
    worker: std::sync::Mutex<Option<std::thread::JoinHandle<()>>>,
}

/// What the knowledge's clones and the background worker share.
#[derive(Debug)]
struct Inner {
    journal: Journal,
    endpoint: SparqlEndpoint,
    /// The endpoint failed in this run and has not been seen to recover:
    /// updates go straight to the journal (no waiting for a timeout per
    /// scene), and after a failure to reach it
    /// ([`KnowledgeError::Unreachable`]) queries are answered from the kept
    /// rows.
    down: AtomicBool,
    /// The server could not be reached (not only an update refused).
    unreachable: AtomicBool,
    /// `down` was set at least once in this run.
    was_down: AtomicBool,
    scenes: AtomicUsize,
    replayed: AtomicUsize,
    lost: AtomicUsize,
    cached_reads: AtomicUsize,
    /// The endpoint's first error in this run.
    cause: std::sync::Mutex<Option<String>>,
    /// The kept rows of this endpoint (query text -> rows), read from the
    /// file once when first needed.
    kept: std::sync::Mutex<Option<BTreeMap<String, Vec<Row>>>>,
    /// Held by a journal append while the endpoint is down and by the
    /// worker while it replays and marks the endpoint up again, so no scene
    /// is appended after the replay that should have sent it.
    gate: std::sync::Mutex<()>,
    work: std::sync::Mutex<Work>,
    /// Wakes the worker: rows to write, the endpoint down, or the end.
    wake: std::sync::Condvar,
    /// Wakes [`JournalState::flush`]: the worker wrote what was pending.
    idle: std::sync::Condvar,
}

/// The worker's queue.
#[derive(Debug, Default)]
struct Work {
    /// Rows answered since the last write (query text -> rows).
    rows: BTreeMap<String, Vec<Row>>,
    writing: bool,
    stop: bool,
    /// The last write of the kept rows failed (said once by the run).
    write_error: Option<Arc<KnowledgeError>>,
}

fn locked<T>(m: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl JournalState {
    pub(crate) fn new(journal: Journal, endpoint: SparqlEndpoint) -> Arc<JournalState> {
        Arc::new(JournalState {
            inner: Arc::new(Inner {
                journal,
                endpoint,
                down: AtomicBool::new(false),
                unreachable: AtomicBool::new(false),
                was_down: AtomicBool::new(false),
                scenes: AtomicUsize::new(0),
                replayed: AtomicUsize::new(0),
                lost: AtomicUsize::new(0),
                cached_reads: AtomicUsize::new(0),
                cause: Default::default(),
                kept: Default::default(),
                gate: Default::default(),
                work: Default::default(),
                wake: Default::default(),
                idle: Default::default(),
            }),
            worker: Default::default(),
        })
    }

    /// Start the background worker unless it runs. `false`: no thread
    /// could be started (the caller does the work itself).
    fn start_worker(&self) -> bool {
        let mut worker = locked(&self.worker);
        if worker.is_none() {
            let inner = self.inner.clone();
            *worker = std::thread::Builder::new()
                .name("geosem-journal".into())
                .spawn(move || keeper(&inner))
                .ok();
        }
        worker.is_some()
    }

    /// Note that the endpoint could not be reached (`e`): degraded from now
    /// on (until the worker finds it answering again). `false` (nothing
    /// noted) for any other error.
    pub(crate) fn note_unreachable(&self, e: &KnowledgeError) -> bool {
        if !e.is_unreachable() {
            return false;
        }
        self.inner
            .first_cause()
            .get_or_insert_with(|| e.to_string());
        self.inner.unreachable.store(true, Ordering::Release);
        self.inner.mark_down();
        // Without a worker the run stays degraded: the next run replays.
        self.start_worker();
        self.inner.wake.notify_all();
        true
    }

    /// Run the query `text` (columns `variables`) on the endpoint and keep
    /// its rows; while the endpoint is unreachable, answer from the kept
    /// rows without trying it (see the module docs).
    pub(crate) fn read(
        &self,
        endpoint: &SparqlEndpoint,
        text: &str,
        variables: &[String],
    ) -> Result<Vec<Row>, KnowledgeError> {
        let inner = &self.inner;
        if !inner.unreachable.load(Ordering::Acquire) {
            match endpoint.select_precise(text, variables) {
                Ok(t) => {
                    self.keep(text, &t.rows);
                    return Ok(t.rows);
                }
                Err(e) if self.note_unreachable(&e) => {}
                Err(e) => return Err(e),
            }
        }
        let mut kept = locked(&inner.kept);
        if kept.is_none() {
            *kept = Some(inner.journal.rows_of(endpoint.url())?);
        }
        match kept.as_ref().and_then(|k| k.get(text)) {
            Some(rows) => {
                inner.cached_reads.fetch_add(1, Ordering::AcqRel);
                Ok(rows.clone())
            }
            None => Err(KnowledgeError::Unreachable {
                url: endpoint.url().to_string(),
                message: format!(
                    "{}; and no earlier answer to this query kept in {} to fall back on",
                    inner.first_cause().clone().unwrap_or_default(),
                    inner.journal.rows_path().display()
                ),
            }),
        }
    }

    /// Remember `rows` as the answer to `text`, in memory now and on disk
    /// by the worker: a decision does not wait for the file.
    fn keep(&self, text: &str, rows: &[Row]) {
        let inner = &self.inner;
        {
            let mut kept = locked(&inner.kept);
            // A damaged file is replaced by the first write.
            let kept = kept.get_or_insert_with(|| {
                inner
                    .journal
                    .rows_of(inner.endpoint.url())
                    .unwrap_or_default()
            });
            if kept.get(text).is_some_and(|old| old == rows) {
                return;
            }
            kept.insert(text.to_string(), rows.to_vec());
        }
        let mut work = locked(&inner.work);
        work.rows.insert(text.to_string(), rows.to_vec());
        drop(work);
        if !self.start_worker() {
            // No thread for the worker: write now rather than never.
            let rows = std::mem::take(&mut locked(&inner.work).rows);
            if let Err(e) = inner.journal.remember_rows(inner.endpoint.url(), rows) {
                locked(&inner.work).write_error = Some(Arc::new(e));
            }
            return;
        }
        inner.wake.notify_all();
    }

    /// Wait until the rows answered so far are on disk. `Err` names the
    /// last write that failed.
    pub(crate) fn flush(&self) -> Result<(), Arc<KnowledgeError>> {
        let inner = &self.inner;
        let mut work = locked(&inner.work);
        while !work.rows.is_empty() || work.writing {
            if locked(&self.worker).is_none() {
                break;
            }
            work = inner
                .idle
                .wait(work)
                .unwrap_or_else(std::sync::PoisonError::into_inner);
        }
        match &work.write_error {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    /// Since when and why the run is degraded; `None` while the endpoint
    /// took every request.
    pub(crate) fn degraded(&self) -> Option<Degraded> {
        let inner = &self.inner;
        inner.was_down.load(Ordering::Acquire).then(|| Degraded {
            cause: inner.first_cause().clone().unwrap_or_default(),
            cached_reads: inner.cached_reads.load(Ordering::Acquire),
            journaled: inner.scenes.load(Ordering::Acquire),
            replayed: inner.replayed.load(Ordering::Acquire),
            recovered: !inner.down.load(Ordering::Acquire),
            lost: inner.lost.load(Ordering::Acquire),
            journal: inner.journal.path.clone(),
            rows: inner.journal.rows_path(),
        })
    }

    /// Send `update` (the update of `scenes`) through `send`, or journal the
    /// scenes if the endpoint failed now or before in this run.
    pub(crate) fn send_or_keep(
        &self,
        endpoint: &SparqlEndpoint,
        scenes: &[SceneEvidence],
        send: impl FnOnce() -> Result<(), KnowledgeError>,
    ) -> Result<(), KnowledgeError> {
        let inner = &self.inner;
        // While down, an append holds the gate: the worker's replay (which
        // takes it too) cannot come between seeing "down" and the append.
        let mut gate = None;
        if inner.down.load(Ordering::Acquire) {
            let held = locked(&inner.gate);
            if inner.down.load(Ordering::Acquire) {
                gate = Some(held);
            }
        }
        let cause = match gate {
            Some(_) => None,
            // Up (or back up while this waited for the gate): send.
            None => match send() {
                Ok(()) => return Ok(()),
                Err(e) => {
                    if !self.note_unreachable(&e) {
                        inner.mark_down();
                    }
                    Some(e)
                }
            },
        };
        let _gate = gate.unwrap_or_else(|| locked(&inner.gate));
        let cause = match cause {
            Some(e) => {
                let e = e.to_string();
                inner.first_cause().get_or_insert_with(|| e.clone());
                e
            }
            None => "an earlier update of this run failed".to_string(),
        };
        let url = endpoint.url();
        if let Err(e) = inner
            .journal
            .append_for(url, Some(endpoint.learned_graph()), scenes)
        {
            inner.lost.fetch_add(scenes.len(), Ordering::AcqRel);
            return Err(KnowledgeError::Endpoint {
                url: url.to_string(),
                message: format!(
                    "{} scene update(s) lost: {cause}; and the journal failed: {e}",
                    scenes.len()
                ),
            });
        }
        inner.scenes.fetch_add(scenes.len(), Ordering::AcqRel);
        Err(KnowledgeError::Journaled {
            url: url.to_string(),
            journal: inner.journal.path.clone(),
            scenes: scenes.len(),
            cause,
        })
    }

    pub(crate) fn journaled(&self) -> Option<Journaled> {
        let inner = &self.inner;
        let scenes = inner.scenes.load(Ordering::Acquire);
        let waiting = scenes.saturating_sub(inner.replayed.load(Ordering::Acquire));
        (waiting > 0).then(|| Journaled {
            path: inner.journal.path.clone(),
            scenes: waiting,
            cause: inner.first_cause().clone().unwrap_or_default(),
        })
    }
}

impl Drop for JournalState {
    /// Write the rows still pending and let an unfinished replay end (a
    /// request is bounded by the endpoint's timeout).
    fn drop(&mut self) {
        locked(&self.inner.work).stop = true;
        self.inner.wake.notify_all();
        if let Some(worker) = locked(&self.worker).take() {
            let _ = worker.join();
        }
    }
}

impl Inner {
    fn first_cause(&self) -> std::sync::MutexGuard<'_, Option<String>> {
        locked(&self.cause)
    }

    fn mark_down(&self) {
        self.was_down.store(true, Ordering::Release);
        self.down.store(true, Ordering::Release);
    }

    /// Ask the endpoint again; when it answers, send the journal and take
    /// requests to the server again. `true` when it is back.
    fn probe(&self) -> bool {
        if self.endpoint.check_ontology().is_err() {
            return false;
        }
        let _gate = locked(&self.gate);
        match self.journal.replay(&self.endpoint) {
            Ok(sent) => {
                self.replayed.fetch_add(sent, Ordering::AcqRel);
                self.unreachable.store(false, Ordering::Release);
                self.down.store(false, Ordering::Release);
                true
            }
            Err(_) => false,
        }
    }
}

/// The background worker of a [`JournalState`]: writes the rows answered
/// since its last write, and while the endpoint is unreachable asks it again
/// every [`Journal::retry`] (then replays the journal). Ends, after a last
/// write, when the knowledge is dropped.
fn keeper(inner: &Inner) {
    let mut next_probe: Option<std::time::Instant> = None;
    loop {
        let mut work = locked(&inner.work);
        let probe = loop {
            if !work.rows.is_empty() {
                break false;
            }
            if work.stop {
                inner.idle.notify_all();
                return;
            }
            match inner.journal.retry {
                Some(every) if inner.unreachable.load(Ordering::Acquire) => {
                    let now = std::time::Instant::now();
                    let due = *next_probe.get_or_insert(now + every);
                    if now >= due {
                        break true;
                    }
                    work = inner
                        .wake
                        .wait_timeout(work, due - now)
                        .unwrap_or_else(std::sync::PoisonError::into_inner)
                        .0;
                }
                _ => {
                    next_probe = None;
                    work = inner
                        .wake
                        .wait(work)
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                }
            }
        };
        let rows = std::mem::take(&mut work.rows);
        work.writing = true;
        drop(work);
        let written = if probe {
            next_probe = None;
            inner.probe();
            Ok(())
        } else {
            inner.journal.remember_rows(inner.endpoint.url(), rows)
        };
        let mut work = locked(&inner.work);
        work.writing = false;
        if let Err(e) = written {
            work.write_error = Some(Arc::new(e));
        }
        inner.idle.notify_all();
    }
}
