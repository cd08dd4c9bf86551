//! The knowledge in a SPARQL 1.1 endpoint instead of the embedded store
//! (`--knowledge http://host:port/`), for a fleet sharing what it learns.
//!
//! SPARQL 1.1 Protocol: queries and updates are POSTed URL-encoded
//! (`application/x-www-form-urlencoded`, `query=` or `update=`; answers read
//! as `application/sparql-results+json`), the one form every server takes:
//! Virtuoso 7.2 never answers a query POSTed directly as
//! `application/sparql-query` (the request hangs until the timeout). A base
//! URL ending in `/` uses `BASE/query` and `BASE/update` (oxigraph's server,
//! Fuseki's `/dataset/`); any other URL is used for both (Virtuoso's
//! `/sparql`).
//!
//! # Graphs on a server
//!
//! `geosem knowledge push` ([`SparqlEndpoint::push_prior`]) writes the
//! ontology and its priors into the named graph [`PRIOR_GRAPH`]; learning
//! writes into the learned graphs. The policy's queries read the prior
//! without `GRAPH`, so the server must read the union of its graphs as the
//! default graph: Virtuoso does; `oxigraph serve` needs
//! `--union-default-graph`. [`SparqlEndpoint::check_ontology`] refuses a
//! server where no ontology can be read that way, naming the fix. Plain HTTP only (ureq without TLS). Learning writes the
//! same SPARQL UPDATE as the embedded store ([`crate::learning::scenes_update`]),
//! so the endpoint holds the same learned graph.
//!
//! A [`Knowledge`] built with [`Knowledge::remote`] sends its queries and
//! updates here: the one switch between the embedded store and an endpoint.

use crate::error::KnowledgeError;
use crate::learned_file::{self, Moved};
use crate::learning::{literal_value, Table, LEARNED_GRAPH};
use crate::local_name;
use crate::query::Value;
use crate::reach::{self, check_url, Reach};
use crate::store::Knowledge;
use std::path::Path;
use std::time::Duration;

/// Largest answer read from an endpoint.
const MAX_ANSWER: u64 = 512 * 1024 * 1024;

/// The named graph `geosem knowledge push` loads the ontology into.
pub const PRIOR_GRAPH: &str = "https://geosem.dev/graph/prior";

/// Triples per `INSERT DATA` of a push: a few hundred kilobytes of text,
/// well inside what servers take in one request.
const PUSH_CHUNK: usize = 500;

/// A SPARQL 1.1 Protocol endpoint.
#[derive(Debug, Clone)]
pub struct SparqlEndpoint {
    url: String,
    query_url: String,
    update_url: String,
    agent: ureq::Agent,
    timeout: Duration,
    reach: Reach,
    /// Where this client's learning goes ([`SparqlEndpoint::with_robot`]).
    learned_graph: String,
}

/// How long one request may take unless [`SparqlEndpoint::with_timeout`]
/// says otherwise: a hanging endpoint stops the run's learning within
/// seconds, not minutes.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(5);

/// An HTTP client for `reach` whose every request ends within `timeout`.
fn agent(reach: Reach, timeout: Duration) -> ureq::Agent {
    reach::agent(
        reach,
        ureq::Agent::config_builder()
            .timeout_global(Some(timeout))
            .http_status_as_error(false),
    )
}

impl SparqlEndpoint {
    /// An endpoint at `url` (`http://host:port/`) on loopback. Nothing is sent yet.
    pub fn new(url: &str) -> Result<SparqlEndpoint, KnowledgeError> {
        SparqlEndpoint::with_reach(url, Reach::Loopback)
    }

    /// An endpoint at `url` that may be on the hosts `reach` allows: the URL
    /// is checked here, before any socket or name lookup ([`crate::Reach`]).
    pub fn with_reach(url: &str, reach: Reach) -> Result<SparqlEndpoint, KnowledgeError> {
        check_url(url, reach)?;
        let (query_url, update_url) = if url.ends_with('/') {
            (format!("{url}query"), format!("{url}update"))
        } else {
            (url.to_string(), url.to_string())
        };
        Ok(SparqlEndpoint {
            url: url.to_string(),
            query_url,
            update_url,
            agent: agent(reach, DEFAULT_TIMEOUT),
            timeout: DEFAULT_TIMEOUT,
            reach,
            learned_graph: LEARNED_GRAPH.to_string(),
        })
    }

