//! Online learning (Algorithm 1's `knowledge.updateRelations`) and the
//! durable learned graph.
//!
//! # What is learned
//!
//! Each processed scene adds evidence to the named graph
//! `<https://geosem.dev/graph/learned>` ([`LEARNED_GRAPH`]), written with
//! SPARQL UPDATE ([`scenes_update`]); the prior in the default graph is never
//! touched, so `geosem knowledge reset` drops what was learned and nothing
//! else. A class seen twice in one scene counts once, with its highest
//! confidence; a confidence `c` counts as `c` of a sighting.
//!
//! - `gs:Sighting` `<https://geosem.dev/learned/seen/A>`: `gs:count` = sum over
//!   scenes of A's confidence (`s_A`).
//! - `gs:Evidence` for `CoLocatedWith`, `<.../CoLocatedWith/A/B>` with `A < B`:
//!   `gs:count` = sum over scenes holding both of `min(c_A, c_B)` (`k_AB`).
//! - `gs:ZoneVisit` `<https://geosem.dev/learned/zone/Z>`: `gs:count` = scenes
//!   processed while the robot believed it was in zone Z (`v_Z`).
//! - `gs:Evidence` for `LocatedAt`, `<.../LocatedAt/A/Z>`: `gs:count` = sum over
//!   scenes in Z of A's confidence (`k_AZ`).
//! - `<https://geosem.dev/learned/scenes>` `gs:count`: all scenes processed.
//!
//! # The blend
//!
//! With `W` = [`PRIOR_WEIGHT`] pseudo-scenes for the prior `p0` (the largest
//! prior statement for the key, 0 if none):
//!
//! `p = (W * p0 + k) / (W + n)`
//!
//! where, for `CoLocatedWith(A, B)`, `k = k_AB`; for `LocatedAt(A, Z)`,
//! `k = k_AZ`; and in both `n = k`: only what was seen together counts, so
//! evidence can raise a belief toward 1 but never lower it. `LocatedOnTopOf`
//! and `OcclusionBy` are not learned online (`k = n = 0`, so `p = p0`). With
//! no evidence, `p = p0`. The same formula is in
//! `knowledge/queries/blended_relations.rq` ([`BLEND_QUERY`]), which the
//! engine and `geosem knowledge explain` read.
//!
//! Why not `n` = the scenes that could have shown the pair (`s_A + s_B -
//! k_AB`, or `v_Z` for a zone), the frequency the prior was computed as? The
//! prior counts whole images and rooms; the robot's scene is one location
//! seen through a 60-degree camera, which shows a small part of a room. Most
//! objects of one room are never in one view, so that `n` read "seen apart"
//! as "found apart" and lowered every relation: after one episode in the
//! paper's office CoLocatedWith(Cup, Bottle) fell from 0.85 to about 0.6 and
//! the second episode failed where the first had found the cup. The
//! sightings (`s_A`) and zone visits (`v_Z`) are still recorded, for
//! `explain` and for a better model of what a view can show.
//!
//! # Durability
//!
//! [`Knowledge::save_learned`] writes the learned graph as N-Triples to a
//! temporary file in the target's directory, fsyncs it, renames it over the
//! target and fsyncs the directory: a crash leaves the old or the new file.
//! The file ends with a marker line giving the triple count;
//! [`Knowledge::load_learned`] refuses (with file and line) a file without it
//! or with a different count, or with a count that is negative, not a finite
//! number or disagrees with the others, and inserts nothing from a file it
//! refuses. Two runs saving to one file at once are serialised by a lock and
//! the second adds its evidence to what the first saved: see
//! [`crate::learned_file`].

