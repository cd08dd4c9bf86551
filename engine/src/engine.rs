//! The engine: one call per frame. It keeps the stream state and the GeoSem
//! map, turns the frame into a fact snapshot, runs the rules and returns the
//! decision with its explanation.

use crate::config::EngineConfig;
use crate::facts::{
    evaluate, evaluate_prepared, AreaDetection, Candidate, FactError, KnowledgeRows,
    PreparedKnowledge, Snapshot,
};
use crate::grid::{ExplorePlan, FloorGrid, State};
use crate::learner::Learner;
use crate::map::{GeoSemMap, Plan};
use crate::perception::{DetectError, Detector, FreeSpaceEstimator};
use crate::policy::F;
use crate::queries::QuerySet;
use crate::scene::SceneLayout;
use crate::stream::DetectionWindow;
use crate::types::{Action, Observation, Outcome, Pose, RgbImage};
use geosem_knowledge::{Knowledge, KnowledgeError};
use std::collections::{HashMap, VecDeque};
use std::fmt;

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EngineError {
    #[error(transparent)]
    Knowledge(#[from] KnowledgeError),
    #[error(transparent)]
    Facts(#[from] FactError),
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    #[error("the rules proposed no action (rules/policy.dl needs a fallback candidate)")]
    NoCandidate,
    #[error("rule `{rule}` proposed `{action}`, which is neither an action nor a plan (bypass, backtrack)")]
    UnknownAction { rule: String, action: String },
}

/// The explanation of a decision: the rule that chose it, the facts it
/// used, and the runners-up.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    pub rule: String,
    pub priority: i64,
    pub because: String,
    /// Detections of this frame with their area and RP to the target.
    pub detections: Vec<(String, f64, String, f64)>,
    /// The believed zone, if any, and P(target in it).
    pub zone: Option<(String, f64)>,
    pub landmark: f64,
    pub pose: Pose,
    /// Other candidates, best first (at most three).
    pub runners_up: Vec<Candidate>,
    /// A plan step: which plan it belongs to.
    pub plan: Option<String>,
}

/// The next action and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    pub action: Action,
    pub rule: String,
    pub why: Explanation,
}

impl fmt::Display for Decision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = &self.why;
        write!(f, "{:<14} [{}] {}", self.action.name(), w.rule, w.because)?;
        if let Some((z, p)) = &w.zone {
            write!(f, "; zone {z} (P {p:.2})")?;
        }
        if !w.detections.is_empty() {
            let objs: Vec<String> = w
                .detections
                .iter()
                .map(|(c, conf, a, rp)| format!("{c} {conf:.2}@{a} RP {rp:.2}"))
                .collect();
            write!(f, "; sees {}", objs.join(", "))?;
        }
        Ok(())
    }
}

/// Image to observation: the detector, the free-space estimator and the layout.
pub struct Perception {
    pub detector: Box<dyn Detector>,
    pub free_space: Box<dyn FreeSpaceEstimator>,
    pub layout: SceneLayout,
}

impl Perception {
    pub fn new(
        detector: Box<dyn Detector>,
        free_space: Box<dyn FreeSpaceEstimator>,
        layout: SceneLayout,
    ) -> Self {
        Perception {
            detector,
            free_space,
            layout,
        }
    }

    /// [`Perception::observe`] plus the free floor per image column (for
    /// [`Engine::decide_with_floor`]).
    pub fn observe_floor(
        &mut self,
        image: &RgbImage,
        time: f64,
    ) -> Result<(Observation, Vec<f32>), DetectError> {
        let obs = self.observe(image, time)?;
        Ok((obs, self.free_space.columns(image)))
    }

    pub fn observe(&mut self, image: &RgbImage, time: f64) -> Result<Observation, DetectError> {
        let detections = self.detector.detect(image)?;
        let free_space = self.free_space.estimate(image, &self.layout);
        Ok(Observation {
            time,
            image_size: image.dimensions(),
            detections,
            free_space,
        })
    }
}

/// Views of a target's estimated place that may miss it before it is given up.
const MAX_VIEW_MISSES: usize = 4;
/// A place counts as in sight this far (radians) inside the edge of the view.
const REGION_VIEW_MARGIN: f64 = 0.05;

/// The distance to an object of apparent `size` ([width, height], metres)
/// whose box is `bbox` in an image of `image` pixels with focal length
/// `focal` pixels: the larger side of each; only the width when the box is
/// cut at the top or bottom (the object reaches out of view), only the
/// height when cut at a side. A box cut both ways gives an over-estimate.
fn box_distance(
    bbox: &crate::types::BBox,
    image: (u32, u32),
    size: [f64; 2],
    focal: f64,
) -> Option<f64> {
    let (w, h) = (bbox.width() as f64, bbox.height() as f64);
    let cut_v = bbox.y0 <= 0.5 || bbox.y1 >= image.1 as f32 - 0.5;
    let cut_h = bbox.x0 <= 0.5 || bbox.x1 >= image.0 as f32 - 0.5;
    let (s, px) = match (cut_h, cut_v) {
        (false, true) => (size[0], w),
        (true, false) => (size[1], h),
        _ => (size[0].max(size[1]), w.max(h)),
    };
    (px > 0.0).then(|| focal * s / px)
}

/// The apparent size of every class with a typical size in the knowledge
/// rows (`object_size(class, width, height, depth)`); rows that are not
/// three positive finite numbers are left out (the class gets no distance).
fn apparent_sizes(config: &EngineConfig, rows: &KnowledgeRows) -> HashMap<String, [f64; 2]> {
    rows.get("object_size")
        .into_iter()
        .flatten()
        .filter_map(|r| {
            let class = r.first()?.as_str()?;
            let dim = |i: usize| {
                r.get(i)
                    .and_then(|v| v.as_f64())
                    .filter(|x| x.is_finite() && *x > 0.0)
            };
            let size = config.apparent_size(dim(1)?, dim(2)?, dim(3)?);
            Some((class.to_string(), size))
        })
        .collect()
}