    /// The same endpoint, each request (connect, send, answer read) given up
    /// after `timeout` ([`DEFAULT_TIMEOUT`] unless set).
    pub fn with_timeout(mut self, timeout: Duration) -> SparqlEndpoint {
        self.agent = agent(self.reach, timeout);
        self.timeout = timeout;
        self
    }

    /// The same endpoint, this robot's learning written into its own graph
    /// ([`crate::learning::robot_graph`]) instead of the shared
    /// `<https://geosem.dev/graph/learned>`.
    pub fn with_robot(mut self, robot: &str) -> Result<SparqlEndpoint, KnowledgeError> {
        self.learned_graph = crate::learning::robot_graph(robot)?;
        Ok(self)
    }

    /// The named graph this client's learning updates write.
    pub fn learned_graph(&self) -> &str {
        &self.learned_graph
    }

    /// Drop what this client learned: its graph, and the shared learned graph.
    pub fn reset_learned(&self) -> Result<(), KnowledgeError> {
        self.update(&format!("DROP SILENT GRAPH <{LEARNED_GRAPH}>"))?;
        if self.learned_graph != LEARNED_GRAPH {
            self.update(&format!("DROP SILENT GRAPH <{}>", self.learned_graph))?;
        }
        Ok(())
    }

    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    pub fn url(&self) -> &str {
        &self.url
    }

    fn error(&self, message: impl Into<String>) -> KnowledgeError {
        KnowledgeError::Endpoint {
            url: self.url.clone(),
            message: message.into(),
        }
    }

    /// The server is down or too slow: [`KnowledgeError::Unreachable`].
    fn unreachable(&self, message: impl Into<String>) -> KnowledgeError {
        KnowledgeError::Unreachable {
            url: self.url.clone(),
            message: message.into(),
        }
    }

    fn request_error(&self, url: &str, e: ureq::Error) -> KnowledgeError {
        match e {
            ureq::Error::Timeout(_) => self.unreachable(format!(
                "POST {url}: no answer within {:.1} s (the request timeout)",
                self.timeout.as_secs_f64()
            )),
            e @ (ureq::Error::Io(_)
            | ureq::Error::ConnectionFailed
            | ureq::Error::HostNotFound
            | ureq::Error::Protocol(_)) => self.unreachable(format!("POST {url}: {e}")),
            e => self.error(format!("POST {url}: {e}")),
        }
    }

    /// POST `field=body` URL-encoded (the protocol's `query` or `update`).
    fn post(&self, url: &str, field: &str, body: &str) -> Result<String, KnowledgeError> {
        let mut response = self
            .agent
            .post(url)
            .header("Accept", "application/sparql-results+json")
            .send_form([(field, body)])
            .map_err(|e| self.request_error(url, e))?;
        let status = response.status();
        let text = response
            .body_mut()
            .with_config()
            .limit(MAX_ANSWER)
            .read_to_string()
            .map_err(|e| self.request_error(url, e))?;
        if status.is_redirection() {
            // Never followed (crate::reach): a redirect could lead off loopback.
            let to = response
                .headers()
                .get("location")
                .and_then(|v| v.to_str().ok())
                .unwrap_or("?");
            return Err(self.error(format!(
                "POST {url}: HTTP {status} to {to}: redirects are not followed; give the final URL"
            )));
        }
        if !status.is_success() {
            let excerpt: String = text.chars().take(500).collect();
            let message = format!("POST {url}: HTTP {status}: {excerpt}");
            // A gateway in front of a server that is down or overloaded.
            if matches!(status.as_u16(), 502..=504) {
                return Err(self.unreachable(message));
            }
            return Err(self.error(message));
        }
        Ok(text)
    }

    /// The error for something that only the embedded store has.
    pub(crate) fn in_endpoint(&self, what: &str) -> KnowledgeError {
        self.error(format!(
            "{what} cannot be used with an endpoint: the endpoint keeps what is learned (in <{LEARNED_GRAPH}>)"
        ))
    }

