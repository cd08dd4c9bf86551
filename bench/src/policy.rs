//! Policies behind one trait, so every one runs the same episodes in the
//! same loop ([`crate::run::run_episode`]).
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
//! | `frontier` | nearest-frontier exploration (Yamauchi 1997) on the engine's own floor grid (`geosem_engine::grid::FloorGrid`), built from the same RGB floor free space, dead-reckoned on the same lattice |
//! | `random` | a random walk |
//! | `oracle` | the shortest lattice path to the nearest success pose (ground truth) |
//!
//! `frontier` and `random` stop the way geosem's rules did before the stop
//! was confirmed over the stream: when the target is detected with
//! confidence >= `found_confidence` (0.5) and the floor free space toward it
//! is at most 0.9 m (or the move toward it is blocked); a glimpse of it (>= `glimpse_confidence`) makes them turn to it
//! and drive toward it first.

use geosem_engine::grid::{FloorGrid, State};
use geosem_engine::knowledge::{Knowledge, KnowledgeError, Value};
use geosem_engine::{
    Action, DetectError, Detection, Detector, Engine, EngineError, FreeSpace, FreeSpaceEstimator,
    KnowledgeRows, Observation, Outcome, Pose, QuerySet, RgbImage, SceneLayout, StopReason,
};
use geosem_freespace::{AppearanceFreeSpace, CameraGeometry};
use geosem_sim::physics::Lattice;
use geosem_sim::{
    engine_config_for, ColourKeyDetector, ColourKeyOptions, FloorFreeSpace, Palette, Sim, SimError,
    World,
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
}

/// One frame as the robot sees it.
pub struct EgoView<'a> {
    pub image: &'a RgbImage,
    /// Event time of the frame, simulated seconds since the start.
    pub time: f64,
    /// The simulator's ground-truth free floor per image column (its owner
    /// buffer, [`Sim::floor_truth`]): read only with
    /// [`FreeSpaceSource::Truth`].
    pub floor_truth: &'a [f32],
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

/// A policy's free floor: the ground truth handed in with each frame, or
/// an estimator on the image. `geometry` gives the per-area percentile and
/// the blind zone either way.
struct FloorSense {
    geometry: FloorFreeSpace,
    estimator: Option<AppearanceFreeSpace>,
}

impl FloorSense {
    fn new(world: &World, source: FreeSpaceSource) -> FloorSense {
        let c = world.camera;
        let estimator = match source {
            FreeSpaceSource::Truth => None,
            FreeSpaceSource::Appearance => CameraGeometry::new(c.height, c.pitch, c.hfov)
                .ok()
                .map(|g| AppearanceFreeSpace::new(g, Default::default())),
        };
        FloorSense {
            geometry: FloorFreeSpace::new(c, Palette::default().floor),
            estimator,
        }
    }