use crate::endpoint::SparqlEndpoint;
use crate::error::{KnowledgeError, Location};
use crate::learned_file::{self, LearnedGraph};
pub(crate) use crate::learned_file::{write_atomic, Saved};
use crate::query::Value;
use crate::relation::{check_class_name, Relation};
use crate::store::Knowledge;
use crate::{gs, local_name};
use oxigraph::model::{GraphNameRef, NamedNode, NamedNodeRef, Quad, Term};
use oxigraph::sparql::{QueryResults, SparqlEvaluator};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The named graph that holds learned evidence.
pub const LEARNED_GRAPH: &str = "https://geosem.dev/graph/learned";
/// IRIs of learned evidence nodes start with this.
pub(crate) const LEARNED_NODE: &str = "https://geosem.dev/learned/";
/// Pseudo-scenes of evidence the prior is worth in the blend.
pub const PRIOR_WEIGHT: f64 = 10.0;
/// The blend query: columns `?relation ?subject ?object ?probability ?prior
/// ?count ?trials`; bind any of the first three.
pub(crate) const BLEND_QUERY: &str = include_str!("../queries/blended_relations.rq");

/// The columns of [`BLEND_QUERY`].
pub(crate) const BLEND_COLUMNS: [&str; 7] = [
    "relation",
    "subject",
    "object",
    "probability",
    "prior",
    "count",
    "trials",
];

/// A SELECT result: column names and rows of plain values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub variables: Vec<String>,
    pub rows: Vec<Vec<Value>>,
}

impl Table {
    /// The value of column `var` in row `row`.
    pub fn get(&self, row: usize, var: &str) -> Option<&Value> {
        let col = self.variables.iter().position(|v| v == var)?;
        self.rows.get(row)?.get(col)
    }

    /// Plain-text table, columns padded.
    pub fn to_text(&self) -> String {
        let cells: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| r.iter().map(value_text).collect())
            .collect();
        let mut width: Vec<usize> = self.variables.iter().map(|v| v.len() + 1).collect();
        for r in &cells {
            for (w, c) in width.iter_mut().zip(r) {
                *w = (*w).max(c.len());
            }
        }
        let mut out = String::new();
        let line = |out: &mut String, cols: Vec<String>| {
            let padded: Vec<String> = cols
                .iter()
                .zip(&width)
                .map(|(c, w)| format!("{c:<w$}"))
                .collect();
            let _ = writeln!(out, "{}", padded.join("  ").trim_end());
        };
        line(
            &mut out,
            self.variables.iter().map(|v| format!("?{v}")).collect(),
        );
        line(&mut out, width.iter().map(|w| "-".repeat(*w)).collect());
        for r in cells {
            line(&mut out, r);
        }
        let _ = writeln!(out, "({} rows)", self.rows.len());
        out
    }
}

fn value_text(v: &Value) -> String {
    match v {
        Value::Name(s) | Value::Text(s) => s.clone(),
        Value::Number(n) => {
            if n.fract() == 0.0 && n.abs() < 1e15 {
                format!("{n:.0}")
            } else {
                format!("{n:.4}")
            }
        }
        Value::Unbound => String::new(),
    }
}

/// Convert an oxigraph term like [`crate::QueryFile::run`] does.
pub(crate) fn term_value(t: &Term) -> Value {
    match t {
        Term::NamedNode(n) => Value::Name(local_name(n.as_str()).to_string()),
        Term::BlankNode(b) => Value::Text(format!("_:{}", b.as_str())),
        Term::Literal(l) => literal_value(l.value(), l.datatype().as_str()),
        #[allow(unreachable_patterns)]
        _ => Value::Text(t.to_string()),
    }
}

/// A literal as a number if its datatype is numeric, else text.
pub(crate) fn literal_value(value: &str, datatype: &str) -> Value {
    let numeric = datatype
        .strip_prefix("http://www.w3.org/2001/XMLSchema#")
        .is_some_and(|l| {
            matches!(
                l,
                "double" | "float" | "decimal" | "integer" | "int" | "long" | "nonNegativeInteger"
            )
        });
    match value.parse::<f64>() {
        Ok(n) if numeric => Value::Number(n),
        _ => Value::Text(value.to_string()),
    }
}

