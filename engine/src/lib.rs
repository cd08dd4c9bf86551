//! geosem-engine: the reasoning core of geosem.
//!
//! Give it what the robot perceived in a frame (an [`Observation`], or an RGB
//! image through a [`Perception`]) and the outcome of the last action; get
//! back a [`Decision`]: the next discrete action and why it was chosen. The
//! policy is data: Datalog rules (`rules/policy.dl`, compiled by `build.rs`)
//! over facts about detections, zones, the GeoSem map and the knowledge
//! relations that SPARQL queries (`rules/queries/*.rq`) read from the
//! ontology. The engine knows nothing of simulators or ROS.

mod camera;
mod config;
mod course;
mod decision;
mod engine;
mod executor;
mod facts;
pub mod fixtures;
mod frame;
mod grid;
mod interpreted;
mod learner;
mod map;
mod names;
mod params;
mod perception;
mod planner;
mod policy;
mod queries;
mod scene;
mod scene_learning;
mod sightings;
mod stream;
mod tracker;
mod types;

pub use config::{ConfigError, EngineConfig};
pub use decision::{Decision, ExplainedDetection, Explanation, ZoneBelief};
pub use engine::{Engine, EngineError};
pub use facts::{
    evaluate, evaluate_interpreted, evaluate_prepared, AreaDetection, Candidate, Evaluation,
    FactError, KnowledgeRows, PreparedKnowledge, Snapshot,
};
// The knowledge types the engine's own API takes and returns, so that a
// user can name them without depending on geosem-knowledge.
pub use geosem_knowledge::{Knowledge, KnowledgeError, QueryFile, Value};
pub use grid::{ExplorePlan, FloorGrid, State};
pub use interpreted::{InterpretedRules, RulesError};
pub use map::{turns_between, Cell, Distances, GeoSemMap, Plan, EIGHT};
pub use params::{resolve as resolve_params, ParamFile, ParamSpec, ParamsError};
pub use perception::{DetectError, Detector, DetectorChain, FreeSpaceEstimator, Perception};
pub use policy::{rules_built_from, stale_rules, PolicyProgram, RowError, StaleRules, F};
pub use queries::QuerySet;
pub use scene::{SceneArea, SceneLayout};
pub use stream::{DetectionWindow, FilterStats, FrameFilter, Offered, RecentSighting, WindowFrame};
pub use types::{
    Action, BBox, Detection, FreeSpace, Observation, Outcome, Pose, RgbImage, StopReason,
};

/// The classes that count as `target` in the embedded ontology (its
/// subclasses, `target` itself included): what a simulator's success check
/// should accept so that it agrees with the rules ("a Mug is a Cup").
pub fn classes_counting_as(target: &str) -> Vec<String> {
    use std::sync::OnceLock;
    static KNOWLEDGE: OnceLock<Option<(Knowledge, QuerySet)>> = OnceLock::new();
    let Some((k, q)) = KNOWLEDGE
        .get_or_init(|| Some((Knowledge::embedded().ok()?, QuerySet::embedded().ok()?)))
        .as_ref()
    else {
        return vec![target.to_string()];
    };
    let mut out: Vec<String> = q
        .queries()
        .iter()
        .filter(|f| f.name == "target_class")
        .filter_map(|f| f.run(k, &[("target", target)]).ok())
        .flatten()
        .filter_map(|row| row.first().and_then(|v| v.as_str().map(str::to_string)))
        .collect();
    if !out.iter().any(|c| c == target) {
        out.push(target.to_string());
    }
    out.sort();
    out
}

/// Names of the relations of rules/policy.dl.
pub struct PolicyRelations;
impl PolicyRelations {
    pub fn has(name: &str) -> bool {
        PolicyProgram::RELATIONS.iter().any(|(n, _)| *n == name)
    }
}
