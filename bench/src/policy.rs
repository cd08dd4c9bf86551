//! Policies behind one trait, so every one runs the same episodes in the
//! same loop (the simulator's [`geosem_sim::drive`], through
//! [`crate::run::run_policy`]).
//!
//! A policy sees what geosem sees: the rendered RGB ego view and the outcome
//! of its last action, plus the robot's own calibration from the world file
//! (camera, step, rotation), which a real robot also knows. Only the
//! [`Oracle`] reads the world's ground truth (walls, objects), to bound SPL
//! from above.
//!
//! | policy | what it is |
//! |---|---|
//! | `geosem` | the engine: rules/policy.dl over the embedded knowledge |
//! | `geosem-no-knowledge` | the same rules with every relation probability (`rel`, `target_zone`, `located_at`) flattened to one constant and online learning off: what the knowledge buys |
//! | `frontier` | nearest-frontier exploration (Yamauchi 1997) on the engine's own floor grid (`geosem_engine::FloorGrid`), built from the same RGB floor free space, dead-reckoned on the same lattice |
//! | `random` | a random walk |
//! | `oracle` | the shortest lattice path to the nearest success pose (ground truth) |
//!
//! `frontier` and `random` stop the way geosem's rules did before the stop
//! was confirmed over the stream: when the target is detected with
//! confidence >= `found_confidence` (0.5) and the floor free space toward it
//! is at most 0.9 m (or the move toward it is blocked); a glimpse of it
//! (>= `glimpse_confidence`) makes them turn to it and drive toward it
//! first. The rules' own stop (a size-based distance, confirmed over the
//! stream) lives in rules/policy.dl and is evaluated only inside the engine;
//! the baselines keep the rule they were measured with (`Approach`).

use geosem_engine::turns_between;
use geosem_engine::{
    Action, DetectError, Detection, Detector, Engine, EngineConfig, EngineError, FreeSpace,
    FreeSpaceEstimator, KnowledgeRows, Outcome, ParamFile, Pose, QuerySet, SceneLayout, StopReason,
};
use geosem_engine::{FloorGrid, State};
use geosem_engine::{Knowledge, KnowledgeError, Value};
use geosem_freespace::{AppearanceFreeSpace, CameraGeometry};
pub use geosem_sim::EgoView;
use geosem_sim::Lattice;
use geosem_sim::{
    engine_config_for, ColourKeyDetector, ColourKeyOptions, Driver, EngineDriver, EpisodeError,
    FloorSense, Palette, Sim, SimError, World,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{HashSet, VecDeque};
use std::fmt;
use std::str::FromStr;

/// Why a policy could not start or decide.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PolicyError {
    #[error("unknown policy {name:?} (known: {})", known.join(", "))]
    Unknown { name: String, known: Vec<String> },
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Knowledge(#[from] KnowledgeError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("detection failed: {0}")]
    Detect(#[from] DetectError),
    #[error("policy {0}: decide called before start")]
    NotStarted(&'static str),
    #[error(transparent)]
    Episode(EpisodeError),
}

/// The engine driver's errors as the policy's own, with the messages they
/// had before the engine's perception moved into the simulator's driver.
impl From<EpisodeError> for PolicyError {
    fn from(e: EpisodeError) -> PolicyError {
        match e {
            EpisodeError::Detect { source, .. } => PolicyError::Detect(source),
            EpisodeError::Engine(e) => PolicyError::Engine(e),
            EpisodeError::Sim(e) => PolicyError::Sim(e),
            other => PolicyError::Episode(other),
        }
    }
}

/// What a policy is told when an episode starts. `world` is for the robot's
/// calibration (`world.robot`, `world.camera`); only the oracle may read the
/// rest (walls, objects).
pub struct EpisodeStart<'a> {
    pub world: &'a World,
    pub target: &'a str,
    /// Seed for the policy's own randomness.
    pub seed: u64,
    /// Where the free floor comes from (`--free-space`).
    pub free_space: FreeSpaceSource,
    /// The parameters every policy reads (`--params`); `None`: the ones
    /// built in.
    pub params: Option<&'a ParamFile>,
}

impl EpisodeStart<'_> {
    /// The engine configuration of this episode's robot
    /// ([`engine_config_for`]) with its parameters: what the engine
    /// policies run on and where the baselines take the thresholds they
    /// share with it.
    pub fn engine_config(&self) -> EngineConfig {
        let config = engine_config_for(self.world);
        match self.params {
            Some(p) => config.with_params(p),
            None => config,
        }
    }
}

/// Where the ego-view policies' free floor comes from (`--free-space`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum FreeSpaceSource {
    /// The simulator's floor boundary from its owner buffer, through the
    /// ground-plane geometry: what the palette-colour estimator read on the
    /// flat renders (the default).
    #[default]
    Truth,
    /// geosem-freespace's appearance estimator on textured, lit renders.
    Appearance,
}