/// The objects of one scene, deduplicated (highest confidence per class),
/// confidences clamped to 0..1, zero or NaN confidence dropped, sorted by class.
fn scene_objects(objects: &[(String, f32)]) -> Result<BTreeMap<&str, f64>, KnowledgeError> {
    let mut seen: BTreeMap<&str, f64> = BTreeMap::new();
    for (class, conf) in objects {
        check_class_name(class)?;
        let c = f64::from(*conf);
        if c.is_nan() || c <= 0.0 {
            continue;
        }
        let c = c.min(1.0);
        let e = seen.entry(class.as_str()).or_insert(0.0);
        *e = e.max(c);
    }
    Ok(seen)
}

/// Round increments so the stored counts stay short and exact in decimal.
fn inc_literal(x: f64) -> String {
    format!("{:.6}e0", x)
}

/// Counter increments of one or more scenes, summed per evidence node (so a
/// batch of scenes costs one update per counter, not one per scene).
#[derive(Default)]
struct Increments {
    /// node IRI -> (class of the node, its other properties, increment)
    by_node: BTreeMap<String, (&'static str, String, f64)>,
}

impl Increments {
    fn add(&mut self, node: String, kind: &'static str, props: String, inc: f64) {
        self.by_node.entry(node).or_insert((kind, props, 0.0)).2 += inc;
    }

    /// Add one scene; `false` when it holds nothing to record.
    fn scene(
        &mut self,
        objects: &[(String, f32)],
        zone: Option<&str>,
    ) -> Result<bool, KnowledgeError> {
        let seen = scene_objects(objects)?;
        if let Some(z) = zone {
            check_class_name(z)?;
        }
        if seen.is_empty() && zone.is_none() {
            return Ok(false);
        }
        self.add(
            format!("{LEARNED_NODE}scenes"),
            "SceneCount",
            String::new(),
            1.0,
        );
        for (class, c) in &seen {
            self.add(
                format!("{LEARNED_NODE}seen/{class}"),
                "Sighting",
                format!("; gs:object gs:{class} "),
                *c,
            );
        }
        let list: Vec<(&str, f64)> = seen.iter().map(|(k, v)| (*k, *v)).collect();
        for (i, (a, ca)) in list.iter().enumerate() {
            for (b, cb) in &list[i + 1..] {
                self.add(
                    format!("{LEARNED_NODE}CoLocatedWith/{a}/{b}"),
                    "Evidence",
                    format!(
                        "; gs:relation gs:CoLocatedWith ; gs:subject gs:{a} ; gs:object gs:{b} "
                    ),
                    ca.min(*cb),
                );
            }
        }
        if let Some(z) = zone {
            self.add(
                format!("{LEARNED_NODE}zone/{z}"),
                "ZoneVisit",
                format!("; gs:object gs:{z} "),
                1.0,
            );
            for (class, c) in &seen {
                self.add(
                    format!("{LEARNED_NODE}LocatedAt/{class}/{z}"),
                    "Evidence",
                    format!(
                        "; gs:relation gs:LocatedAt ; gs:subject gs:{class} ; gs:object gs:{z} "
                    ),
                    *c,
                );
            }
        }
        Ok(true)
    }