/// The objects seen from one location: one scene for updateRelations.
struct Scene {
    at: (i32, i32),
    objects: std::collections::BTreeMap<String, f32>,
    zone: Option<String>,
}

impl Drop for Engine {
    fn drop(&mut self) {
        // The last location's scene counts too. An episode's end flushes
        // explicitly and reports the error (geosem-sim's `run_episode`); an
        // error left for here is said, not dropped.
        if let Err(e) = self.flush_learning() {
            eprintln!("geosem: the learning of this episode was not all recorded: {e}");
        }
    }
}

/// Things worth going to are marked on a grid of this cell (metres), up
/// to this many marks, when seen within this range (metres).
const WORTH_CELL_M: f64 = 0.5;
const MAX_WORTH_MARKS: usize = 2000;
const WORTH_RANGE_M: f64 = 6.0;
/// How far behind the floor boundary of its column a thing seen above it is
/// marked at most (metres): the depth of a table or a shelf.
const WORTH_BEHIND_M: f64 = 1.0;
/// Unseen floor within this distance (metres) of a mark shares its worth,
/// the more the nearer.
const WORTH_REACH_M: f64 = 3.0;

/// Where a travelled-graph search started: location and link count.
type SearchKey = (i32, i32, usize);

/// The reasoning core of one episode.
pub struct Engine {
    config: EngineConfig,
    knowledge: Knowledge,
    queries: QuerySet,
    target: String,
    rows: KnowledgeRows,
    /// The apparent size `[across, up]` (metres) of every class of the
    /// knowledge's `object_size` rows ([`EngineConfig::apparent_size`]).
    sizes: HashMap<String, [f64; 2]>,
    /// RP per class, read back from the rules for explanations.
    map: GeoSemMap,
    /// Free floor seen so far, from the per-column floor boundary.
    grid: FloorGrid,
    /// The way to the nearest unseen floor, and the state its next step
    /// starts from (a plan not followed is replanned).
    explore: Option<(ExplorePlan, State)>,
    /// Where the target was estimated to be (metres, start frame) and the
    /// decision that saw it; the next step toward a view of it.
    target_at: Option<((f64, f64), u64)>,
    /// The track `target_at` is the belief of (none: a glimpse without a
    /// place of its own fixed yet).
    target_track: Option<u64>,
    /// Tracks a step nearer lost over the top of the view, and the
    /// distance each was estimated at then: they are not seen from nearer.
    hidden: HashMap<u64, f64>,
    /// Views of the target's place reached without seeing it.
    view_misses: std::collections::HashSet<State>,
    /// For each place the target could be (`Belief::region`), the views
    /// that had it in sight and did not see the target.
    region_misses: [std::collections::HashSet<State>; 5],
    /// The state of the last decision when the target's box touched the top
    /// of the view there, and its estimated distance.
    top_glimpse: Option<(State, f64, Option<u64>)>,
    /// States the robot backed up to because the target left the top of the
    /// view one step forward from them (once each).
    backed_to: std::collections::HashSet<State>,
    /// Every sighting of the target, fused into fixes of its place.
    sightings: crate::sightings::Sightings,
    /// Decisions taken so far at each place and heading.
    state_visits: HashMap<State, i64>,
    /// Where things worth going to were seen (metres, start frame, on a
    /// 0.5 m grid) and their worth in 0..1: unseen floor near them is
    /// explored first (`frontier_worth_s`). Algorithm 1's order: in a zone
    /// of low relation to the target the passages out; elsewhere the
    /// objects related to the target, P(relation) x confidence.
    worth_at: HashMap<(i32, i32), f64>,
    approach: Option<ExplorePlan>,
    window: DetectionWindow,
    plan: Option<Plan>,
    last_action: Option<Action>,
    last_rule: Option<String>,
    /// Rotations in a row since the last move.
    spins: i64,
    steps: u64,
    steps_since_backtrack: i64,
    /// Semantic landmark scores of the recent path (one per new location).
    history: VecDeque<((i32, i32), f64)>,
    /// Where the target was last glimpsed: location, heading, decision number.
    target_seen_at: Option<((i32, i32), u8, u64)>,
    /// Object classes of the ontology outside `gs:Structure` (learning
    /// ignores anything else).
    known_classes: std::collections::HashSet<String>,
    /// The worker that writes scene evidence, started at the first scene.
    learner: Option<Learner>,
    /// What was seen from the current location so far.
    scene: Option<Scene>,
    /// A learning error found where it could not be returned, for the next
    /// [`Engine::flush_learning`].
    learning_error: Option<EngineError>,
    /// A measured pose (odometry) for the next decision, which replaces
    /// the dead-reckoned one after the last action is applied.
    measured: Option<Pose>,
    /// The travelled-graph search from the current location, kept while
    /// the robot neither moves nor records a move (key: location and link
    /// count), and run only as far as a decision needs.
    distance_cache: std::cell::RefCell<Option<(SearchKey, crate::map::Distances)>>,
    /// `rows` converted for the rules once (none: not yet, or the rows
    /// changed).
    prepared: Option<PreparedKnowledge>,
}