/// A `--free-space` value that is not one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FreeSpaceSourceError {
    #[error("unknown free-space estimator {0:?} (known: truth, appearance; `geosem run` also onnx:MODEL)")]
    Unknown(String),
    #[error("--free-space onnx:{0}: the bench's policies have no ONNX Runtime (geosem-bench builds without it); `geosem run --free-space onnx:MODEL` runs a segmentation model")]
    OnnxUnavailable(String),
}

impl FreeSpaceSource {
    pub fn name(&self) -> &'static str {
        match self {
            FreeSpaceSource::Truth => "truth",
            FreeSpaceSource::Appearance => "appearance",
        }
    }
    /// Whether the simulator renders textured, lit floors and walls for it.
    pub fn textured(&self) -> bool {
        !matches!(self, FreeSpaceSource::Truth)
    }

    /// The estimator on the image for `world`'s camera; `None` for the
    /// ground truth (or a camera the estimator cannot model, which
    /// [`World::validate`] refuses).
    pub fn estimator(&self, world: &World) -> Option<Box<dyn FreeSpaceEstimator>> {
        let c = world.camera;
        match self {
            FreeSpaceSource::Truth => None,
            FreeSpaceSource::Appearance => {
                CameraGeometry::new(c.height, c.pitch, c.hfov)
                    .ok()
                    .map(|g| {
                        Box::new(AppearanceFreeSpace::new(g, Default::default()))
                            as Box<dyn FreeSpaceEstimator>
                    })
            }
        }
    }
}

impl FromStr for FreeSpaceSource {
    type Err = FreeSpaceSourceError;
    fn from_str(s: &str) -> Result<FreeSpaceSource, FreeSpaceSourceError> {
        match s.trim() {
            "truth" => Ok(FreeSpaceSource::Truth),
            "appearance" => Ok(FreeSpaceSource::Appearance),
            other => match other.strip_prefix("onnx:") {
                Some(model) => Err(FreeSpaceSourceError::OnnxUnavailable(model.to_string())),
                None => Err(FreeSpaceSourceError::Unknown(other.to_string())),
            },
        }
    }
}

impl fmt::Display for FreeSpaceSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A navigation policy: one call per frame, one action back.
pub trait Policy: Send {
    fn name(&self) -> &str;
    /// Reset for a new episode.
    fn start(&mut self, episode: &EpisodeStart<'_>) -> Result<(), PolicyError>;
    /// The next action for this frame, after the last action ended with
    /// `outcome` ([`Outcome::Start`] on the first frame).
    fn decide(&mut self, view: &EgoView<'_>, outcome: Outcome) -> Result<Action, PolicyError>;
}

/// The built-in policies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum PolicyKind {
    Geosem,
    /// `geosem` learning online across the episodes of one world, in suite
    /// order: what a robot that works in one building for a while does.
    GeosemLearning,
    GeosemNoKnowledge,
    Frontier,
    Random,
    Oracle,
}

impl PolicyKind {
    pub const ALL: [PolicyKind; 6] = [
        PolicyKind::Geosem,
        PolicyKind::GeosemLearning,
        PolicyKind::GeosemNoKnowledge,
        PolicyKind::Frontier,
        PolicyKind::Random,
        PolicyKind::Oracle,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            PolicyKind::Geosem => "geosem",
            PolicyKind::GeosemLearning => "geosem-learning",
            PolicyKind::GeosemNoKnowledge => "geosem-no-knowledge",
            PolicyKind::Frontier => "frontier",
            PolicyKind::Random => "random",
            PolicyKind::Oracle => "oracle",
        }
    }

