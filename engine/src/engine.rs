//! The engine: one call per frame. A facade over parts with one job each:
//! the fact builder (`frame.rs`) turns the frame into a snapshot, the
//! rules decide, the plan executor (`executor.rs`) turns the winner
//! into an action, and the target tracker (`tracker.rs`), the planner
//! (`planner.rs`), the episode's course (`course.rs`) and the
//! learner bridge (`scene_learning.rs`) remember what the decision
//! says for the next one.

use crate::camera::Camera;
use crate::config::EngineConfig;
use crate::course::Course;
use crate::executor::PlanExecutor;
use crate::facts::{Evaluation, FactError, KnowledgeRows};
use crate::frame::{FactBuilder, FrameFacts, Sources};
use crate::grid::FloorGrid;
use crate::map::GeoSemMap;
use crate::params::EngineParams;
use crate::planner::{Planner, Worth};
use crate::queries::QuerySet;
use crate::scene::SceneLayout;
use crate::scene_learning::SceneLearning;
use crate::stream::DetectionWindow;
use crate::tracker::{LostAbove, TargetTracker};
use crate::types::{Action, Observation, Outcome, Pose};
use geosem_knowledge::{Knowledge, KnowledgeError};

use crate::decision::{Decision, Explanation};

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

/// The reasoning core of one episode.
pub struct Engine {
    config: EngineConfig,
    /// The parameters the engine reads itself, from `config`.
    params: EngineParams,
    knowledge: Knowledge,
    queries: QuerySet,
    target: String,
    facts: FactBuilder,
    map: GeoSemMap,
    window: DetectionWindow,
    tracker: TargetTracker,
    planner: Planner,
    executor: PlanExecutor,
    learning: SceneLearning,
    course: Course,
    /// A measured pose (odometry) for the next decision, which replaces
    /// the dead-reckoned one after the last action is applied.
    measured: Option<Pose>,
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

impl Engine {
    pub fn new(
        config: EngineConfig,
        knowledge: Knowledge,
        queries: QuerySet,
        target: &str,
    ) -> Result<Engine, EngineError> {
        config.validate("engine config")?;
        let mut config = config;
        // The robot's own turn, not the file's value (that one is the rule
        // tests'): rules/README.md.
        let turn_threshold = config.turn_threshold();
        config
            .params
            .insert("turn_threshold".into(), turn_threshold);
        let params = EngineParams::from_values("engine config", &config.params)
            .map_err(crate::config::ConfigError::from)?;
        let rows = queries.rows_for(&knowledge, target)?;
        let structure = knowledge.structure_classes()?;
        let known_classes = knowledge
            .object_classes()?
            .into_iter()
            .filter(|c| !structure.contains(c))
            .collect();
        let grid = FloorGrid::new(config.headings(), config.step_m, config.robot_radius_m);
        Ok(Engine {
            facts: FactBuilder::new(&config, rows),
            map: GeoSemMap::new(config.headings(), config.step_m),
            window: DetectionWindow::new(config.window_s),
            planner: Planner::new(grid),
            tracker: TargetTracker::default(),
            executor: PlanExecutor::default(),
            learning: SceneLearning::new(known_classes),
            course: Course::default(),
            measured: None,
            params,
            config,
            knowledge,
            queries,
            target: target.to_string(),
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
        self.tracker.estimate()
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
        self.learning.flush(&self.knowledge)
    }

    pub fn knowledge_mut(&mut self) -> &mut Knowledge {
        if let Err(e) = self.flush_learning() {
            // Kept for the next flush_learning, which reports it.
            self.learning.keep_error(e);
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
        let rows = self.queries.rows_for(&self.knowledge, &self.target)?;
        self.facts.set_rows(&self.config, rows);
        Ok(())
    }

    /// Override the knowledge rows directly (no-knowledge ablations).
    pub fn set_knowledge_rows(&mut self, rows: KnowledgeRows) {
        self.facts.set_rows(&self.config, rows);
    }
    pub fn knowledge_rows(&self) -> &KnowledgeRows {
        self.facts.rows()
    }
    /// The apparent `[across, up]` size (metres) a detection of `class` is
    /// measured against; `None`: the knowledge has no size for it.
    pub fn apparent_size(&self, class: &str) -> Option<[f64; 2]> {
        self.facts.sizes().get(class).copied()
    }

    /// The classes that count as the target (its `target_class` rows: the
    /// target and its subclasses), so a score or a check agrees with the rules.
    pub fn target_classes(&self) -> Vec<String> {
        let classes = self.facts.classes_in("target_class");
        classes.into_iter().map(str::to_string).collect()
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
    /// ([`crate::Perception::observe_floor`]): it feeds the floor grid, whose way to
    /// unseen floor the rules read as `explore_step`.
    pub fn decide_with_floor(
        &mut self,
        obs: &Observation,
        floor: &[f32],
        outcome: Outcome,
    ) -> Result<Decision, EngineError> {
        // 1. The outcome of the last action moves the pose (dead reckoning).
        let lost_above = self.apply_outcome(floor, outcome);
        let pose = self.map.pose();
        let here = (pose.x, pose.y, pose.heading);
        let camera = Camera::at(&self.map, self.config.hfov_deg);
        // 2. The frame, in scene areas, and this frame's target sightings
        // joined to their tracks.
        let mut frame = self.facts.frame(obs, &self.config, &self.map);
        let objects = frame.objects();
        self.map.record_view(&objects, 0.0, frame.free_ahead());
        let targets = self.facts.classes_in("target_class");
        let tracks = self.tracker.fuse(
            &mut frame.detections,
            &frame.boxes,
            obs.image_size,
            &camera,
            &targets,
            self.facts.sizes(),
        );
        self.window.push_frame(obs.time, here, &tracks);
        // 3. The snapshot with the stream window, and the rules' verdict.
        let free_ahead = frame.free_ahead();
        let snap = self.snapshot(frame, outcome, lost_above);
        self.course.visit(here);
        let eval = self.facts.evaluate(&snap, &self.config.params)?;
        let winner = eval.winner().cloned().ok_or(EngineError::NoCandidate)?;
        let facts = &self.facts;
        self.planner
            .remember_worth(&snap.detections, floor, &camera, || worth(facts, &eval));
        // 4. What this view says, for the next decisions.
        let landmark = self.remember_view(&eval, free_ahead);
        let glimpses = &eval.program.target_glimpse;
        let steps = self.course.steps();
        self.tracker
            .glimpsed(glimpses, &snap.detections, &camera, here, steps);
        if self.config.learn_online {
            let zone = eval.program.believed_zone.first().map(|(z, _)| *z);
            self.learning
                .observe((pose.x, pose.y), &objects, zone, &self.knowledge);
        }
        // 5. The action, expanding plans.
        let distances = self.planner.distances();
        let step = self
            .executor
            .resolve(&winner, &eval, &self.map, distances)?;
        self.tracker
            .acted(step.action, lost_above, glimpses, &snap.detections, here);
        self.planner.follow(step.action, &self.map);
        self.course.decided(step.action, &winner.rule);
        let why = Explanation::of(&winner, &eval, &snap.detections, landmark, pose, step.plan);
        Ok(Decision {
            action: step.action,
            rule: winner.rule,
            why,
        })
    }

    /// Apply the last action's `outcome` (and a measured pose) to the map,
    /// see `floor`, and bring the ways current; whether the last step lost
    /// the target over the top of the view.
    fn apply_outcome(&mut self, floor: &[f32], outcome: Outcome) -> Option<LostAbove> {
        let before = self.map.pose();
        let last = self.course.last_action();
        let from = (before.x, before.y, before.heading);
        let lost_above = self.tracker.lost_above(from, last, outcome);
        if let Some(last) = last {
            self.map.apply(last, outcome);
            if outcome == Outcome::Blocked {
                self.executor.drop_plan();
                if last == Action::Forward {
                    self.planner.blocked(before);
                }
            }
        }
        if let Some(m) = self.measured.take() {
            if m != self.map.pose() {
                self.map.relocate(m);
                self.executor.drop_plan();
                self.planner.relocated();
            }
        }
        self.course.begin_decision(outcome);
        let (hfov, blind) = (self.config.hfov_deg, self.config.floor_blind_m);
        self.planner.arrive(self.map.pose(), floor, hfov, blind);
        self.update_ways();
        self.course.count_step();
        self.executor.count_step();
        lost_above
    }

    /// The way to unseen floor, and to a view of the target: a target seen
    /// before is looked at from near, and given up when the views of its
    /// place miss it or no way to one is left.
    fn update_ways(&mut self) {
        let pose = self.map.pose();
        let (turn_s, move_s) = (self.config.turn_s, self.config.move_s);
        if !self
            .planner
            .update_explore(pose, self.params.frontier_worth_s, turn_s, move_s)
        {
            return;
        }
        let range = self.tracker.view_range(&self.params);
        let camera = Camera::at(&self.map, self.config.hfov_deg);
        let grid = self.planner.grid();
        self.tracker.count_missed_view(grid, pose, range, &camera);
        let (at, tried) = (self.tracker.estimate(), self.tracker.view_misses());
        if !self
            .planner
            .plan_approach(pose, at, range, tried, turn_s, move_s)
        {
            self.tracker.forget();
        }
    }

    fn snapshot(
        &self,
        frame: FrameFacts,
        outcome: Outcome,
        lost_above: Option<LostAbove>,
    ) -> crate::facts::Snapshot {
        let sources = Sources {
            target: &self.target,
            config: &self.config,
            params: &self.params,
            map: &self.map,
            window: &self.window,
            course: &self.course,
            planner: &self.planner,
            executor: &self.executor,
            tracker: &self.tracker,
        };
        crate::frame::snapshot(frame, &sources, outcome, lost_above.map(|l| l.distance))
    }

    /// Record what the rules made of this view in the map and the course;
    /// its landmark score.
    fn remember_view(&mut self, eval: &Evaluation, free_ahead: f64) -> f64 {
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
        let pose = self.map.pose();
        let keep = self.config.landmark_history;
        self.course
            .record_semantic((pose.x, pose.y), semantic, keep);
        landmark
    }
}

/// What each class seen is worth going to, from the knowledge's classes and
/// the rules' zone and RP.
fn worth<'a>(facts: &'a FactBuilder, eval: &'a Evaluation) -> Worth<'a> {
    Worth {
        targets: facts.classes_in("target_class"),
        passages: facts.classes_in("passage_class"),
        obstacles: facts.classes_in("obstacle_class"),
        low_zone: !eval.program.zone_low.is_empty(),
        rp: eval.program.rp.iter().map(|(c, r)| (*c, r.0)).collect(),
    }
}