impl Engine {
    pub fn new(
        config: EngineConfig,
        knowledge: Knowledge,
        queries: QuerySet,
        target: &str,
    ) -> Result<Engine, EngineError> {
        config.validate("engine config")?;
        let mut config = config;
        // A turn moves the view by rotation/hfov image widths: turning toward
        // something nearer the centre than that overshoots it.
        let half_turn = 0.5 * config.rotation_deg as f64 / config.hfov_deg.max(1.0);
        config
            .params
            .insert("turn_threshold".into(), half_turn.min(0.45));
        let rows = queries.rows_for(&knowledge, target)?;
        // Doors and walls are in every zone and next to everything: as
        // evidence they would only blur what learning is for.
        let structure = knowledge.structure_classes()?;
        let known_classes = knowledge
            .object_classes()?
            .into_iter()
            .filter(|c| !structure.contains(c))
            .collect();
        let sizes = apparent_sizes(&config, &rows);
        let map = GeoSemMap::new(config.headings(), config.step_m);
        let grid = FloorGrid::new(config.headings(), config.step_m, config.robot_radius_m);
        let window = DetectionWindow::new(config.window_s);
        Ok(Engine {
            config,
            knowledge,
            queries,
            target: target.to_string(),
            rows,
            sizes,
            map,
            grid,
            explore: None,
            target_at: None,
            target_track: None,
            hidden: HashMap::new(),
            view_misses: Default::default(),
            region_misses: Default::default(),
            top_glimpse: None,
            backed_to: Default::default(),
            sightings: Default::default(),
            state_visits: HashMap::new(),
            worth_at: HashMap::new(),
            approach: None,
            window,
            plan: None,
            last_action: None,
            last_rule: None,
            spins: 0,
            steps: 0,
            steps_since_backtrack: 0,
            history: VecDeque::new(),
            target_seen_at: None,
            known_classes,
            learner: None,
            scene: None,
            learning_error: None,
            measured: None,
            distance_cache: Default::default(),
            prepared: None,
        })
    }

    /// The embedded rules, queries, ontology and default configuration.
    pub fn with_defaults(target: &str) -> Result<Engine, EngineError> {
        Engine::new(
            EngineConfig::default(),
            Knowledge::embedded()?,
            QuerySet::embedded()?,
            target,
        )
    }

    pub fn config(&self) -> &EngineConfig {
        &self.config
    }
    pub fn map(&self) -> &GeoSemMap {
        &self.map
    }
    pub fn pose(&self) -> Pose {
        self.map.pose()
    }
    /// Where the target is believed to be, metres in the start frame (x
    /// forward at the start, y left), from its last sighting with a
    /// distance; `None` before one or once given up.
    pub fn target_estimate(&self) -> Option<(f64, f64)> {
        self.target_at.map(|(at, _)| at)
    }
    pub fn target(&self) -> &str {
        &self.target
    }
    /// The knowledge store. Evidence of scenes not yet flushed
    /// ([`Engine::flush_learning`]) may still be on its way.
    pub fn knowledge(&self) -> &Knowledge {
        &self.knowledge
    }

    /// End the current scene and wait until the evidence of every scene is
    /// in the store (call it when an episode ends).
    pub fn flush_learning(&mut self) -> Result<(), EngineError> {
        self.send_scene();
        if let Some(e) = self.learning_error.take() {
            // Found by an earlier flush that could not report it.
            let _ = self.learner.as_ref().map(Learner::flush);
            return Err(e);
        }
        match &self.learner {
            Some(l) => Ok(l.flush()?),
            None => Ok(()),
        }
    }

    fn send_scene(&mut self) {
        let Some(sc) = self.scene.take() else { return };
        if sc.objects.is_empty() {
            return;
        }
        let objects: Vec<(String, f32)> = sc.objects.into_iter().collect();
        self.learner
            .get_or_insert_with(|| Learner::start(self.knowledge.clone()))
            .scene(objects, sc.zone);
    }
    pub fn knowledge_mut(&mut self) -> &mut Knowledge {
        if let Err(e) = self.flush_learning() {
            // Kept for the next flush_learning, which reports it.
            self.learning_error = Some(e);
        }
        &mut self.knowledge
    }
    pub fn layout(&self) -> &SceneLayout {
        &self.config.layout
    }
    pub fn window(&self) -> &DetectionWindow {
        &self.window
    }
    /// Turn knowledge.updateRelations on or off for the rest of the episode.
    pub fn set_learn_online(&mut self, on: bool) {
        self.config.learn_online = on;
    }
    /// The map, for benches and tools that prepare a state.
    pub fn map_mut(&mut self) -> &mut GeoSemMap {
        &mut self.map
    }

    /// Re-run the knowledge queries (after the store changed).
    pub fn refresh_knowledge(&mut self) -> Result<(), EngineError> {
        self.rows = self.queries.rows_for(&self.knowledge, &self.target)?;
        self.sizes = apparent_sizes(&self.config, &self.rows);
        self.prepared = None;
        Ok(())
    }

    /// Override the knowledge rows directly (no-knowledge ablations).
    pub fn set_knowledge_rows(&mut self, rows: KnowledgeRows) {
        self.sizes = apparent_sizes(&self.config, &rows);
        self.rows = rows;
        self.prepared = None;
    }
    pub fn knowledge_rows(&self) -> &KnowledgeRows {
        &self.rows
    }
    /// The apparent `[across, up]` size (metres) a detection of `class` is
    /// measured against; `None`: the knowledge has no size for it.
    pub fn apparent_size(&self, class: &str) -> Option<[f64; 2]> {
        self.sizes.get(class).copied()
    }