    /// The old count is read by an aggregate, not `OPTIONAL`: Virtuoso 7.2
    /// gives an update whose WHERE is a lone `OPTIONAL` no solution, so it
    /// inserted nothing.
    fn update(&self, g: &str) -> Option<String> {
        if self.by_node.is_empty() {
            return None;
        }
        let ops: Vec<String> = self
            .by_node
            .iter()
            .map(|(node, (kind, props, inc))| {
                format!(
                    "DELETE {{ GRAPH <{g}> {{ <{node}> gs:count ?old }} }}
INSERT {{ GRAPH <{g}> {{ <{node}> a gs:{kind} {props}; gs:count ?new }} }}
WHERE {{ {{ SELECT (MAX(?c) AS ?old) WHERE {{ GRAPH <{g}> {{ <{node}> gs:count ?c }} }} }} BIND(COALESCE(?old, 0.0e0) + {} AS ?new) }}",
                    inc_literal(*inc)
                )
            })
            .collect();
        Some(format!(
            "PREFIX gs: <https://geosem.dev/ontology#>\n{}",
            ops.join(" ;\n")
        ))
    }
}

/// One SPARQL UPDATE for several scenes, as if each were recorded in turn
/// (counters are sums). A bad class name in any scene records nothing.
pub(crate) fn scenes_update(scenes: &[SceneEvidence]) -> Result<Option<String>, KnowledgeError> {
    scenes_update_into(scenes, LEARNED_GRAPH)
}

/// [`scenes_update`] into the named graph `graph` (a robot's graph,
/// [`robot_graph`]).
pub(crate) fn scenes_update_into(
    scenes: &[SceneEvidence],
    graph: &str,
) -> Result<Option<String>, KnowledgeError> {
    let mut inc = Increments::default();
    for (objects, zone) in scenes {
        inc.scene(objects, zone.as_deref())?;
    }
    Ok(inc.update(graph))
}

/// The learned graph of robot `robot` on a shared server:
/// `<https://geosem.dev/graph/learned/ROBOT>`. Each robot writes only its
/// own graph, so robots learning at once never update one counter (no
/// update is lost between them); the blend queries read the sum over every
/// learned graph. A robot id is 1 to 64 letters, digits, `.`, `_` or `-`.
pub fn robot_graph(robot: &str) -> Result<String, KnowledgeError> {
    let ok = !robot.is_empty()
        && robot.len() <= 64
        && robot
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if !ok {
        return Err(KnowledgeError::Name {
            name: robot.to_string(),
        });
    }
    Ok(format!("{LEARNED_GRAPH}/{robot}"))
}

/// One scene for the SPARQL UPDATE that records scenes (`scenes_update`): (class, confidence) seen, believed zone.
pub type SceneEvidence = (Vec<(String, f32)>, Option<String>);

/// The blended belief in one relation statement.
#[derive(Debug, Clone, PartialEq)]
pub struct Blend {
    pub relation: Relation,
    pub subject: String,
    pub object: String,
    /// The largest prior statement, 0 if none.
    pub prior: f64,
    /// Learned evidence `k` (confidence-weighted scenes that support it).
    pub count: f64,
    /// Learned trials `n` (equal to `count`: see the module docs).
    pub trials: f64,
    /// `(W * prior + count) / (W + trials)`.
    pub probability: f64,
}

/// The blend formula, as in the module docs and `blended_relations.rq`.
pub fn blend(prior: f64, count: f64, trials: f64) -> f64 {
    (PRIOR_WEIGHT * prior + count) / (PRIOR_WEIGHT + trials)
}

/// A prior statement, for `explain`.
#[derive(Debug, Clone, PartialEq)]
pub struct PriorStatement {
    pub relation: Relation,
    pub subject: String,
    pub object: String,
    pub probability: f64,
    pub source: String,
}

/// Everything the store believes about an object and a target.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RelationExplanation {
    pub priors: Vec<PriorStatement>,
    pub blends: Vec<Blend>,
    /// Scenes processed so far (all zones).
    pub scenes: f64,
}

impl RelationExplanation {
    pub fn to_text(&self, object: &str, target: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "{object} -> {target}: prior statements");
        if self.priors.is_empty() {
            let _ = writeln!(out, "  (none)");
        }
        for p in &self.priors {
            let _ = writeln!(
                out,
                "  {}({}, {}) = {:.3}  [{}]",
                p.relation, p.subject, p.object, p.probability, p.source
            );
        }
        let _ = writeln!(
            out,
            "learned evidence ({} scenes processed) and final probability, p = ({PRIOR_WEIGHT} * prior + k) / ({PRIOR_WEIGHT} + n):",
            value_text(&Value::Number(self.scenes))
        );
        if self.blends.is_empty() {
            let _ = writeln!(out, "  (no relation)");
        }
        for b in &self.blends {
            let _ = writeln!(
                out,
                "  {}({}, {}): prior {:.3}, k = {:.2}, n = {:.2} -> p = {:.3}",
                b.relation, b.subject, b.object, b.prior, b.count, b.trials, b.probability
            );
        }
        out
    }
}