    /// A fresh policy of this kind.
    pub fn build(&self) -> Box<dyn Policy> {
        match self {
            PolicyKind::Geosem => Box::new(GeosemPolicy::new()),
            PolicyKind::GeosemLearning => Box::new(GeosemPolicy::learning()),
            PolicyKind::GeosemNoKnowledge => Box::new(GeosemPolicy::no_knowledge(FLAT_PROBABILITY)),
            PolicyKind::Frontier => Box::new(FrontierPolicy::default()),
            PolicyKind::Random => Box::new(RandomPolicy::default()),
            PolicyKind::Oracle => Box::new(Oracle::default()),
        }
    }

    /// One policy runs the episodes of a world one after the other, keeping
    /// what it learned (the runner must not spread them over threads).
    pub fn learns_across_episodes(&self) -> bool {
        matches!(self, PolicyKind::GeosemLearning)
    }

    /// A comma-separated list (`geosem,frontier`); `all` for every policy.
    pub fn parse_list(s: &str) -> Result<Vec<PolicyKind>, PolicyError> {
        if s.trim() == "all" {
            return Ok(PolicyKind::ALL.to_vec());
        }
        let mut out = Vec::new();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let k: PolicyKind = name.parse()?;
            if !out.contains(&k) {
                out.push(k);
            }
        }
        Ok(out)
    }
}

impl fmt::Display for PolicyKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PolicyKind {
    type Err = PolicyError;
    fn from_str(s: &str) -> Result<PolicyKind, PolicyError> {
        PolicyKind::ALL
            .iter()
            .find(|k| k.name() == s)
            .copied()
            .ok_or_else(|| PolicyError::Unknown {
                name: s.to_string(),
                known: PolicyKind::ALL
                    .iter()
                    .map(|k| k.name().to_string())
                    .collect(),
            })
    }
}

// ------------------------------------------------------------------ geosem

/// The probability every relation gets in `geosem-no-knowledge`.
pub(crate) const FLAT_PROBABILITY: f64 = 0.5;
/// The knowledge relations whose last column is a probability.
pub const PROBABILITY_RELATIONS: [&str; 3] = ["rel", "target_zone", "located_at"];

/// The knowledge rows with the probability column of every
/// [`PROBABILITY_RELATIONS`] row replaced by `p`.
pub fn flatten_probabilities(rows: &KnowledgeRows, p: f64) -> KnowledgeRows {
    let mut out = rows.clone();
    for name in PROBABILITY_RELATIONS {
        if let Some(rs) = out.get_mut(name) {
            for r in rs.iter_mut() {
                if let Some(last) = r.last_mut() {
                    if matches!(last, Value::Number(_)) {
                        *last = Value::Number(p);
                    }
                }
            }
        }
    }
    out
}

/// The engine with the embedded rules, queries and ontology, on the
/// colour-key detector and the floor free-space estimator.
pub(crate) struct GeosemPolicy {
    flatten: Option<f64>,
    /// The store every episode starts from, when learning lasts across
    /// episodes; each episode starts from the embedded prior otherwise.
    lasting: Option<Option<Knowledge>>,
    state: Option<EngineDriver>,
}

impl GeosemPolicy {
    pub(crate) fn new() -> GeosemPolicy {
        GeosemPolicy {
            flatten: None,
            lasting: None,
            state: None,
        }
    }
    /// The ablation: every relation probability set to `p`, no online learning.
    pub(crate) fn no_knowledge(p: f64) -> GeosemPolicy {
        GeosemPolicy {
            flatten: Some(p),
            lasting: None,
            state: None,
        }
    }
    /// Learns online, and each episode starts from what the earlier ones
    /// of this policy learned.
    pub(crate) fn learning() -> GeosemPolicy {
        GeosemPolicy {
            flatten: None,
            lasting: Some(None),
            state: None,
        }
    }
}

impl Default for GeosemPolicy {
    fn default() -> Self {
        GeosemPolicy::new()
    }
}

impl Policy for GeosemPolicy {
    fn name(&self) -> &str {
        match (self.flatten, &self.lasting) {
            (Some(_), _) => "geosem-no-knowledge",
            (None, Some(_)) => "geosem-learning",
            (None, None) => "geosem",
        }
    }

