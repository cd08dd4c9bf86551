//! The snapshot of facts one decision sees, and its evaluation: the engine
//! builds a [`Snapshot`] from the frame and the GeoSem map; fixtures write one
//! by hand. [`evaluate`] loads it and the knowledge rows into a fresh ascent
//! program, runs it, and picks the winning candidate. The knowledge rows
//! are the same every decision: [`PreparedKnowledge`] converts them into
//! the program's column types once (interning every name through a global
//! lock, 369 rows, was a third of the rules' time), and
//! [`evaluate_prepared`] copies the converted tuples in.
//! [`evaluate_interpreted`] hands the same tuples to the rules interpreter
//! instead (`geosem rules test` on an edited rules file).

use crate::interpreted::InterpretedRules;
use crate::policy::{intern, FactFmt, PolicyProgram, RowError, F};
use geosem_knowledge::Value;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A detection placed in a scene area.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaDetection {
    pub class: String,
    pub confidence: f64,
    pub area: String,
    /// Centre of the box across the image, 0..1; the middle of its area
    /// when not given.
    #[serde(default)]
    pub x: Option<f64>,
    /// How new the ground toward it is: the unvisited part of the map cells
    /// along its bearing (1 when not given).
    #[serde(default)]
    pub novelty: Option<f64>,
    /// Estimated distance, metres, from the box size and the class's
    /// typical size (none for a box of no size).
    #[serde(default)]
    pub distance: Option<f64>,
    /// The track of the target's sightings this detection belongs to
    /// (engine/src/sightings.rs; target classes only).
    #[serde(default)]
    pub track: Option<i64>,
    /// The box touches the top of the image.
    #[serde(default)]
    pub at_top: bool,
}

/// The facts of one decision, apart from knowledge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Snapshot {
    pub target: String,
    pub detections: Vec<AreaDetection>,
    /// Scene areas left to right with the action that heads into each.
    pub areas: Vec<(String, String)>,
    /// Free space per area, metres.
    pub free: BTreeMap<String, f64>,
    /// The last action and its outcome (`start`, `moved`, `blocked`).
    pub last: Option<(String, String)>,
    /// (headings seen here, headings in a full turn, scanned nearby 0/1).
    pub scan: (i64, i64, i64),
    pub plan_step: Option<(String, String)>,
    pub target_memory: Option<String>,
    pub recent_landmark: Option<f64>,
    pub steps_since_backtrack: i64,
    /// (x, y, heading, score, path length)
    pub backtrack_candidates: Vec<(i64, i64, i64, f64, i64)>,
    pub best_heading: Option<(String, f64)>,
    pub ahead_visited: bool,
    pub frontier: i64,
    /// The next step toward the nearest unseen floor of the floor grid and
    /// the seconds the whole way takes (none: no such place is reachable).
    pub explore: Option<(String, f64)>,
    /// The next step of the cheapest way to a place near the target's
    /// estimated position, facing it, and the seconds it takes (the target
    /// was seen and its distance estimated).
    pub approach: Option<(String, f64)>,
    /// The rule that chose the last action.
    pub last_rule: Option<String>,
    /// Rotations in a row since the robot last moved.
    pub spins: i64,
    /// Earlier decisions at this very place and heading.
    pub state_visits: i64,
    /// The last step forward lost the target over the top edge of the view,
    /// where it was estimated this many metres away.
    pub lost_above: Option<f64>,
    /// The stream window's target sightings: (frames ago, track, pose),
    /// this frame's included (`frames ago` 0).
    pub sightings: Vec<(i64, i64, i64)>,
    /// The stream window's frames: (frames ago, pose), poses numbered as in
    /// `sightings`; a frame without the target is here only.
    pub frames: Vec<(i64, i64)>,
    /// Target tracks a step nearer lost over the top of the view, and the
    /// distance (metres) each was estimated at when lost.
    pub hidden_nearer: Vec<(i64, f64)>,
}