/// Turn the rows of [`BLEND_QUERY`] into blends (rows with an unknown
/// relation are skipped).
pub(crate) fn blends_from_table(t: &Table) -> Vec<Blend> {
    let mut out = Vec::new();
    for i in 0..t.rows.len() {
        let name = |v: &str| t.get(i, v).and_then(Value::as_str).map(str::to_string);
        let num = |v: &str| t.get(i, v).and_then(Value::as_f64).unwrap_or(0.0);
        let (Some(r), Some(s), Some(o)) = (name("relation"), name("subject"), name("object"))
        else {
            continue;
        };
        let Some(relation) = Relation::from_name(&r) else {
            continue;
        };
        out.push(Blend {
            relation,
            subject: s,
            object: o,
            prior: num("prior"),
            count: num("count"),
            trials: num("trials"),
            probability: num("probability"),
        });
    }
    out
}

/// `VALUES` clause binding variables to geosem names, appended to a query.
pub(crate) fn values_clause(bind: &[(&str, &str)]) -> Result<String, KnowledgeError> {
    let mut vars = String::new();
    let mut vals = String::new();
    for (var, local) in bind {
        check_class_name(local)?;
        let _ = write!(vars, "?{var} ");
        let _ = write!(vals, "<{}> ", gs(local));
    }
    Ok(format!("\nVALUES ({vars}) {{ ({vals}) }}\n"))
}

/// The SPARQL that lists prior statements between two classes, with sources.
pub(crate) fn prior_statements_query(a: &str, b: &str) -> Result<String, KnowledgeError> {
    check_class_name(a)?;
    check_class_name(b)?;
    Ok(format!(
        "PREFIX gs: <https://geosem.dev/ontology#>
SELECT ?relation ?subject ?object ?probability ?source WHERE {{
  VALUES ?relation {{ gs:LocatedAt gs:CoLocatedWith gs:LocatedOnTopOf gs:OcclusionBy }}
  ?st a ?relation ; gs:subject ?subject ; gs:object ?object ; gs:probability ?probability .
  OPTIONAL {{ ?st gs:source ?source }}
  FILTER ((?subject = gs:{a} && ?object = gs:{b}) || (?subject = gs:{b} && ?object = gs:{a}))
}} ORDER BY ?relation ?subject DESC(?probability)"
    ))
}

/// [`BLEND_QUERY`] with `values` (a `VALUES` block) first in its outer
/// `WHERE`: Virtuoso 7.2 ignores a `VALUES` block after the query (it
/// answered every key, relabelled with the bound one).
pub(crate) fn blend_query_with(values: &str) -> String {
    match BLEND_QUERY.find("WHERE {") {
        Some(at) => {
            let at = at + "WHERE {".len();
            format!("{}\n  {values}{}", &BLEND_QUERY[..at], &BLEND_QUERY[at..])
        }
        None => format!("{BLEND_QUERY}\n{values}\n"),
    }
}

/// The SPARQL for the blends between two classes, both directions.
pub(crate) fn explain_blend_query(a: &str, b: &str) -> Result<String, KnowledgeError> {
    check_class_name(a)?;
    check_class_name(b)?;
    Ok(blend_query_with(&format!(
        "VALUES (?subject ?object) {{ (<{ga}> <{gb}>) (<{gb}> <{ga}>) }}",
        ga = gs(a),
        gb = gs(b)
    )))
}

/// The SPARQL for the number of scenes processed.
/// (Summed over the learned graphs: every robot's on a server.)
pub const SCENES_QUERY: &str = "SELECT (SUM(?c) AS ?scenes) WHERE { GRAPH ?g { <https://geosem.dev/learned/scenes> <https://geosem.dev/ontology#count> ?c } FILTER(?g = <https://geosem.dev/graph/learned> || STRSTARTS(STR(?g), \"https://geosem.dev/graph/learned/\")) }";