    fn start(&mut self, ep: &EpisodeStart<'_>) -> Result<(), PolicyError> {
        let mut config = ep.engine_config();
        if self.flatten.is_some() {
            config.learn_online = false;
        }
        // The last episode's engine flushes its learning as it goes, before
        // this one reads the relations.
        self.state = None;
        let knowledge = match &mut self.lasting {
            None => Knowledge::embedded()?,
            Some(Some(k)) => k.clone(),
            Some(slot) => slot.insert(Knowledge::embedded()?).clone(),
        };
        let mut engine = Engine::new(config, knowledge, QuerySet::embedded()?, ep.target)?;
        if let Some(p) = self.flatten {
            let rows = flatten_probabilities(engine.knowledge_rows(), p);
            engine.set_knowledge_rows(rows);
        }
        self.state = Some(EngineDriver::new(
            engine,
            detector_options(ep.world, ep.seed),
            FloorSense::new(ep.world, ep.free_space.estimator(ep.world)),
        ));
        Ok(())
    }

    fn decide(&mut self, view: &EgoView<'_>, outcome: Outcome) -> Result<Action, PolicyError> {
        let driver = self
            .state
            .as_mut()
            .ok_or(PolicyError::NotStarted("geosem"))?;
        Ok(driver.decide(view, outcome)?.decision.action)
    }
}

/// The colour-key detector's options every ego-view policy uses: the same
/// as `geosem run`'s, with the world's detector noise (the suite's or
/// `--noise`, set on the episode's world) drawn from the episode's seed.
fn detector_options(world: &World, seed: u64) -> ColourKeyOptions {
    ColourKeyOptions::default().with_noise(&world.noise.unwrap_or_default(), seed)
}

/// The detector and free floor of the baselines: the engine's perception
/// ([`EngineDriver`]), the colour key on the default palette and the free
/// floor of `source`.
fn ego_perception(
    world: &World,
    seed: u64,
    source: FreeSpaceSource,
) -> (ColourKeyDetector, FloorSense) {
    (
        ColourKeyDetector::new(Palette::default(), detector_options(world, seed)),
        FloorSense::new(world, source.estimator(world)),
    )
}

// -------------------------------------------------------- target approach

/// The baselines stop on the target seen with the floor under it this near
/// (metres): the engine's former `found_distance`. The engine now stops on a
/// size-based distance confirmed over the stream (issue 11); the baselines
/// keep the simple rule they were measured with.
const FOUND_FLOOR_M: f32 = 0.9;

/// Turn to a glimpsed target, drive to it, stop when it is seen and near:
/// the stopping rule rules/policy.dl had before its stop was confirmed over
/// the stream, kept for the baselines. It shares the engine's thresholds
/// (`found_confidence`, `glimpse_confidence` of the one configuration) and
/// scene layout; the rules' present stop needs the engine's tracks and
/// size-based distances, and would change the baselines' actions.
struct Approach {
    target: String,
    /// Classes that count as the target (the world's `kinds`).
    counts: Vec<String>,
    found_confidence: f32,
    glimpse_confidence: f32,
    found_distance: f32,
    turn_threshold: f32,
    layout: SceneLayout,
}

impl Approach {
    /// For `target` in `world`, with the thresholds and layout of `config`
    /// (the episode's [`EpisodeStart::engine_config`]).
    fn new(world: &World, target: &str, config: EngineConfig) -> Result<Approach, PolicyError> {
        let p = |k: &str| {
            config.params.get(k).map(|v| *v as f32).ok_or_else(|| {
                PolicyError::Engine(EngineError::Config(
                    geosem_engine::ParamsError::Missing {
                        path: "rules/params.yaml".into(),
                        name: k.into(),
                    }
                    .into(),
                ))
            })
        };
        Ok(Approach {
            target: target.to_string(),
            counts: world.kinds.get(target).cloned().unwrap_or_default(),
            found_confidence: p("found_confidence")?,
            glimpse_confidence: p("glimpse_confidence")?,
            found_distance: FOUND_FLOOR_M,
            // The engine's, computed once (rounding to f32 after the f64
            // division gives the f32 quotient: no step changes).
            turn_threshold: config.turn_threshold() as f32,
            layout: config.layout,
        })
    }