    /// Run a SELECT (or ASK: one column `boolean`) query.
    pub fn select(&self, sparql: &str) -> Result<Table, KnowledgeError> {
        let text = self.post(&self.query_url, "query", sparql)?;
        parse_json_results(&text).map_err(|m| self.error(format!("SPARQL JSON results: {m}")))
    }

    /// Run a SELECT whose columns are `variables`, numbers at full
    /// precision: Virtuoso 7.2 writes a double in its JSON and XML results
    /// with 6 significant digits (0.444444 for 4/9) but `STR()` of it with
    /// 15, so the query is wrapped to also project `STR(?v)` of every column,
    /// and a numeric value is read from that text.
    pub fn select_precise(
        &self,
        sparql: &str,
        variables: &[String],
    ) -> Result<Table, KnowledgeError> {
        let Some(at) = select_keyword(sparql) else {
            return self.select(sparql);
        };
        let (prologue, body) = sparql.split_at(at);
        let mut head = String::new();
        for v in variables {
            head.push_str(&format!(" ?{v} (STR(?{v}) AS ?{v}{TEXT_SUFFIX})"));
        }
        let wrapped = format!("{prologue}SELECT{head} WHERE {{\n{{\n{body}\n}}\n}}");
        let table = self.select(&wrapped)?;
        let col = |name: &str| table.variables.iter().position(|t| t == name);
        let columns: Vec<(Option<usize>, Option<usize>)> = variables
            .iter()
            .map(|v| (col(v), col(&format!("{v}{TEXT_SUFFIX}"))))
            .collect();
        let rows = table
            .rows
            .iter()
            .map(|r| {
                columns
                    .iter()
                    .map(|(c, t)| {
                        let v = c.and_then(|c| r.get(c).cloned()).unwrap_or(Value::Unbound);
                        let text = t.and_then(|t| r.get(t)).and_then(Value::as_str);
                        match (v, text.and_then(|t| t.parse::<f64>().ok())) {
                            (Value::Number(_), Some(n)) => Value::Number(n),
                            (v, _) => v,
                        }
                    })
                    .collect()
            })
            .collect();
        Ok(Table {
            variables: variables.to_vec(),
            rows,
        })
    }

    /// Run a SPARQL UPDATE.
    pub fn update(&self, sparql: &str) -> Result<(), KnowledgeError> {
        self.post(&self.update_url, "update", sparql).map(|_| ())
    }

    /// Replace the graph [`PRIOR_GRAPH`] with the default graph of `prior`
    /// (the ontology and its priors), in chunks of whole subjects (a blank
    /// node's triples stay in one request). Returns the triples sent. Then
    /// checks that the policy can read it ([`SparqlEndpoint::check_ontology`]).
    pub fn push_prior(&self, prior: &Knowledge) -> Result<usize, KnowledgeError> {
        use oxigraph::model::{GraphNameRef, NamedOrBlankNode};
        let store = prior.store();
        let mut quads = store
            .quads_for_pattern(None, None, None, Some(GraphNameRef::DefaultGraph))
            .collect::<Result<Vec<_>, _>>()?;
        quads.sort_by_cached_key(|q| q.subject.to_string());
        self.update(&format!("DROP SILENT GRAPH <{PRIOR_GRAPH}>"))?;
        let mut sent = 0;
        let mut i = 0;
        while i < quads.len() {
            let mut text = String::new();
            let mut n = 0;
            let mut last: Option<&NamedOrBlankNode> = None;
            while i < quads.len() && (n < PUSH_CHUNK || last == Some(&quads[i].subject)) {
                let q = &quads[i];
                text.push_str(&format!("{} {} {} .\n", q.subject, q.predicate, q.object));
                last = Some(&q.subject);
                n += 1;
                i += 1;
            }
            // A template, not INSERT DATA: Virtuoso refuses blank nodes in
            // INSERT DATA; in a template each request makes fresh ones.
            self.update(&format!(
                "INSERT {{ GRAPH <{PRIOR_GRAPH}> {{\n{text}}} }} WHERE {{}}"
            ))?;
            sent += n;
        }
        self.check_ontology()?;
        Ok(sent)
    }

    /// Move a learned file onto the server: its evidence replaces this
    /// client's learned graph ([`SparqlEndpoint::learned_graph`], the
    /// robot's), in one update, so pushing a file twice counts it once. The
    /// file is read and checked as a run reads it. A fleet that learned in
    /// files moves to a server with one push per robot's file.
    pub fn push_learned(&self, path: &Path) -> Result<Moved, KnowledgeError> {
        learned_file::push_learned(self, path)
    }