impl Default for Snapshot {
    fn default() -> Self {
        let [left, middle, right] = crate::names::AREAS;
        Snapshot {
            target: String::new(),
            detections: Vec::new(),
            areas: vec![
                (left.into(), "rotate_left".into()),
                (middle.into(), "forward".into()),
                (right.into(), "rotate_right".into()),
            ],
            free: [(left, 3.0), (middle, 3.0), (right, 3.0)]
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
            last: None,
            scan: (1, 8, 1),
            plan_step: None,
            target_memory: None,
            recent_landmark: None,
            steps_since_backtrack: 0,
            backtrack_candidates: Vec::new(),
            best_heading: None,
            ahead_visited: false,
            frontier: 10,
            explore: None,
            approach: None,
            last_rule: None,
            spins: 0,
            state_visits: 0,
            lost_above: None,
            sightings: Vec::new(),
            frames: Vec::new(),
            hidden_nearer: Vec::new(),
        }
    }
}

/// The knowledge side of the facts: rows per relation, from the queries
/// (and, in fixtures, overrides).
pub type KnowledgeRows = BTreeMap<String, Vec<Vec<Value>>>;

/// One candidate action the rules proposed.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub priority: i64,
    /// An action name, or a pseudo-action (`bypass`, `backtrack`).
    pub action: String,
    pub rule: String,
    pub score: f64,
    pub because: String,
}

/// What one run of the rules produced: by the compiled program, or by the
/// interpreter ([`evaluate_interpreted`]).
pub struct Evaluation {
    /// The compiled program, run; for an interpreted run it holds the input
    /// relations only, and [`Evaluation::rows`] reads the interpreter's.
    pub program: PolicyProgram,
    /// Every candidate, best first.
    pub candidates: Vec<Candidate>,
    /// The relations the interpreter derived (none: the compiled program ran).
    pub(crate) interpreted: Option<Box<geosem_dl::interp::Derived>>,
}

impl Evaluation {
    pub fn winner(&self) -> Option<&Candidate> {
        self.candidates.first()
    }
    /// The single value of a one-column numeric relation (`landmark`, `semantic`).
    pub fn scalar(&self, relation: &str) -> Option<f64> {
        let rows = self.rows(relation)?;
        rows.first()?.first()?.parse().ok()
    }
    /// The tuples of a relation as values, from whichever evaluator ran.
    pub fn values(&self, relation: &str) -> Option<Vec<Vec<geosem_dl::interp::Value>>> {
        match &self.interpreted {
            None => self.program.values(relation),
            Some(d) => Some(d.rows(relation)?.to_vec()),
        }
    }
    /// The tuples of a relation, each column formatted as text (as
    /// `PolicyProgram::rows`), from whichever evaluator ran.
    pub fn rows(&self, relation: &str) -> Option<Vec<Vec<String>>> {
        match &self.interpreted {
            None => self.program.rows(relation),
            Some(d) => Some(
                d.rows(relation)?
                    .iter()
                    .map(|t| t.iter().map(fact_fmt).collect())
                    .collect(),
            ),
        }
    }
}

/// An interpreter value printed as the compiled program's column is.
fn fact_fmt(v: &geosem_dl::interp::Value) -> String {
    use geosem_dl::interp::Value;
    match v {
        Value::Number(n) => n.fact_fmt(),
        Value::Float(f) => F(*f).fact_fmt(),
        Value::Str(s) => s.to_string(),
    }
}

/// A relation fact could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FactError {
    #[error("relation `{relation}`: {source}")]
    Row {
        relation: String,
        #[source]
        source: RowError,
    },
    /// The interpreted rules do not take the engine's facts (a relation a
    /// query fills changed its columns: a rebuild converts the rows anew).
    #[error("the rules file, interpreted: {0}")]
    Interpreted(#[from] geosem_dl::interp::InputError),
}

/// Knowledge rows converted into the program's column types, once.
pub struct PreparedKnowledge {
    /// A program holding only the converted rows (never run).
    program: PolicyProgram,
    /// The relations that have rows, in the order [`evaluate`] loads them.
    relations: Vec<String>,
}

