//! The episode loop, one for every robot the simulator drives: render the
//! ego view, let the [`Driver`] decide (its perception included: detector
//! and free space are part of the decision time), execute, until a stop or
//! the step limit. `geosem run` drives geosem's engine through it
//! ([`crate::run_episode`]), the bench its policies.
//!
//! The driver sees only what a robot would: the rendered image, the event
//! time, and the outcome of its last action ([`EgoView::floor_truth`] is the
//! simulator's floor boundary, for the drivers that stand it in for a free
//! space estimator). The ground truth is read only to score
//! ([`crate::metrics`]): success (stopped declaring "found" at a success
//! pose), the distance left to the goal, whether the target was ever in view.

use crate::metrics::{self, Standing};
use crate::{PieceKind, Sim, SimError, World, MIN_VISIBLE_PIXELS};
use geosem_engine::{Action, Decision, Outcome, RgbImage, StopReason};
use std::time::{Duration, Instant};

/// One frame as the robot sees it.
pub struct EgoView<'a> {
    /// The step this frame is for, from 1.
    pub step: u32,
    pub image: &'a RgbImage,
    /// Event time of the frame, simulated seconds since the start (see
    /// [`Clock`]).
    pub time: f64,
    /// The simulator's ground-truth free floor per image column (its owner
    /// buffer, [`Sim::floor_truth`]): for a driver that stands it in for a
    /// floor estimator, nothing else.
    pub floor_truth: &'a [f32],
}

/// What a driver decides: an action, or something that carries one (the
/// engine's [`Decision`] with its explanation).
pub trait Choice {
    fn action(&self) -> Action;
}

impl Choice for Action {
    fn action(&self) -> Action {
        *self
    }
}

impl Choice for Decision {
    fn action(&self) -> Action {
        self.action
    }
}

/// A driver's answer for one frame.
#[derive(Debug, Clone)]
pub struct Decided<D> {
    pub decision: D,
    /// The part of the decision time spent deciding after perception, when
    /// the driver tells them apart; `None`: all of it.
    pub engine_time: Option<Duration>,
}

/// Whatever decides, frame by frame, what the robot does next.
pub trait Driver {
    type Decision: Choice;
    type Error;
    /// The next decision for this frame, after the last action ended with
    /// `outcome` ([`Outcome::Start`] on the first frame).
    fn decide(
        &mut self,
        view: &EgoView<'_>,
        outcome: Outcome,
    ) -> Result<Decided<Self::Decision>, Self::Error>;
}

/// Which clock the event time given to the driver follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Clock {
    /// The simulated motion plus the measured decision time so far, as
    /// docs/design.md defines simulated time (`geosem run`).
    #[default]
    MotionAndDecision,
    /// The simulated motion alone, so that a run is reproducible whatever
    /// the machine's speed (the bench; decision time is under 1% of it).
    Motion,
}

/// How [`drive`] runs an episode.
#[derive(Debug, Clone, Default)]
pub struct DriveOptions {
    /// The class to find.
    pub target: String,
    /// At most this many actions; the world's `max_steps` when `None`.
    pub max_steps: Option<u32>,
    /// The shortest path to a success pose (SPL's denominator) when it is
    /// known already (a planned episode); computed at the start when `None`.
    pub shortest: Option<f64>,
    pub clock: Clock,
}

/// One step as it happened.
#[derive(Debug, Clone)]
pub struct StepRecord<D = Decision> {
    pub step: u32,
    pub decision: D,
    pub outcome: Option<Outcome>,
    /// World pose after the action (x, y, yaw).
    pub pose: (f32, f32, f32),
    /// Perception and decision, frame in to action out.
    pub decision_time: Duration,
    /// The part of `decision_time` spent in the engine's decision alone
    /// (all of it for a driver that does not tell them apart).
    pub engine_time: Duration,
}

/// How an episode ended.
#[derive(Debug, Clone)]
pub struct EpisodeResult<D = Decision> {
    pub world: String,
    pub target: String,
    pub seed: u64,
    /// The robot stopped declaring "found".
    pub declared_found: bool,
    /// The robot stopped declaring "not found".
    pub declared_not_found: bool,
    /// Declared found while the target was in view and within the success distance.
    pub success: bool,
    pub steps: u32,
    pub path_length: f64,
    /// Simulated seconds of motion alone.
    pub motion_time: f64,
    /// Simulated seconds: motion plus decision time.
    pub sim_time: f64,
    pub wall_time: Duration,
    /// Straight-line distance from the end pose to the nearest instance of
    /// the target.
    pub distance_to_target: Option<f64>,
    /// Geodesic distance from the end pose to a success pose
    /// ([`metrics::distance_to_goal`]).
    pub distance_to_goal: Option<f64>,
    /// Geodesic shortest path from the start to a success pose (SPL's denominator).
    pub shortest: Option<f64>,
    /// Whether the target was ever in view (at least [`MIN_VISIBLE_PIXELS`]
    /// pixels of an instance in a frame the driver saw).
    pub target_seen: bool,
    pub records: Vec<StepRecord<D>>,
    pub last_frame: RgbImage,
    /// Landmarks of the GeoSem map in world coordinates (x, y, score); empty
    /// for a driver without one.
    pub landmarks: Vec<(f32, f32, f32)>,
    pub frames_dropped: u64,
    /// The engine's [`geosem_engine::Engine::flush_learning`] at the
    /// episode's end failed: some of its scenes' evidence is not in the
    /// store (or, with an endpoint, was kept in the journal).
    pub learning_error: Option<std::sync::Arc<geosem_engine::EngineError>>,
}