    /// Per-area free space and free floor per column of this frame.
    fn sense(&self, view: &EgoView<'_>, layout: &SceneLayout) -> (FreeSpace, Vec<f32>) {
        match &self.estimator {
            None => {
                let cols = view.floor_truth.to_vec();
                (
                    self.geometry.per_area(&cols, view.image.width(), layout),
                    cols,
                )
            }
            Some(e) => (e.estimate(view.image, layout), e.columns(view.image)),
        }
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
pub const FLAT_PROBABILITY: f64 = 0.5;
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
pub struct GeosemPolicy {
    flatten: Option<f64>,
    /// The store every episode starts from, when learning lasts across
    /// episodes; each episode starts from the embedded prior otherwise.
    lasting: Option<Option<Knowledge>>,
    state: Option<(Engine, Box<dyn Detector>, FloorSense)>,
}

impl GeosemPolicy {
    pub fn new() -> GeosemPolicy {
        GeosemPolicy {
            flatten: None,
            lasting: None,
            state: None,
        }
    }
    /// The ablation: every relation probability set to `p`, no online learning.
    pub fn no_knowledge(p: f64) -> GeosemPolicy {
        GeosemPolicy {
            flatten: Some(p),
            lasting: None,
            state: None,
        }
    }
    /// Learns online, and each episode starts from what the earlier ones
    /// of this policy learned.
    pub fn learning() -> GeosemPolicy {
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
        let mut config = engine_config_for(ep.world);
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
        let (detector, free) = ego_perception(ep.world, ep.seed, ep.free_space);
        self.state = Some((engine, Box::new(detector), free));
        Ok(())
    }

    fn decide(&mut self, view: &EgoView<'_>, outcome: Outcome) -> Result<Action, PolicyError> {
        let (engine, detector, free) = self
            .state
            .as_mut()
            .ok_or(PolicyError::NotStarted("geosem"))?;
        // What Perception::observe_floor does, with the floor from `free`.
        let detections = detector.detect(view.image)?;
        let (free_space, floor) = free.sense(view, engine.layout());
        let obs = Observation {
            time: view.time,
            image_size: view.image.dimensions(),
            detections,
            free_space,
        };
        Ok(engine.decide_with_floor(&obs, &floor, outcome)?.action)
    }
}

/// The detector and free floor every ego-view policy uses: the same as
/// `geosem run` (colour key, default palette), with the world's detector
/// noise (the suite's or `--noise`, set on the episode's world) drawn from
/// the episode's seed, and the free floor of `source`.
fn ego_perception(
    world: &World,
    seed: u64,
    source: FreeSpaceSource,
) -> (ColourKeyDetector, FloorSense) {
    let palette = Palette::default();
    let options = ColourKeyOptions::default().with_noise(&world.noise.unwrap_or_default(), seed);
    (
        ColourKeyDetector::new(palette, options),
        FloorSense::new(world, source),
    )
}

// -------------------------------------------------------- target approach

/// The baselines stop on the target seen with the floor under it this near
/// (metres): the engine's former `found_distance`. The engine now stops on a
/// size-based distance confirmed over the stream (issue 11); the baselines
/// keep the simple rule they were measured with.
const FOUND_FLOOR_M: f32 = 0.9;

/// Turn to a glimpsed target, drive to it, stop when it is seen and near:
/// the stopping rule of rules/policy.dl, in Rust, for the baselines.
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
    fn new(world: &World, target: &str) -> Approach {
        let config = engine_config_for(world);
        let p = |k: &str, d: f64| config.params.get(k).copied().unwrap_or(d) as f32;
        let half_turn = 0.5 * config.rotation_deg as f32 / (config.hfov_deg as f32).max(1.0);
        Approach {
            target: target.to_string(),
            counts: world.kinds.get(target).cloned().unwrap_or_default(),
            found_confidence: p("found_confidence", 0.5),
            glimpse_confidence: p("glimpse_confidence", 0.3),
            found_distance: FOUND_FLOOR_M,
            turn_threshold: half_turn.min(0.45),
            layout: config.layout,
        }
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

/// Rotations from heading `from` to `to` the short way round.
fn turns(from: u8, to: u8, headings: u8) -> Vec<Action> {
    let n = headings as i32;
    let d = (to as i32 - from as i32).rem_euclid(n);
    if d <= n / 2 {
        vec![Action::RotateLeft; d as usize]
    } else {
        vec![Action::RotateRight; (n - d) as usize]
    }
}

// ---------------------------------------------------------------- frontier

/// Nearest-frontier exploration (Yamauchi 1997) on the engine's own floor
/// grid ([`FloorGrid`]): the floor boundary of each image column
/// ([`FloorFreeSpace::column_distances`], the estimator geosem reads) is
/// cast into the same occupancy grid geosem builds, frontiers are known
/// floor facing unknown floor, and the robot drives the grid's cheapest
/// lattice path (time of turns and moves) to the nearest one. One
/// implementation of ray casting and frontier search for both: what differs
/// between `frontier` and `geosem` is the choice, not the geometry.
#[derive(Default)]
pub struct FrontierPolicy {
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
        let config = engine_config_for(ep.world);
        let pose = Lattice::new(r.rotation_step);
        self.state = Some(Frontier {
            approach: Approach::new(ep.world, ep.target),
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
        let (fs, columns) = self.free.sense(view, &self.approach.layout);
        let (w, h) = image.dimensions();
        let blind = self.free.geometry.blind_distance(w, h) as f64;
        self.grid
            .integrate(pose_of(self.pose), &columns, self.hfov_deg, blind);
        let here = (self.pose.i, self.pose.j);
        let ahead = self.pose.moved(1);
        let blocked_ahead = self.bumped.contains(&(here, (ahead.i, ahead.j)));
        let action = match self
            .approach
            .decide(&dets, &fs, image.dimensions(), blocked_ahead)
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
pub struct RandomPolicy {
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
            approach: Approach::new(ep.world, ep.target),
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
        let (fs, _) = s.free.sense(view, &s.approach.layout);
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
pub struct Oracle {
    state: Option<(Sim, String, VecDeque<Action>)>,
}

impl Oracle {
    /// Actions from the simulator's current pose to a success pose, ending
    /// with a stop; `None` when no success pose is reachable.
    pub fn plan(sim: &Sim, target: &str) -> Option<VecDeque<Action>> {
        let dist = sim.lattice_distances(200_000);
        let world = sim.world();
        let pose = sim.lattice_pose();
        let headings = if world.robot.rotation_step >= 90.0 {
            4
        } else {
            8
        };
        let targets: Vec<(f32, f32)> = world
            .instances_of(target)
            .map(|i| (world.objects[i].at[0], world.objects[i].at[1]))
            .collect();
        let mut cells: Vec<(&(i32, i32), &f64)> = dist.iter().collect();
        cells.sort_by(|a, b| a.1.total_cmp(b.1).then(a.0.cmp(b.0)));
        let mut goal = None;
        'cells: for (&(i, j), _) in cells {
            let (x, y, _) = sim.lattice_to_world(Pose {
                x: i,
                y: j,
                heading: 0,
            });
            if !targets
                .iter()
                .any(|t| ((t.0 - x).powi(2) + (t.1 - y).powi(2)).sqrt() <= world.success_distance)
            {
                continue;
            }
            for h in 0..headings {
                if sim.is_success_at(
                    sim.lattice_to_world(Pose {
                        x: i,
                        y: j,
                        heading: h,
                    }),
                    target,
                ) {
                    goal = Some((i, j, h));
                    break 'cells;
                }
            }
        }
        let (gi, gj, gh) = goal?;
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
            actions.extend(turns(heading, want, headings));
            actions.push_back(Action::Forward);
            heading = want;
        }
        actions.extend(turns(heading, gh, headings));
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