/// Build an explanation from the three result tables.
pub(crate) fn explanation_from(
    priors: &Table,
    blends: &Table,
    scenes: &Table,
) -> RelationExplanation {
    let mut e = RelationExplanation {
        scenes: scenes
            .get(0, "scenes")
            .and_then(Value::as_f64)
            .unwrap_or(0.0),
        blends: blends_from_table(blends),
        ..RelationExplanation::default()
    };
    // A CoLocatedWith pair appears in both directions: keep one.
    e.blends.dedup_by(|b, a| {
        a.relation == b.relation
            && a.relation.is_symmetric()
            && a.subject == b.object
            && a.object == b.subject
    });
    for i in 0..priors.rows.len() {
        let name = |v: &str| priors.get(i, v).and_then(Value::as_str).map(str::to_string);
        let (Some(r), Some(subject), Some(object)) =
            (name("relation"), name("subject"), name("object"))
        else {
            continue;
        };
        let Some(relation) = Relation::from_name(&r) else {
            continue;
        };
        e.priors.push(PriorStatement {
            relation,
            subject,
            object,
            probability: priors
                .get(i, "probability")
                .and_then(Value::as_f64)
                .unwrap_or(0.0),
            source: name("source").unwrap_or_default(),
        });
    }
    e
}

fn learned_graph() -> NamedNode {
    NamedNode::new_unchecked(LEARNED_GRAPH)
}

// What [`Knowledge`]'s learning methods do (the one `impl Knowledge` block
// is in crate::store); each function is documented on its method.

/// [`Knowledge::select`].
pub(crate) fn select(k: &Knowledge, origin: &Path, sparql: &str) -> Result<Table, KnowledgeError> {
    if let Some(endpoint) = k.endpoint() {
        return endpoint.select(sparql);
    }
    let prepared = SparqlEvaluator::new()
        .parse_query(sparql)
        .map_err(|e| crate::query::syntax_error(origin, e))?;
    let eval = |source| KnowledgeError::Evaluation {
        location: Location::file(origin),
        source,
    };
    let results = prepared.on_store(&k.store()).execute().map_err(eval)?;
    let QueryResults::Solutions(solutions) = results else {
        return Err(KnowledgeError::Query {
            location: Location::file(origin),
            message: "expected a SELECT query".into(),
        });
    };
    let variables: Vec<String> = solutions
        .variables()
        .iter()
        .map(|v| v.as_str().to_string())
        .collect();
    let mut rows = Vec::new();
    for s in solutions {
        let s = s.map_err(eval)?;
        rows.push(
            variables
                .iter()
                .map(|v| s.get(v.as_str()).map_or(Value::Unbound, term_value))
                .collect(),
        );
    }
    Ok(Table { variables, rows })
}

/// [`Knowledge::update_relations_batch`].
pub(crate) fn update_relations_batch(
    k: &Knowledge,
    scenes: &[SceneEvidence],
) -> Result<(), KnowledgeError> {
    let graph = k
        .endpoint()
        .map_or(LEARNED_GRAPH, SparqlEndpoint::learned_graph);
    let Some(update) = scenes_update_into(scenes, graph)? else {
        return Ok(());
    };
    match (k.endpoint(), k.journal_state()) {
        (Some(endpoint), Some(journal)) => {
            journal.send_or_keep(endpoint, scenes, || endpoint.update(&update))
        }
        _ => k.update(Path::new("<updateRelations>"), &update),
    }
}

/// [`Knowledge::blended`].
pub(crate) fn blended(
    k: &Knowledge,
    relation: Relation,
    subject: &str,
    object: &str,
) -> Result<Blend, KnowledgeError> {
    let q = blend_query_with(&values_clause(&[
        ("relation", relation.local_name()),
        ("subject", subject),
        ("object", object),
    ])?);
    let t = match k.endpoint() {
        // Full precision on every server; from the kept rows when degraded.
        Some(endpoint) => {
            let variables: Vec<String> = BLEND_COLUMNS.map(String::from).to_vec();
            let rows = k.read_remote(endpoint, &q, &variables)?;
            Table { variables, rows }
        }
        None => k.select(Path::new("knowledge/queries/blended_relations.rq"), &q)?,
    };
    Ok(blends_from_table(&t).into_iter().next().unwrap_or(Blend {
        relation,
        subject: subject.to_string(),
        object: object.to_string(),
        prior: 0.0,
        count: 0.0,
        trials: 0.0,
        probability: 0.0,
    }))
}