impl<D> EpisodeResult<D> {
    /// Success weighted by path length ([`metrics::spl`]).
    pub fn spl(&self) -> f64 {
        metrics::spl(self.success, self.shortest, self.path_length)
    }
    /// Progress toward the goal weighted by path efficiency ([`metrics::soft_spl`]).
    pub fn soft_spl(&self) -> f64 {
        metrics::soft_spl(
            self.success,
            self.shortest,
            self.distance_to_goal,
            self.path_length,
        )
    }
    pub fn decision_latencies(&self) -> Vec<Duration> {
        self.records.iter().map(|r| r.decision_time).collect()
    }
}

/// A driver failed in the middle of an episode.
#[derive(Debug)]
pub struct Aborted<E> {
    pub error: E,
    /// Whether the target had been in view, the frame of the failed
    /// decision included.
    pub target_seen: bool,
}

/// Runs one episode on `sim` (a fresh simulator, textured or not as the
/// driver's perception wants) with `driver`; `on_step` is called after each
/// step.
pub fn drive<D: Driver + ?Sized>(
    sim: &mut Sim,
    options: &DriveOptions,
    driver: &mut D,
    mut on_step: impl FnMut(&StepRecord<D::Decision>),
) -> Result<EpisodeResult<D::Decision>, Aborted<D::Error>> {
    let started = Instant::now();
    let target = options.target.as_str();
    let shortest = options
        .shortest
        .or_else(|| sim.shortest_success_path(target));
    let (world_name, seed) = (sim.world().name.clone(), sim.seed());
    let max_steps = options.max_steps.unwrap_or(sim.world().max_steps);
    let target_pieces = target_pieces(sim, target);
    let n_pieces = sim.scene().pieces.len();
    let mut target_seen = false;
    let mut outcome = Outcome::Start;
    let mut records = Vec::new();
    let mut decision_time_total = 0.0;
    let mut last_frame = None;
    let mut stop = None;
    for step in 1..=max_steps {
        let frame = sim.render_frame();
        if !target_seen {
            let counts = frame.pixel_counts(n_pieces);
            target_seen = target_pieces
                .iter()
                .any(|&k| counts[k] >= MIN_VISIBLE_PIXELS);
        }
        let floor_truth = sim.floor_truth(&frame);
        let time = match options.clock {
            Clock::MotionAndDecision => sim.sim_time() + decision_time_total,
            Clock::Motion => sim.sim_time(),
        };
        let t0 = Instant::now();
        let decided = driver
            .decide(
                &EgoView {
                    step,
                    image: &frame.image,
                    time,
                    floor_truth: &floor_truth,
                },
                outcome,
            )
            .map_err(|error| Aborted { error, target_seen })?;
        let dt = t0.elapsed();
        decision_time_total += dt.as_secs_f64();
        last_frame = Some(frame.image);
        let action = decided.decision.action();
        let result = if let Action::Stop(reason) = action {
            stop = Some(reason);
            None
        } else {
            Some(sim.execute(action))
        };
        let record = StepRecord {
            step,
            decision: decided.decision,
            outcome: result,
            pose: sim.pose(),
            decision_time: dt,
            engine_time: decided.engine_time.unwrap_or(dt),
        };
        on_step(&record);
        records.push(record);
        match result {
            Some(o) => outcome = o,
            None => break,
        }
    }
    let standing = Standing::of(sim, target);
    let declared_found = stop == Some(StopReason::Found);
    Ok(EpisodeResult {
        world: world_name,
        target: target.to_string(),
        seed,
        declared_found,
        declared_not_found: stop == Some(StopReason::NotFound),
        success: declared_found && standing.at_goal,
        steps: records.len() as u32,
        path_length: sim.path_length(),
        motion_time: sim.sim_time(),
        sim_time: sim.sim_time() + decision_time_total,
        wall_time: started.elapsed(),
        distance_to_target: standing.distance_to_target.map(f64::from),
        distance_to_goal: metrics::distance_to_goal(sim, target, standing.at_goal),
        shortest,
        target_seen,
        records,
        last_frame: last_frame.unwrap_or_else(|| sim.render()),
        landmarks: Vec::new(),
        frames_dropped: 0,
        learning_error: None,
    })
}

/// The scene pieces of the instances of what counts as `target`.
fn target_pieces(sim: &Sim, target: &str) -> Vec<usize> {
    let world = sim.world();
    sim.scene()
        .pieces
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, PieceKind::Object(i) if world.counts_as(&world.objects[i].class, target)))
        .map(|(k, _)| k)
        .collect()
}

/// The top-down picture of a finished episode.
pub fn top_down_of<D: Choice>(
    world: &World,
    result: &EpisodeResult<D>,
    seed: u64,
) -> Result<RgbImage, SimError> {
    // Replay the trajectory on a fresh simulator so the picture shows the
    // path that was driven. The target's subclasses are ringed too.
    let mut world = world.clone();
    world.kinds.insert(
        result.target.clone(),
        geosem_engine::classes_counting_as(&result.target),
    );
    let mut sim = Sim::new(&world, seed)?;
    for r in &result.records {
        let action = r.decision.action();
        if !action.is_stop() {
            sim.execute(action);
        }
    }
    let mut overlay = sim.overlay(&result.landmarks);
    overlay.target = Some(result.target.clone());
    Ok(crate::topdown::top_down(
        sim.world(),
        sim.scene(),
        sim.palette(),
        &overlay,
        40.0,
    ))
}