    /// `None` when the target is not in view (or the way to a mere glimpse
    /// is blocked): explore instead.
    fn decide(
        &self,
        dets: &[Detection],
        free: &FreeSpace,
        size: (u32, u32),
        blocked_ahead: bool,
    ) -> Option<Action> {
        let d = dets
            .iter()
            .filter(|d| {
                (d.class == self.target || self.counts.contains(&d.class))
                    && d.confidence >= self.glimpse_confidence
            })
            .max_by(|a, b| a.confidence.total_cmp(&b.confidence))?;
        let x = d.bbox.center().0 / size.0.max(1) as f32;
        let centred = (x - 0.5).abs() <= self.turn_threshold;
        let area = self.layout.area_of(&d.bbox, size)?;
        let room = free.per_area.get(area).copied().unwrap_or(f32::INFINITY);
        let seen = d.confidence >= self.found_confidence;
        if seen && ((room > 0.0 && room <= self.found_distance) || (blocked_ahead && centred)) {
            return Some(Action::Stop(StopReason::Found));
        }
        if x < 0.5 - self.turn_threshold {
            return Some(Action::RotateLeft);
        }
        if x > 0.5 + self.turn_threshold {
            return Some(Action::RotateRight);
        }
        (!blocked_ahead).then_some(Action::Forward)
    }
}

/// Dead reckoning on the robot's own lattice (cells of one step from the
/// start, headings in rotation steps), as the engine's GeoSem map does.
fn reckon(pose: Lattice, last: Option<Action>, outcome: Outcome) -> Lattice {
    match (last, outcome) {
        (Some(Action::Forward), Outcome::Moved) => pose.moved(1),
        (Some(Action::Backward), Outcome::Moved) => pose.moved(-1),
        (Some(Action::RotateLeft), _) => pose.turned(1),
        (Some(Action::RotateRight), _) => pose.turned(-1),
        _ => pose,
    }
}

// ---------------------------------------------------------------- frontier

/// Nearest-frontier exploration (Yamauchi 1997) on the engine's own floor
/// grid ([`FloorGrid`]): the floor boundary of each image column
/// ([`geosem_sim::FloorFreeSpace::column_distances`], the estimator geosem reads) is
/// cast into the same occupancy grid geosem builds, frontiers are known
/// floor facing unknown floor, and the robot drives the grid's cheapest
/// lattice path (time of turns and moves) to the nearest one. One
/// implementation of ray casting and frontier search for both: what differs
/// between `frontier` and `geosem` is the choice, not the geometry.
#[derive(Default)]
pub(crate) struct FrontierPolicy {
    state: Option<Frontier>,
}

struct Frontier {
    approach: Approach,
    detector: ColourKeyDetector,
    free: FloorSense,
    hfov_deg: f64,
    pose: Lattice,
    last: Option<Action>,
    grid: FloorGrid,
    /// Forward moves that were blocked (from, to): the approach stops at a
    /// target it bumped into.
    bumped: HashSet<((i32, i32), (i32, i32))>,
    plan: VecDeque<Action>,
    goal: Option<State>,
    scan_left: u32,
    idle_turns: u32,
    turn_s: f64,
    move_s: f64,
}

impl Policy for FrontierPolicy {
    fn name(&self) -> &str {
        "frontier"
    }

    fn start(&mut self, ep: &EpisodeStart<'_>) -> Result<(), PolicyError> {
        let r = &ep.world.robot;
        let (detector, free) = ego_perception(ep.world, ep.seed, ep.free_space);
        let config = ep.engine_config();
        let pose = Lattice::new(r.rotation_step);
        self.state = Some(Frontier {
            approach: Approach::new(ep.world, ep.target, config.clone())?,
            detector,
            free,
            hfov_deg: config.hfov_deg,
            grid: FloorGrid::new(pose.headings, config.step_m, config.robot_radius_m),
            scan_left: pose.headings as u32,
            pose,
            last: None,
            bumped: HashSet::new(),
            plan: VecDeque::new(),
            goal: None,
            idle_turns: 0,
            turn_s: config.turn_s,
            move_s: config.move_s,
        });
        Ok(())
    }

    fn decide(&mut self, view: &EgoView<'_>, outcome: Outcome) -> Result<Action, PolicyError> {
        let s = self
            .state
            .as_mut()
            .ok_or(PolicyError::NotStarted("frontier"))?;
        s.decide(view, outcome)
    }
}