/// [`Knowledge::explain`].
pub(crate) fn explain(
    k: &Knowledge,
    object: &str,
    target: &str,
) -> Result<RelationExplanation, KnowledgeError> {
    let origin = Path::new("<explain>");
    let priors = k.select(origin, &prior_statements_query(object, target)?)?;
    let blends = k.select(origin, &explain_blend_query(object, target)?)?;
    let scenes = k.select(origin, SCENES_QUERY)?;
    Ok(explanation_from(&priors, &blends, &scenes))
}

/// [`Knowledge::reset_learned`].
pub(crate) fn reset_learned(k: &Knowledge) -> Result<(), KnowledgeError> {
    if let Some(endpoint) = k.endpoint() {
        return endpoint.reset_learned();
    }
    k.write(|s| s.clear_graph(NamedNodeRef::new_unchecked(LEARNED_GRAPH)))
}

/// The learned graph as it is now (one consistent version of the store).
pub(crate) fn learned_snapshot(k: &Knowledge) -> Result<LearnedGraph, KnowledgeError> {
    if let Some(endpoint) = k.endpoint() {
        return Err(endpoint.in_endpoint("the learned graph"));
    }
    let g = learned_graph();
    let quads = k
        .store()
        .quads_for_pattern(None, None, None, Some(GraphNameRef::NamedNode(g.as_ref())))
        .collect::<Result<Vec<Quad>, _>>()?;
    LearnedGraph::from_quads(&quads)
}

/// [`Knowledge::save_learned`].
pub(crate) fn save_learned(k: &Knowledge, path: &Path) -> Result<Saved, KnowledgeError> {
    let mut loaded = k.learned_baselines();
    let mine = learned_snapshot(k)?;
    let _lock = learned_file::lock(path)?;
    learned_file::clean_stale_temps(path);
    let (merged, merged_scenes) = match loaded.get(path) {
        None => (mine.clone(), 0.0),
        Some(base) => match read_learned(path)? {
            None => (LearnedGraph::default().merged(base, &mine), 0.0),
            Some(disk) => {
                let others = (disk.scenes() - base.scenes()).max(0.0);
                (disk.merged(base, &mine), others)
            }
        },
    };
    write_atomic(path, merged.to_text().as_bytes())?;
    // The next save adds only what is learned after this one.
    loaded.insert(path.to_path_buf(), mine);
    Ok(Saved {
        path: path.to_path_buf(),
        merged_scenes,
    })
}

/// [`Knowledge::load_learned`].
pub(crate) fn load_learned(k: &mut Knowledge, path: &Path) -> Result<bool, KnowledgeError> {
    if let Some(endpoint) = k.endpoint() {
        return Err(endpoint.in_endpoint(&format!("{}: a learned file", path.display())));
    }
    let (quads, graph) = match std::fs::read_to_string(path) {
        Ok(text) => LearnedGraph::parse(path, &text)?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            k.learned_baselines()
                .insert(path.to_path_buf(), LearnedGraph::default());
            return Ok(false);
        }
        Err(source) => {
            return Err(KnowledgeError::Io {
                location: Location::file(path),
                source,
            })
        }
    };
    k.reset_learned()?;
    k.write(|s| s.extend(quads))?;
    k.learned_baselines().insert(path.to_path_buf(), graph);
    Ok(true)
}

/// The learned file at `path` as it is on disk now, `None` if there is none.
fn read_learned(path: &Path) -> Result<Option<LearnedGraph>, KnowledgeError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(LearnedGraph::parse(path, &text)?.1)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(source) => Err(KnowledgeError::Io {
            location: Location::file(path),
            source,
        }),
    }
}

/// Where the learned graph lives unless told otherwise: `$GEOSEM_LEARNED`,
/// else `.geosem/learned.nt` in the current directory.
pub fn default_learned_path() -> PathBuf {
    std::env::var_os("GEOSEM_LEARNED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(".geosem").join("learned.nt"))
}