    /// Move the server's learning into a learned file: the sum over every
    /// learned graph (each robot's and the shared one), as the policy reads
    /// it, written to `path` atomically under its lock (replacing it). A run
    /// with `--learned PATH` then starts from what the fleet learned.
    pub fn pull_learned(&self, path: &Path) -> Result<Moved, KnowledgeError> {
        learned_file::pull_learned(self, path)
    }

    /// Refuse an endpoint whose default graph shows no geosem object class
    /// (a server started empty, or one that does not read its named graphs
    /// as the default graph): the robot would drive on no knowledge at all.
    pub fn check_ontology(&self) -> Result<(), KnowledgeError> {
        let t = self.select(
            "ASK { ?c <http://www.w3.org/2000/01/rdf-schema#subClassOf> <https://geosem.dev/ontology#Object> }",
        )?;
        if t.get(0, "boolean").and_then(Value::as_str) == Some("true") {
            return Ok(());
        }
        Err(KnowledgeError::Incomplete {
            location: crate::Location::file(&self.url),
            missing: format!(
                "no geosem ontology in this endpoint's default graph (no class `rdfs:subClassOf gs:Object`): \
                 load it with `geosem knowledge push --knowledge {}` (into <{PRIOR_GRAPH}>); \
                 the server must read the union of its graphs as the default graph \
                 (Virtuoso does; start `oxigraph serve` with --union-default-graph)",
                self.url
            ),
        })
    }
}

/// The suffix of the `STR()` columns [`SparqlEndpoint::select_precise`] adds.
const TEXT_SUFFIX: &str = "_geosem_text";

/// Where the `SELECT` keyword of a query starts (after its prologue), not
/// counting comments, strings and IRIs; `None` when there is none.
fn select_keyword(sparql: &str) -> Option<usize> {
    let mut offset = 0;
    for line in sparql.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("");
        let upper = code.to_ascii_uppercase();
        let mut from = 0;
        while let Some(i) = upper[from..].find("SELECT") {
            let at = from + i;
            let before = upper[..at].chars().next_back();
            let after = upper[at + 6..].chars().next();
            let word =
                |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':');
            // Not inside an IRI or a prefixed name on a PREFIX line.
            if !word(before)
                && !word(after)
                && !upper[..at].contains('<')
                && !upper[..at].contains('"')
            {
                return Some(offset + at);
            }
            from = at + 6;
        }
        offset += line.len();
    }
    None
}

/// Parse `application/sparql-results+json` into a table.
pub(crate) fn parse_json_results(text: &str) -> Result<Table, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    if let Some(b) = v.get("boolean").and_then(serde_json::Value::as_bool) {
        return Ok(Table {
            variables: vec!["boolean".into()],
            rows: vec![vec![Value::Text(b.to_string())]],
        });
    }
    let variables: Vec<String> = v
        .pointer("/head/vars")
        .and_then(serde_json::Value::as_array)
        .ok_or("no head.vars")?
        .iter()
        .filter_map(|x| x.as_str().map(str::to_string))
        .collect();
    let bindings = v
        .pointer("/results/bindings")
        .and_then(serde_json::Value::as_array)
        .ok_or("no results.bindings")?;
    let mut rows = Vec::with_capacity(bindings.len());
    for b in bindings {
        rows.push(
            variables
                .iter()
                .map(|var| match b.get(var) {
                    None => Value::Unbound,
                    Some(t) => json_term(t),
                })
                .collect(),
        );
    }
    Ok(Table { variables, rows })
}

fn json_term(t: &serde_json::Value) -> Value {
    let value = t
        .get("value")
        .and_then(serde_json::Value::as_str)
        .unwrap_or("");
    match t.get("type").and_then(serde_json::Value::as_str) {
        Some("uri") => Value::Name(local_name(value).to_string()),
        Some("bnode") => Value::Text(format!("_:{value}")),
        _ => literal_value(
            value,
            t.get("datatype")
                .and_then(serde_json::Value::as_str)
                .unwrap_or("http://www.w3.org/2001/XMLSchema#string"),
        ),
    }
}