fn pose_of(l: Lattice) -> Pose {
    Pose {
        x: l.i,
        y: l.j,
        heading: l.heading,
    }
}

impl Frontier {
    fn decide(&mut self, view: &EgoView<'_>, outcome: Outcome) -> Result<Action, PolicyError> {
        let image = view.image;
        let before = (self.pose.i, self.pose.j);
        if let (Some(Action::Forward), Outcome::Blocked) = (self.last, outcome) {
            let ahead = self.pose.moved(1);
            self.bumped.insert((before, (ahead.i, ahead.j)));
            self.grid.block(pose_of(self.pose));
            self.plan.clear();
        }
        self.pose = reckon(self.pose, self.last, outcome);
        self.grid.arrive(pose_of(self.pose));
        let dets = self.detector.detect(image)?;
        let floor = self.free.sense(view, &self.approach.layout);
        let (w, h) = image.dimensions();
        let blind = self.free.geometry().blind_distance(w, h) as f64;
        self.grid
            .integrate(pose_of(self.pose), &floor.columns, self.hfov_deg, blind);
        let here = (self.pose.i, self.pose.j);
        let ahead = self.pose.moved(1);
        let blocked_ahead = self.bumped.contains(&(here, (ahead.i, ahead.j)));
        let action =
            match self
                .approach
                .decide(&dets, &floor.per_area, image.dimensions(), blocked_ahead)
            {
                Some(a) => {
                    self.plan.clear();
                    self.goal = None;
                    a
                }
                None => self.explore(),
            };
        self.last = Some(action);
        Ok(action)
    }

    fn explore(&mut self) -> Action {
        if self.scan_left > 0 {
            self.scan_left -= 1;
            return Action::RotateLeft;
        }
        let here = (self.pose.i, self.pose.j, self.pose.heading);
        if self.goal == Some(here) {
            self.grid.done(here);
            self.goal = None;
            self.plan.clear();
        }
        let valid = match self.plan.front() {
            Some(Action::Forward) => self.grid.passable_ahead(pose_of(self.pose)),
            Some(_) => true,
            None => false,
        };
        if !valid {
            self.plan.clear();
            match self.grid.plan(pose_of(self.pose), self.turn_s, self.move_s) {
                Some(p) => {
                    self.plan = p.steps;
                    self.goal = Some(p.goal);
                }
                None => self.goal = None,
            }
        }
        match self.plan.pop_front() {
            Some(a) => {
                self.idle_turns = 0;
                a
            }
            None if self.idle_turns < self.pose.headings as u32 => {
                self.idle_turns += 1;
                Action::RotateLeft
            }
            None => Action::Stop(StopReason::NotFound),
        }
    }
}

// ------------------------------------------------------------------ random

/// A random walk: forward while the floor ahead is free, otherwise (and now
/// and then) a few turns in a random direction.
#[derive(Default)]
pub(crate) struct RandomPolicy {
    state: Option<RandomWalk>,
}

struct RandomWalk {
    rng: ChaCha8Rng,
    approach: Approach,
    detector: ColourKeyDetector,
    free: FloorSense,
    last: Option<Action>,
    turn: Action,
    turns_left: u32,
}

impl Policy for RandomPolicy {
    fn name(&self) -> &str {
        "random"
    }

    fn start(&mut self, ep: &EpisodeStart<'_>) -> Result<(), PolicyError> {
        let (detector, free) = ego_perception(ep.world, ep.seed, ep.free_space);
        self.state = Some(RandomWalk {
            rng: ChaCha8Rng::seed_from_u64(ep.seed ^ 0x7261_6e64_6f6d),
            approach: Approach::new(ep.world, ep.target, ep.engine_config())?,
            detector,
            free,
            last: None,
            turn: Action::RotateLeft,
            turns_left: 0,
        });
        Ok(())
    }