impl PreparedKnowledge {
    pub fn new(knowledge: &KnowledgeRows) -> Result<PreparedKnowledge, FactError> {
        let mut program = PolicyProgram::default();
        for (relation, rows) in knowledge {
            program
                .push_rows(relation, rows)
                .map_err(|source| FactError::Row {
                    relation: relation.clone(),
                    source,
                })?;
        }
        Ok(PreparedKnowledge {
            program,
            relations: knowledge.keys().cloned().collect(),
        })
    }
}

impl std::fmt::Debug for PreparedKnowledge {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedKnowledge")
            .field("relations", &self.relations)
            .finish_non_exhaustive()
    }
}

/// Build the program from the facts, run it, rank the candidates.
pub fn evaluate(
    snap: &Snapshot,
    knowledge: &KnowledgeRows,
    params: &BTreeMap<String, f64>,
) -> Result<Evaluation, FactError> {
    evaluate_prepared(snap, &PreparedKnowledge::new(knowledge)?, params)
}

/// [`evaluate`] with the knowledge rows converted beforehand: the same
/// tuples in the same order, so the same evaluation.
pub fn evaluate_prepared(
    snap: &Snapshot,
    knowledge: &PreparedKnowledge,
    params: &BTreeMap<String, f64>,
) -> Result<Evaluation, FactError> {
    let mut p = loaded(snap, knowledge, params);
    p.run();
    let candidates = ranked(&p);
    Ok(Evaluation {
        program: p,
        candidates,
        interpreted: None,
    })
}

/// [`evaluate_prepared`] by the interpreter: the same input tuples, in the
/// same order, run by `rules` instead of the compiled program.
pub fn evaluate_interpreted(
    snap: &Snapshot,
    knowledge: &PreparedKnowledge,
    params: &BTreeMap<String, f64>,
    rules: &InterpretedRules,
) -> Result<Evaluation, FactError> {
    let p = loaded(snap, knowledge, params);
    // The engine's contract fixes the input relations: the edited file has
    // the same ones (the checks said so), filled by the same loading.
    let inputs: Vec<(String, Vec<Vec<geosem_dl::interp::Value>>)> = rules
        .program()
        .relations()
        .iter()
        .filter(|r| r.input)
        .filter_map(|r| Some((r.name.clone(), p.values(&r.name)?)))
        .collect();
    let derived = rules.program().run(&inputs)?;
    let candidates = rank(
        derived
            .rows("candidate")
            .unwrap_or_default()
            .iter()
            .filter_map(|t| candidate(t))
            .collect(),
    );
    Ok(Evaluation {
        program: p,
        candidates,
        interpreted: Some(Box::new(derived)),
    })
}

/// A `candidate(priority, action, rule, score, because)` tuple of the
/// interpreter (the checker holds it to these column types).
fn candidate(t: &[geosem_dl::interp::Value]) -> Option<Candidate> {
    use geosem_dl::interp::Value;
    match t {
        [Value::Number(priority), Value::Str(action), Value::Str(rule), Value::Float(score), Value::Str(because)] => {
            Some(Candidate {
                priority: *priority,
                action: action.to_string(),
                rule: rule.to_string(),
                score: *score,
                because: because.to_string(),
            })
        }
        _ => None,
    }
}

/// A program holding the facts of `snap`, the parameters and the knowledge
/// rows, not run.
fn loaded(
    snap: &Snapshot,
    knowledge: &PreparedKnowledge,
    params: &BTreeMap<String, f64>,
) -> PolicyProgram {
    let mut p = PolicyProgram::default();
    load_frame(&mut p, snap);
    load_state(&mut p, snap, params);
    for relation in &knowledge.relations {
        // Every relation here was pushed into `knowledge.program` by name.
        p.copy_rows(&knowledge.program, relation);
    }
    p
}