    /// The classes that count as the target (its `target_class` rows: the
    /// target and its subclasses), so a score or a check agrees with the rules.
    pub fn target_classes(&self) -> Vec<String> {
        self.rows
            .get("target_class")
            .map(|rows| {
                rows.iter()
                    .filter_map(|r| r.first().and_then(|v| v.as_str().map(str::to_string)))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The pose measured after the last action (odometry, snapped to the
    /// lattice): the next decision starts from it instead of the
    /// dead-reckoned pose, so a step that slipped or stalled does not move
    /// the map away from the building.
    pub fn set_measured_pose(&mut self, pose: Pose) {
        self.measured = Some(pose);
    }

    /// Decide the next action for what was perceived after the last action
    /// ended with `outcome`.
    pub fn decide(&mut self, obs: &Observation, outcome: Outcome) -> Result<Decision, EngineError> {
        self.decide_with_floor(obs, &[], outcome)
    }

    /// [`Engine::decide`] with the free floor per image column
    /// ([`Perception::observe_floor`]): it feeds the floor grid, whose way to
    /// unseen floor the rules read as `explore_step`.
    pub fn decide_with_floor(
        &mut self,
        obs: &Observation,
        floor: &[f32],
        outcome: Outcome,
    ) -> Result<Decision, EngineError> {
        // 1. The outcome of the last action moves the pose (dead reckoning).
        let before = self.map.pose();
        // A step forward from where the target touched the top of the view.
        let lost_above = match (self.top_glimpse.take(), self.last_action, outcome) {
            (Some((at, d, track)), Some(Action::Forward), Outcome::Moved)
                if at == (before.x, before.y, before.heading) =>
            {
                if let Some(t) = track {
                    let h = self.hidden.entry(t).or_insert(d);
                    *h = h.min(d);
                }
                (!self.backed_to.contains(&at)).then_some((at, d))
            }
            _ => None,
        };
        if let Some(last) = self.last_action {
            self.map.apply(last, outcome);
            if outcome == Outcome::Blocked {
                self.plan = None;
                if last == Action::Forward {
                    self.grid.block(before);
                    self.explore = None;
                }
            }
        }
        if let Some(m) = self.measured.take() {
            if m != self.map.pose() {
                self.map.relocate(m);
                self.plan = None;
                self.explore = None;
            }
        }
        match (self.last_action, outcome) {
            (Some(Action::RotateLeft | Action::RotateRight), _) => self.spins += 1,
            (Some(Action::Forward | Action::Backward), Outcome::Moved) => self.spins = 0,
            _ => {}
        }
        self.grid.arrive(self.map.pose());
        self.grid.integrate(
            self.map.pose(),
            floor,
            self.config.hfov_deg,
            self.config.floor_blind_m,
        );
        self.update_explore();
        self.steps += 1;
        self.steps_since_backtrack += 1;
        let pose = self.map.pose();
        let here = (pose.x, pose.y);

        // 2. The frame, in scene areas.
        let layout = &self.config.layout;
        let focal = (obs.image_size.0.max(1) as f64 * 0.5)
            / (self.config.hfov_deg.to_radians() * 0.5).tan();
        let (mut detections, boxes): (Vec<AreaDetection>, Vec<crate::types::BBox>) = obs
            .detections
            .iter()
            .filter(|d| d.confidence.is_finite())
            .filter_map(|d| {
                let a = layout.area_of(&d.bbox, obs.image_size)?;
                let x = (d.bbox.center().0 / obs.image_size.0.max(1) as f32) as f64;
                let bearing = (0.5 - x) * self.config.hfov_deg.to_radians();
                let distance = self
                    .sizes
                    .get(&d.class)
                    .and_then(|size| box_distance(&d.bbox, obs.image_size, *size, focal));
                Some((
                    AreaDetection {
                        class: d.class.clone(),
                        confidence: d.confidence.clamp(0.0, 1.0) as f64,
                        area: layout.areas[a].name.clone(),
                        x: Some(x),
                        novelty: Some(self.map.novelty(bearing, self.config.novelty_range_m)),
                        distance,
                        track: None,
                        at_top: false,
                    },
                    d.bbox,
                ))
            })
            .unzip();
        let at_top: Vec<bool> = boxes.iter().map(|b| b.y0 <= 0.5).collect();
        for (d, top) in detections.iter_mut().zip(&at_top) {
            d.at_top = *top;
        }
        let free: std::collections::BTreeMap<String, f64> = layout
            .areas
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let d = obs
                    .free_space
                    .per_area
                    .get(i)
                    .copied()
                    .unwrap_or(f32::INFINITY);
                let d = if d.is_nan() { 0.0 } else { d.max(0.0) };
                (a.name.clone(), d as f64)
            })
            .collect();
        let objects: Vec<(String, f32)> = detections
            .iter()
            .map(|d| (d.class.clone(), d.confidence as f32))
            .collect();
        let free_ahead = free.get("middle").copied().unwrap_or(0.0);
        self.map.record_view(&objects, 0.0, free_ahead);

        // 3. The snapshot, with the stream window: this frame's target
        // sightings joined to their tracks.
        let tracks = self.fuse_sightings(&mut detections, &boxes, obs.image_size);
        self.window
            .push_frame(obs.time, (pose.x, pose.y, pose.heading), &tracks);
        let mut snap = self.snapshot(detections, free, outcome);
        snap.lost_above = lost_above.map(|(_, d)| d);
        *self
            .state_visits
            .entry((pose.x, pose.y, pose.heading))
            .or_insert(0) += 1;
        if self.prepared.is_none() {
            self.prepared = Some(PreparedKnowledge::new(&self.rows)?);
        }
        let eval = match &self.prepared {
            Some(k) => evaluate_prepared(&snap, k, &self.config.params)?,
            None => evaluate(&snap, &self.rows, &self.config.params)?,
        };
        let winner = eval.winner().cloned().ok_or(EngineError::NoCandidate)?;
        self.remember_worth(&snap.detections, floor, &eval);

        // 4. Remember what this view says about its heading.
        let best_area = eval
            .program
            .best_area
            .iter()
            .map(|(_, s)| s.0)
            .fold(0.0, f64::max);
        self.map.record_view(&[], best_area, free_ahead);
        let semantic = eval.scalar("semantic").unwrap_or(0.0);
        let landmark = eval.scalar("landmark").unwrap_or(0.0);
        self.map.record_landmark(landmark, semantic);
        if self.history.back().map(|(c, _)| *c) != Some(here) {
            self.history.push_back((here, semantic));
            while self.history.len() > self.config.landmark_history {
                self.history.pop_front();
            }
        } else if let Some(last) = self.history.back_mut() {
            last.1 = last.1.max(semantic);
        }
        if !eval.program.target_glimpse.is_empty() {
            self.target_seen_at = Some((here, pose.heading, self.steps));
        }
        // Where the best glimpse of the target is, from its estimated distance.
        let best = eval
            .program
            .target_glimpse
            .iter()
            .filter_map(|(id, _, c)| {
                let d = snap.detections.get(*id as usize)?;
                Some((c.0, d.x?, d.distance?, d.track))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, x, d, track)) = best {
            // The belief in its track's place, fused from every sighting
            // (kept when it leaves the view); else this view's estimate.
            let belief = track.and_then(|t| self.sightings.belief(t as u64));
            let at = match belief {
                Some(b) => (b.mean.x, b.mean.y),
                None => {
                    let (px, py) = self.map.metric(here);
                    let a = self.view_bearing(x);
                    (px + d * a.cos(), py + d * a.sin())
                }
            };
            self.target_at = Some((at, self.steps));
            self.target_track = track.map(|t| t as u64);
            self.view_misses.clear();
            self.region_misses.iter_mut().for_each(|m| m.clear());
        }

        // 5. knowledge.updateRelations(objects, sa): evidence for what is seen
        // together and in which zone. Classes outside the ontology are left
        // out: a detector may report labels the knowledge does not have.
        // A scene is what is seen from one location (all headings looked
        // at there), not one frame: the camera's narrow view would make two
        // objects of one room look rarely "together".
        if self.config.learn_online {
            if self.scene.as_ref().is_some_and(|sc| sc.at != here) {
                self.send_scene();
            }
            let sc = self.scene.get_or_insert_with(|| Scene {
                at: here,
                objects: Default::default(),
                zone: None,
            });
            for (c, conf) in &objects {
                if self.known_classes.contains(c.as_str()) {
                    let e = sc.objects.entry(c.clone()).or_insert(0.0);
                    *e = e.max(*conf);
                }
            }
            if let Some((z, _)) = eval.program.believed_zone.first() {
                sc.zone = Some(z.to_string());
            }
        }

        // 6. The action, expanding plans.
        let (action, plan_kind) = self.resolve(&winner, &eval)?;
        self.last_rule = Some(winner.rule.clone());
        if let (Some((at, _)), Action::Backward) = (lost_above, action) {
            self.backed_to.insert(at);
        }
        // The target touches the top of the view and the robot drives on:
        // if that loses it, it went out over the top (`lost_above`).
        if action == Action::Forward {
            self.top_glimpse = eval
                .program
                .target_glimpse
                .iter()
                .filter(|(id, _, _)| at_top.get(*id as usize).copied().unwrap_or(false))
                .filter_map(|(id, _, _)| {
                    let d = snap.detections.get(*id as usize)?;
                    Some((d.distance?, d.track.map(|t| t as u64)))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(d, track)| ((pose.x, pose.y, pose.heading), d, track));
        }
        // Following the way to unseen floor: its next step is taken.
        let follows = self
            .explore
            .as_ref()
            .and_then(|(p, at)| (p.steps.front() == Some(&action)).then_some(*at));
        if let Some(from) = follows {
            let next = self.next_state(from, action);
            if let Some((p, at)) = &mut self.explore {
                p.steps.pop_front();
                *at = next;
            }
        }
        self.last_action = Some(action);
        let rp: HashMap<&str, f64> = eval.program.rp.iter().map(|(c, r)| (*c, r.0)).collect();
        let why = Explanation {
            rule: winner.rule.clone(),
            priority: winner.priority,
            because: winner.because.clone(),
            detections: snap
                .detections
                .iter()
                .map(|d| {
                    (
                        d.class.clone(),
                        d.confidence,
                        d.area.clone(),
                        rp.get(d.class.as_str()).copied().unwrap_or(0.0),
                    )
                })
                .collect(),
            zone: eval
                .program
                .zone_relation
                .first()
                .map(|(z, p)| (z.to_string(), p.0)),
            landmark,
            pose,
            runners_up: eval.candidates.iter().skip(1).take(3).cloned().collect(),
            plan: plan_kind,
        };
        Ok(Decision {
            action,
            rule: winner.rule,
            why,
        })
    }

    fn snapshot(
        &self,
        detections: Vec<AreaDetection>,
        free: std::collections::BTreeMap<String, f64>,
        outcome: Outcome,
    ) -> Snapshot {
        // One walk of the window numbers the poses of both.
        let (sightings, frames) = self.window.recent();
        let pose = self.map.pose();
        let here = (pose.x, pose.y);
        let layout = &self.config.layout;
        let clearance = self.config.params.get("clearance").copied().unwrap_or(0.5);
        let frontier = self.map.frontier(clearance);
        let backtrack_candidates = self.best_backtrack_candidates(&frontier);
        let target_memory = match self.target_seen_at {
            Some((at, h, step))
                if at == here
                    && h != pose.heading
                    && self.steps - step <= self.config.target_memory_steps as u64 =>
            {
                Some(self.map.turn_toward(h).name().to_string())
            }
            _ => None,
        };
        let recent_landmark = self
            .history
            .iter()
            .filter(|(c, _)| *c != here)
            .map(|(_, s)| *s)
            .fold(None, |m: Option<f64>, s| Some(m.map_or(s, |m| m.max(s))));
        let scan = self.map.scan_state(self.config.scan_radius_m);
        let best_heading = if scan.0 == scan.1 {
            self.map
                .best_heading_here()
                .map(|(h, s)| (self.map.turn_toward(h).name().to_string(), s))
        } else {
            None
        };
        Snapshot {
            target: self.target.clone(),
            detections,
            areas: layout
                .areas
                .iter()
                .map(|a| (a.name.clone(), a.toward.name().to_string()))
                .collect(),
            free,
            last: self
                .last_action
                .map(|a| (a.name().to_string(), outcome.name().to_string())),
            scan,
            plan_step: self.plan.as_ref().and_then(|p| {
                p.steps
                    .front()
                    .map(|a| (a.name().to_string(), p.kind.clone()))
            }),
            target_memory,
            recent_landmark,
            steps_since_backtrack: self.steps_since_backtrack,
            backtrack_candidates,
            best_heading,
            ahead_visited: self.map.ahead_visited(),
            frontier: frontier.len() as i64,
            approach: self
                .approach
                .as_ref()
                .and_then(|p| p.steps.front().map(|a| (a.name().to_string(), p.cost))),
            last_rule: self.last_rule.clone(),
            spins: self.spins,
            state_visits: {
                let p = self.map.pose();
                self.state_visits
                    .get(&(p.x, p.y, p.heading))
                    .copied()
                    .unwrap_or(0)
            },
            lost_above: None,
            hidden_nearer: self.hidden.iter().map(|(&t, &d)| (t as i64, d)).collect(),
            sightings: sightings
                .into_iter()
                .map(|s| (s.frames_ago, s.track, s.pose))
                .collect(),
            frames,
            explore: self
                .explore
                .as_ref()
                .and_then(|(p, _)| p.steps.front().map(|a| (a.name().to_string(), p.cost))),
        }
    }

    /// Keep the way to unseen floor current: a new one when the robot left
    /// it, reached its goal, the goal is seen now, or the next step looks
    /// blocked.
    fn update_explore(&mut self) {
        if self.grid.is_empty() {
            self.explore = None;
            return;
        }
        let pose = self.map.pose();
        let here: State = (pose.x, pose.y, pose.heading);
        let marks = &self.worth_at;
        let worth_s = self
            .config
            .params
            .get("frontier_worth_s")
            .copied()
            .unwrap_or(0.0);
        // Worth at most the best mark's: the search stops the sooner.
        let horizon = worth_s * marks.values().copied().fold(0.0, f64::max);
        let share = |(i, j): (i32, i32), v: f64, at: (f64, f64)| {
            let (x, y) = (i as f64 * WORTH_CELL_M, j as f64 * WORTH_CELL_M);
            v * (1.0 - (x - at.0).hypot(y - at.1) / WORTH_REACH_M).max(0.0)
        };
        // The marks within reach: all of them when they are few, else the
        // cells around `at` (a search weighs hundreds of frontiers).
        let k = (WORTH_REACH_M / WORTH_CELL_M).ceil() as i32;
        let worth = |at: (f64, f64)| -> f64 {
            let best = if marks.len() <= ((2 * k + 1) * (2 * k + 1)) as usize {
                marks
                    .iter()
                    .map(|(&c, &v)| share(c, v, at))
                    .fold(0.0, f64::max)
            } else {
                let (ci, cj) = (
                    (at.0 / WORTH_CELL_M).round() as i32,
                    (at.1 / WORTH_CELL_M).round() as i32,
                );
                (-k..=k)
                    .flat_map(|di| (-k..=k).map(move |dj| (ci + di, cj + dj)))
                    .filter_map(|c| marks.get(&c).map(|&v| share(c, v, at)))
                    .fold(0.0, f64::max)
            };
            best * worth_s
        };
        let valid = match &self.explore {
            Some((p, at)) if *at == here => {
                if p.goal == here {
                    self.grid.done(p.goal);
                    false
                } else if !self.grid.still_frontier(p.goal) {
                    false
                } else {
                    match p.steps.front() {
                        Some(Action::Forward) => self.grid.passable_ahead(pose),
                        Some(_) => true,
                        None => false,
                    }
                }
            }
            _ => false,
        };
        if !valid {
            self.explore = self
                .grid
                .plan_weighed(pose, self.config.turn_s, self.config.move_s, worth, horizon)
                .map(|p| (p, here));
        }
        if self.explore.is_none() && self.grid.reopen() {
            // Every frontier tried: the ones reached and left unknown again.
            self.explore = self
                .grid
                .plan_weighed(pose, self.config.turn_s, self.config.move_s, worth, horizon)
                .map(|p| (p, here));
        }
        // A target seen before: the way to a view of it from near, no
        // nearer than where a step nearer lost it over the top (and then as
        // far as a stop there allows).
        let param = |name: &str| self.config.params.get(name).copied().unwrap_or(0.0);
        let range = match self.target_track.and_then(|t| self.hidden.get(&t)) {
            Some(&lost) => (
                (lost - 0.05).min(param("found_blocked") * 0.9),
                param("found_blocked") * 0.95,
            ),
            None => (0.0, param("found_estimate") * 0.95),
        };
        // Facing its place from there and it is not in view: hidden from
        // here (or not there); another view of it. It is given up when every
        // place within two standard deviations of its belief has been in
        // sight from a view that missed it (a glimpse without a belief: a
        // few views), and after twice as many views at most.
        if self
            .target_at
            .is_some_and(|(at, _)| self.grid.faces_within(pose, at, range))
            && self.view_misses.insert(here)
        {
            let belief = self.target_track.and_then(|t| self.sightings.belief(t));
            if let Some(b) = &belief {
                let camera = self.camera();
                let half = self.config.hfov_deg.to_radians() * 0.5 - REGION_VIEW_MARGIN;
                for (p, misses) in b.region(2.0).iter().zip(&mut self.region_misses) {
                    let v = camera.inverse_transform_point(p);
                    let r = v.coords.norm();
                    if v.y.atan2(v.x).abs() <= half && r >= range.0 - 0.25 && r <= range.1 + 0.5 {
                        misses.insert(here);
                    }
                }
            }
            let n = self.view_misses.len();
            let seen_empty = match belief {
                Some(_) => self.region_misses.iter().all(|m| !m.is_empty()),
                None => true,
            };
            if (n >= MAX_VIEW_MISSES && seen_empty) || n >= 2 * MAX_VIEW_MISSES {
                self.target_at = None;
            }
        }
        self.approach = self.target_at.and_then(|(at, _)| {
            self.grid.plan_to_view(
                pose,
                at,
                range,
                &self.view_misses,
                self.config.turn_s,
                self.config.move_s,
            )
        });
        if self.approach.is_none() {
            self.target_at = None;
            self.target_track = None;
        }
    }

    /// Mark where the things in view worth going to are (see `worth_at`):
    /// along the box centre's bearing, at its estimated distance, else at
    /// the floor boundary of its column (furniture and doors stand on the
    /// floor).
    fn remember_worth(
        &mut self,
        detections: &[AreaDetection],
        floor: &[f32],
        eval: &crate::facts::Evaluation,
    ) {
        if self.worth_at.len() >= MAX_WORTH_MARKS || floor.is_empty() {
            return;
        }
        let low_zone = !eval.program.zone_low.is_empty();
        let passages = self.classes_in("passage_class");
        let obstacles = self.classes_in("obstacle_class");
        let targets = self.classes_in("target_class");
        let rp: HashMap<&str, f64> = eval.program.rp.iter().map(|(c, r)| (*c, r.0)).collect();
        let worth_of = |class: &str| -> f64 {
            if targets.contains(&class) {
                1.0
            } else if low_zone {
                if passages.contains(&class) {
                    1.0
                } else {
                    0.0
                }
            } else {
                rp.get(class).copied().unwrap_or(0.0)
            }
        };
        let pose = self.map.pose();
        let (px, py) = self.map.metric((pose.x, pose.y));
        let mut marks = Vec::new();
        for d in detections {
            let w = worth_of(&d.class) * d.confidence;
            let Some(x) = d.x.filter(|_| w > 0.0) else {
                continue;
            };
            let col = ((x * floor.len() as f64) as usize).min(floor.len() - 1);
            let on_floor = Some(floor[col] as f64).filter(|r| r.is_finite() && *r > 0.0);
            // Furniture and doors stand on the floor: the floor boundary of
            // their column is where they are, and with the floor hidden
            // nothing says (their boxes are cut by the view and hidden by
            // what stands in front too often for a size to). Anything else seen above
            // the floor boundary is held by what ends the floor there (a
            // table, a shelf, a wall): at its size's distance, but not
            // nearer than that boundary nor far behind it.
            let r = if obstacles.contains(&d.class.as_str()) || passages.contains(&d.class.as_str())
            {
                on_floor
            } else {
                match (d.distance, on_floor) {
                    (Some(s), Some(f)) => Some(s.clamp(f, f + WORTH_BEHIND_M)),
                    (s, f) => s.or(f),
                }
            };
            let Some(r) = r.filter(|r| r.is_finite() && *r <= WORTH_RANGE_M) else {
                continue;
            };
            let b = self.view_bearing(x);
            let (ox, oy) = (px + r * b.cos(), py + r * b.sin());
            let cell = (
                (ox / WORTH_CELL_M).round() as i32,
                (oy / WORTH_CELL_M).round() as i32,
            );
            marks.push((cell, w));
        }
        for (cell, w) in marks {
            let e = self.worth_at.entry(cell).or_insert(0.0);
            *e = e.max(w);
        }
    }

    /// The first column of every row of knowledge relation `rel` (a class).
    fn classes_in(&self, rel: &str) -> Vec<&str> {
        self.rows
            .get(rel)
            .into_iter()
            .flatten()
            .filter_map(|r| r.first().and_then(|v| v.as_str()))
            .collect()
    }

    /// The bearing (radians, start frame) of a point at `x` (0..1, left to
    /// right) across the image, from the robot's heading.
    fn view_bearing(&self, x: f64) -> f64 {
        self.camera().rotation.angle() + self.bearing_in_view(x)
    }

    /// The bearing (radians, left of the view's axis) of image column `x`
    /// (0 left, 1 right).
    fn bearing_in_view(&self, x: f64) -> f64 {
        let f = 0.5 / (self.config.hfov_deg.to_radians() * 0.5).tan();
        ((0.5 - x) / f).atan()
    }

    /// The camera's pose (metres and radians, start frame).
    fn camera(&self) -> nalgebra::Isometry2<f64> {
        let pose = self.map.pose();
        let (x, y) = self.map.metric((pose.x, pose.y));
        let yaw = pose.heading as f64 * std::f64::consts::TAU / self.config.headings() as f64;
        nalgebra::Isometry2::new(nalgebra::Vector2::new(x, y), yaw)
    }

    /// Replace the box-size distance of each target detection by the
    /// distance to the fix of all its sightings ([`crate::sightings`]), and
    /// name its track. Boxes cut at a side of the image (the centre is not
    /// the object's) and boxes whose shape is not the class's (partly
    /// hidden) do not move the fix; they join the track they fit and read
    /// its distance (none without a track). The tracks seen in this frame.
    fn fuse_sightings(
        &mut self,
        detections: &mut [AreaDetection],
        boxes: &[crate::types::BBox],
        image: (u32, u32),
    ) -> Vec<u64> {
        let targets: Vec<String> = self
            .classes_in("target_class")
            .into_iter()
            .map(str::to_string)
            .collect();
        let camera = self.camera();
        let from = nalgebra::Point2::from(camera.translation.vector);
        let hfov = self.config.hfov_deg.to_radians();
        let (iw, ih) = (image.0.max(1) as f32, image.1.max(1) as f32);
        let mut seen = Vec::new();
        for (d, b) in detections.iter_mut().zip(boxes) {
            let Some(x) = d.x else { continue };
            if !targets.contains(&d.class) {
                continue;
            }
            let bearing = self.bearing_in_view(x);
            // A box cut at a side of the view is not centred on the object
            // and reads one side of it alone; a box of another shape than
            // its class's (partly hidden, seen steeply from above) reads its
            // distance loosely.
            let side_cut = b.x0 <= 0.5 || b.x1 >= iw - 0.5;
            let cut_v = b.y0 <= 0.5 || b.y1 >= ih - 0.5;
            let loose = match self.sizes.get(&d.class) {
                Some(size) if !cut_v && b.height() > 0.0 && size[1] > 0.0 => {
                    let shape = (b.width() as f64 / b.height() as f64) / (size[0] / size[1]);
                    !(0.5..=2.0).contains(&shape)
                }
                _ => false,
            };
            let track = match d.distance.filter(|_| !side_cut) {
                Some(dist) => {
                    let width = hfov * b.width() as f64 / iw as f64;
                    let (track, fixed) = self
                        .sightings
                        .add(&camera, bearing, width, dist, cut_v, loose);
                    d.distance = Some(fixed);
                    Some(track)
                }
                None => {
                    // Its own distance is not trusted (a flat book cut at the
                    // side of the view reads its height alone: 2 m as 0.9 m);
                    // the fix of the track it joins stands in, else none.
                    let track = self.sightings.track_of(&camera, bearing, d.distance);
                    d.distance = track.and_then(|t| self.sightings.fix_distance(t, from));
                    track
                }
            };
            d.track = track.map(|t| t as i64);
            seen.extend(track);
        }
        seen
    }

    /// The state after `action` from `at`.
    fn next_state(&self, at: State, action: Action) -> State {
        let n = self.config.headings();
        match action {
            Action::RotateLeft => (at.0, at.1, (at.2 + 1) % n),
            Action::RotateRight => (at.0, at.1, (at.2 + n - 1) % n),
            Action::Forward => {
                let (dx, dy) = self.map.delta(at.2);
                (at.0 + dx, at.1 + dy, at.2)
            }
            _ => at,
        }
    }

    /// Path lengths from here over the travelled graph, reaching at least
    /// `until` (every reachable location: `None`). Cached, and a search
    /// stopped early is continued: they change only when the robot moves or
    /// a new move is recorded, not on turns.
    fn distances(&self, until: Option<&[(i32, i32)]>) -> std::cell::Ref<'_, crate::map::Distances> {
        let p = self.map.pose();
        let key = (p.x, p.y, self.map.link_count());
        {
            let mut cache = self.distance_cache.borrow_mut();
            let fits = matches!(&*cache, Some((k, d)) if *k == key && self.map.distances_fit(d));
            if !fits {
                *cache = Some((key, self.map.start_distances()));
            }
            if let Some((_, d)) = cache.as_mut() {
                self.map.extend_distances(d, until);
            }
        }
        std::cell::Ref::map(self.distance_cache.borrow(), |c| {
            &c.as_ref().expect("filled above").1
        })
    }

    /// The backtrack candidates the rules can choose among: the reachable
    /// frontier pairs of the best score (`best_backtrack` takes the best
    /// score, the engine the nearest of those), each with its path length.
    /// The search runs only as far as the best reachable ones; the rest of
    /// the frontier would be given to the rules and never chosen.
    fn best_backtrack_candidates(
        &self,
        frontier: &[((i32, i32), u8, f64)],
    ) -> Vec<(i64, i64, i64, f64, i64)> {
        // Best score first, in the rules' own order on scores (`max` over
        // F); the sort is stable, so each tier keeps the frontier's order.
        let mut by_score: Vec<_> = frontier.iter().collect();
        by_score.sort_by_key(|c| std::cmp::Reverse(F(c.2)));
        for tier in by_score.chunk_by(|a, b| F(a.2) == F(b.2)) {
            let places: Vec<(i32, i32)> = tier.iter().map(|c| c.0).collect();
            let dist = self.distances(Some(&places));
            let reachable: Vec<_> = tier
                .iter()
                .filter_map(|&&(at, h, s)| {
                    let len = dist.get(at)? as i64;
                    Some((at.0 as i64, at.1 as i64, h as i64, s, len))
                })
                .collect();
            if !reachable.is_empty() {
                return reachable;
            }
        }
        Vec::new()
    }

    /// Turn the winning candidate into an action, starting or following a plan.
    fn resolve(
        &mut self,
        winner: &Candidate,
        eval: &crate::facts::Evaluation,
    ) -> Result<(Action, Option<String>), EngineError> {
        if winner.rule.starts_with("continue_") {
            if let Some(plan) = &mut self.plan {
                let kind = plan.kind.clone();
                if let Some(a) = plan.steps.pop_front() {
                    if plan.steps.is_empty() {
                        self.plan = None;
                    }
                    return Ok((a, Some(kind)));
                }
            }
            self.plan = None;
        } else if winner.priority > 70 || self.plan.is_some() {
            // A higher rule (the target, a restricted zone) overrides a plan.
            self.plan = None;
        }
        let plan = match winner.action.as_str() {
            "bypass" => {
                let free_of = |name: &str| {
                    eval.program
                        .free
                        .iter()
                        .find(|(a, _)| *a == name)
                        .map(|(_, d)| d.0)
                        .unwrap_or(0.0)
                };
                Some(self.map.bypass_plan(free_of("left") >= free_of("right")))
            }
            "backtrack" => {
                // Among the best candidates, the nearest.
                let best = eval
                    .program
                    .best_backtrack
                    .iter()
                    .filter_map(|(x, y, h, _)| {
                        eval.program
                            .backtrack_candidate
                            .iter()
                            .find(|c| c.0 == *x && c.1 == *y && c.2 == *h)
                            .map(|c| (c.4, *x, *y, *h))
                    })
                    .min();
                self.steps_since_backtrack = 0;
                let goal = best.map(|(_, x, y, _)| (x as i32, y as i32));
                let dist = self.distances(goal.as_ref().map(std::slice::from_ref));
                best.and_then(|(_, x, y, h)| {
                    self.map
                        .backtrack_plan_with((x as i32, y as i32), h as u8, Some(&dist))
                })
            }
            name => {
                return match Action::from_name(name) {
                    Some(a) => Ok((a, None)),
                    None => Err(EngineError::UnknownAction {
                        rule: winner.rule.clone(),
                        action: name.to_string(),
                    }),
                }
            }
        };
        match plan {
            Some(mut p) => {
                let kind = p.kind.clone();
                match p.steps.pop_front() {
                    Some(a) => {
                        if !p.steps.is_empty() {
                            self.plan = Some(p);
                        }
                        Ok((a, Some(kind)))
                    }
                    None => Ok((Action::RotateLeft, Some(kind))),
                }
            }
            // No way back along the travelled path: turn and look again.
            None => Ok((Action::RotateLeft, None)),
        }
    }
}