    fn decide(&mut self, view: &EgoView<'_>, outcome: Outcome) -> Result<Action, PolicyError> {
        let s = self
            .state
            .as_mut()
            .ok_or(PolicyError::NotStarted("random"))?;
        let dets = s.detector.detect(view.image)?;
        let fs = s.free.sense(view, &s.approach.layout).per_area;
        let blocked = s.last == Some(Action::Forward) && outcome == Outcome::Blocked;
        let action = if let Some(a) =
            s.approach
                .decide(&dets, &fs, view.image.dimensions(), blocked)
        {
            a
        } else if s.turns_left > 0 {
            s.turns_left -= 1;
            s.turn
        } else {
            let middle = fs
                .per_area
                .get(fs.per_area.len() / 2)
                .copied()
                .unwrap_or(0.0);
            if !blocked && middle > 0.5 && s.rng.random::<f32>() < 0.85 {
                Action::Forward
            } else {
                s.turn = if s.rng.random::<bool>() {
                    Action::RotateLeft
                } else {
                    Action::RotateRight
                };
                s.turns_left = s.rng.random_range(0..3);
                s.turn
            }
        };
        s.last = Some(action);
        Ok(action)
    }
}

// ------------------------------------------------------------------ oracle

/// The upper bound: the shortest path on the robot's lattice to the nearest
/// success pose, from the world's ground truth (its own copy of the
/// simulator, driven with the same actions). SPL is 1 up to turns, which
/// cost time but no path length.
#[derive(Default)]
pub(crate) struct Oracle {
    state: Option<(Sim, String, VecDeque<Action>)>,
}

impl Oracle {
    /// Actions from the simulator's current pose to a success pose, ending
    /// with a stop; `None` when no success pose is reachable.
    pub(crate) fn plan(sim: &Sim, target: &str) -> Option<VecDeque<Action>> {
        let dist = sim.lattice_distances(200_000);
        let world = sim.world();
        let pose = sim.lattice_pose();
        let headings = Lattice::new(world.robot.rotation_step).headings;
        let goal = sim.nearest_success_pose(&dist, target)?.pose;
        let (gi, gj, gh) = (goal.x, goal.y, goal.heading);
        // Walk back along cells whose distances add up.
        let step = world.robot.step as f64;
        let mut path = vec![(gi, gj)];
        let mut cur = (gi, gj);
        let start = (pose.x, pose.y);
        while cur != start {
            let d = *dist.get(&cur)?;
            let mut next = None;
            for h in 0..headings {
                let l = Lattice {
                    i: cur.0,
                    j: cur.1,
                    heading: h,
                    headings,
                }
                .moved(-1);
                let p = (l.i, l.j);
                let c = if l.i != cur.0 && l.j != cur.1 {
                    step * std::f64::consts::SQRT_2
                } else {
                    step
                };
                if dist.get(&p).is_some_and(|&dp| (dp + c - d).abs() < 1e-6) {
                    next = Some(p);
                    break;
                }
            }
            cur = next?;
            path.push(cur);
        }
        path.reverse();
        let mut actions = VecDeque::new();
        let mut heading = pose.heading;
        for w in path.windows(2) {
            let want = (0..headings).find(|&h| {
                let l = Lattice {
                    i: w[0].0,
                    j: w[0].1,
                    heading: h,
                    headings,
                }
                .moved(1);
                (l.i, l.j) == w[1]
            })?;
            actions.extend(turns_between(heading, want, headings));
            actions.push_back(Action::Forward);
            heading = want;
        }
        actions.extend(turns_between(heading, gh, headings));
        actions.push_back(Action::Stop(StopReason::Found));
        Some(actions)
    }
}

impl Policy for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }

    fn start(&mut self, ep: &EpisodeStart<'_>) -> Result<(), PolicyError> {
        let sim = Sim::new(ep.world, ep.seed)?;
        let plan = Oracle::plan(&sim, ep.target).unwrap_or_default();
        self.state = Some((sim, ep.target.to_string(), plan));
        Ok(())
    }

    fn decide(&mut self, _view: &EgoView<'_>, outcome: Outcome) -> Result<Action, PolicyError> {
        let (sim, target, plan) = self
            .state
            .as_mut()
            .ok_or(PolicyError::NotStarted("oracle"))?;
        if outcome == Outcome::Blocked {
            *plan = Oracle::plan(sim, target).unwrap_or_default();
        }
        let action = plan
            .pop_front()
            .unwrap_or(Action::Stop(StopReason::NotFound));
        if !action.is_stop() {
            sim.execute(action);
        }
        Ok(action)
    }
}