/// The frame's facts: the target, the detections, the areas and their
/// free space.
fn load_frame(p: &mut PolicyProgram, snap: &Snapshot) {
    let s = |x: &str| intern(x);
    p.target.push((s(&snap.target),));
    let n_areas = snap.areas.len().max(1) as f64;
    for (i, d) in snap.detections.iter().enumerate() {
        let x = d.x.unwrap_or_else(|| {
            let k = snap
                .areas
                .iter()
                .position(|(a, _)| *a == d.area)
                .unwrap_or(0);
            (k as f64 + 0.5) / n_areas
        });
        p.det
            .push((i as i64, s(&d.class), F(d.confidence), s(&d.area), F(x)));
        p.novelty.push((i as i64, F(d.novelty.unwrap_or(1.0))));
        if let Some(dist) = d.distance {
            p.det_distance.push((i as i64, F(dist)));
        }
        if let Some(t) = d.track {
            p.det_track.push((i as i64, t));
        }
        if d.at_top {
            p.det_at_top.push((i as i64,));
        }
    }
    for (i, (name, toward)) in snap.areas.iter().enumerate() {
        p.area.push((s(name), i as i64, s(toward)));
    }
    for (a, d) in &snap.free {
        p.free.push((s(a), F(*d)));
    }
}

/// The facts of the robot's state: the last action, the parameters, the
/// map, the plans and the stream window.
fn load_state(p: &mut PolicyProgram, snap: &Snapshot, params: &BTreeMap<String, f64>) {
    let s = |x: &str| intern(x);
    if let Some((a, o)) = &snap.last {
        p.last.push((s(a), s(o)));
    }
    for (k, v) in params {
        p.param.push((s(k), F(*v)));
    }
    p.scan.push(snap.scan);
    if let Some((a, plan)) = &snap.plan_step {
        p.plan_step.push((s(a), s(plan)));
    }
    if let Some(a) = &snap.target_memory {
        p.target_memory.push((s(a),));
    }
    if let Some(b) = snap.recent_landmark {
        p.recent_landmark.push((F(b),));
    }
    p.steps_since_backtrack.push((snap.steps_since_backtrack,));
    for &(x, y, h, score, len) in &snap.backtrack_candidates {
        p.backtrack_candidate.push((x, y, h, F(score), len));
    }
    if let Some((a, score)) = &snap.best_heading {
        p.best_heading.push((s(a), F(*score)));
    }
    p.ahead_visited.push((snap.ahead_visited as i64,));
    p.frontier.push((snap.frontier,));
    if let Some((a, cost)) = &snap.approach {
        p.approach_path.push((s(a), F(*cost)));
    }
    if let Some(r) = &snap.last_rule {
        p.last_rule.push((s(r),));
    }
    p.spins.push((snap.spins,));
    p.state_visits.push((snap.state_visits,));
    if let Some(d) = snap.lost_above {
        p.lost_above.push((F(d),));
    }
    for &(track, d) in &snap.hidden_nearer {
        p.hidden_nearer.push((track, F(d)));
    }
    for &(age, track, pose) in &snap.sightings {
        p.recent_sighting.push((age, track, pose));
    }
    for &(age, pose) in &snap.frames {
        p.recent_frame.push((age, pose));
    }
    if let Some((a, cost)) = &snap.explore {
        p.explore_step.push((s(a), F(*cost)));
    }
}

/// The candidates the rules proposed, best first.
fn ranked(p: &PolicyProgram) -> Vec<Candidate> {
    let candidates: Vec<Candidate> = p
        .candidate
        .iter()
        .map(|(priority, action, rule, score, because)| Candidate {
            priority: *priority,
            action: action.to_string(),
            rule: rule.to_string(),
            score: score.0,
            because: because.clone(),
        })
        .collect();
    rank(candidates)
}

/// `candidates` best first.
fn rank(mut candidates: Vec<Candidate>) -> Vec<Candidate> {
    // Highest priority, then highest score; the rest by name so a tie is
    // settled the same way every run.
    candidates.sort_by(|a, b| {
        b.priority
            .cmp(&a.priority)
            .then(b.score.total_cmp(&a.score))
            .then(a.rule.cmp(&b.rule))
            .then(a.action.cmp(&b.action))
    });
    candidates
}
