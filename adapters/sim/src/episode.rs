//! One episode: the simulator renders the ego view, the engine decides, the
//! simulator executes, until the robot stops or the step limit is reached.
//! The engine sees only the image (through the colour-key detector and the
//! floor free-space estimator) and the outcome of each action; the ground
//! truth is used only to score.

use crate::{ColourKeyOptions, Sim, SimError, World};
use geosem_engine::{
    Action, Decision, Engine, EngineConfig, EngineError, FreeSpaceEstimator, Observation, Outcome,
    RgbImage, StopReason,
};
use std::sync::Arc;
use std::time::{Duration, Instant};

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EpisodeError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error("step {step}: detection failed: {source}")]
    Detect {
        step: u32,
        #[source]
        source: geosem_engine::DetectError,
    },
}

/// How to run an episode.
#[derive(Debug, Clone, Default)]
pub struct EpisodeOptions {
    /// The target class; the world's own target when `None`.
    pub target: Option<String>,
    pub seed: u64,
    /// At most this many actions; the world's `max_steps` when `None`.
    pub max_steps: Option<u32>,
    pub detector: ColourKeyOptions,
    /// Give the engine only the per-area free space, not the free floor
    /// per image column: no floor grid, the paper's Algorithm 1 alone.
    pub no_floor_grid: bool,
    /// Free floor from an estimator on textured, lit renders (built for the
    /// episode's world); `None`: the ground truth, the floor boundary of the
    /// renderer's owner buffer ([`Sim::floor_truth`]) on flat renders.
    pub free_space: Option<FreeSpaceFactory>,
}

/// A function that builds a free-space estimator for a world.
pub type BuildFreeSpace = dyn Fn(&World) -> Box<dyn FreeSpaceEstimator> + Send + Sync;

/// Builds a free-space estimator for a world (its camera).
#[derive(Clone)]
pub struct FreeSpaceFactory(pub Arc<BuildFreeSpace>);

impl std::fmt::Debug for FreeSpaceFactory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FreeSpaceFactory")
    }
}

/// One step as it happened.
#[derive(Debug, Clone)]
pub struct StepRecord {
    pub step: u32,
    pub decision: Decision,
    pub outcome: Option<Outcome>,
    /// World pose after the action (x, y, yaw).
    pub pose: (f32, f32, f32),
    /// Perception and decision, frame in to action out.
    pub decision_time: Duration,
    /// The part of `decision_time` spent in the engine's decision alone.
    pub engine_time: Duration,
}

/// How an episode ended.
#[derive(Debug, Clone)]
pub struct EpisodeResult {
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
    /// Simulated seconds: motion plus decision time.
    pub sim_time: f64,
    pub wall_time: Duration,
    pub distance_to_goal: Option<f64>,
    /// Geodesic shortest path from the start to a success pose (SPL's denominator).
    pub shortest: Option<f64>,
    pub records: Vec<StepRecord>,
    pub last_frame: RgbImage,
    /// Landmarks of the GeoSem map in world coordinates (x, y, score).
    pub landmarks: Vec<(f32, f32, f32)>,
    pub frames_dropped: u64,
    /// The engine's [`Engine::flush_learning`] at the episode's end failed:
    /// some of its scenes' evidence is not in the store (or, with an
    /// endpoint, was kept in the journal).
    pub learning_error: Option<std::sync::Arc<EngineError>>,
}

impl EpisodeResult {
    /// Success weighted by path length.
    pub fn spl(&self) -> f64 {
        spl(self.success, self.shortest, self.path_length)
    }
    /// SoftSPL: progress toward the goal weighted by path efficiency.
    pub fn soft_spl(&self) -> f64 {
        let (Some(l), Some(d)) = (self.shortest, self.distance_to_goal) else {
            return 0.0;
        };
        if l <= 0.0 {
            return 1.0;
        }
        let progress = (1.0 - d / l).clamp(0.0, 1.0);
        progress * l / self.path_length.max(l)
    }
    pub fn decision_latencies(&self) -> Vec<Duration> {
        self.records.iter().map(|r| r.decision_time).collect()
    }
}

/// Success weighted by path length: `shortest / max(path, shortest)` on
/// success, 0 otherwise; 1 on success when no shortest path is known.
/// One definition for the robot's episodes and people's games.
pub fn spl(success: bool, shortest: Option<f64>, path_length: f64) -> f64 {
    match (success, shortest) {
        (true, Some(l)) => l / path_length.max(l).max(1e-9),
        (true, None) => 1.0,
        _ => 0.0,
    }
}

/// The engine configuration that matches a world's robot and camera.
pub fn engine_config_for(world: &World) -> EngineConfig {
    let r = &world.robot;
    let [w, h] = world.camera.image;
    let blind = crate::FloorFreeSpace::new(world.camera, [0, 0, 0]).blind_distance(w, h);
    EngineConfig {
        step_m: r.step as f64,
        rotation_deg: r.rotation_step.round() as u32,
        hfov_deg: world.camera.hfov as f64,
        robot_radius_m: r.radius as f64 + 0.02,
        floor_blind_m: blind as f64,
        turn_s: (r.rotation_step / r.angular_speed) as f64,
        move_s: (r.step / r.linear_speed) as f64,
        ..EngineConfig::default()
    }
}

/// Run one episode with `engine` (built for the episode's target).
pub fn run_episode(
    world: &World,
    mut engine: Engine,
    options: &EpisodeOptions,
    mut on_step: impl FnMut(&StepRecord),
) -> Result<EpisodeResult, EpisodeError> {
    let started = Instant::now();
    let target = options
        .target
        .clone()
        .unwrap_or_else(|| world.target.clone());
    // Success agrees with the rules' class hierarchy: what counts as the
    // target for the engine counts for the score.
    let mut world = world.clone();
    let kinds = engine.target_classes();
    world.kinds.insert(target.clone(), kinds);
    let world = &world;
    let mut sim = Sim::new(world, options.seed)?;
    let shortest = sim.shortest_success_path(&target);
    let mut detector = sim.detector(options.detector.clone());
    let geometry = sim.free_space_estimator();
    let estimator = options.free_space.as_ref().map(|f| (f.0)(world));
    sim.set_textured(estimator.is_some());
    let layout = engine.layout().clone();
    let max_steps = options.max_steps.unwrap_or(world.max_steps);
    let mut outcome = Outcome::Start;
    let mut records = Vec::new();
    let mut decision_time_total = 0.0;
    let mut last_frame = sim.render();
    let mut stop = None;
    for step in 1..=max_steps {
        let frame = sim.render_frame();
        let truth = match &estimator {
            None => sim.floor_truth(&frame),
            Some(_) => Vec::new(),
        };
        let image = frame.image;
        let t0 = Instant::now();
        let detections = geosem_engine::Detector::detect(&mut detector, &image)
            .map_err(|source| EpisodeError::Detect { step, source })?;
        let (free_space, mut floor) = match &estimator {
            None => (geometry.per_area(&truth, image.width(), &layout), truth),
            Some(e) => (e.estimate(&image, &layout), e.columns(&image)),
        };
        let obs = Observation {
            time: sim.sim_time() + decision_time_total,
            image_size: image.dimensions(),
            detections,
            free_space,
        };
        if options.no_floor_grid {
            floor.clear();
        }
        let t1 = Instant::now();
        let decision = engine.decide_with_floor(&obs, &floor, outcome)?;
        let engine_time = t1.elapsed();
        let dt = t0.elapsed();
        decision_time_total += dt.as_secs_f64();
        last_frame = image;
        let action = decision.action;
        let result = if let Action::Stop(reason) = action {
            stop = Some(reason);
            None
        } else {
            Some(sim.execute(action))
        };
        let record = StepRecord {
            step,
            decision,
            outcome: result,
            pose: sim.pose(),
            decision_time: dt,
            engine_time,
        };
        on_step(&record);
        records.push(record);
        match result {
            Some(o) => outcome = o,
            None => break,
        }
    }
    // The last scene's evidence, and any error of learning, now: not left
    // to the engine's Drop, which could only print it.
    let learning_error = engine.flush_learning().err().map(std::sync::Arc::new);
    let declared_found = stop == Some(StopReason::Found);
    let success = declared_found && sim.is_success_pose(&target);
    let map = engine.map();
    let scores: Vec<f64> = map.cells().map(|(_, c)| c.landmark).collect();
    let max_score = scores.iter().copied().fold(0.0, f64::max).max(1e-9);
    let landmarks = map
        .cells()
        .map(|(&(x, y), c)| {
            let (wx, wy, _) = sim.lattice_to_world(geosem_engine::Pose { x, y, heading: 0 });
            (wx, wy, (c.landmark / max_score) as f32)
        })
        .collect();
    Ok(EpisodeResult {
        world: world.name.clone(),
        target: target.clone(),
        seed: options.seed,
        declared_found,
        declared_not_found: stop == Some(StopReason::NotFound),
        success,
        steps: records.len() as u32,
        path_length: sim.path_length(),
        sim_time: sim.sim_time() + decision_time_total,
        wall_time: started.elapsed(),
        distance_to_goal: sim.distance_to_target(&target).map(|d| d as f64),
        shortest,
        records,
        last_frame,
        landmarks,
        frames_dropped: 0,
        learning_error,
    })
}

/// The top-down picture of a finished episode.
pub fn top_down_of(world: &World, result: &EpisodeResult, seed: u64) -> Result<RgbImage, SimError> {
    // Replay the trajectory on a fresh simulator so the picture shows the
    // path that was driven. The target's subclasses are ringed too.
    let mut world = world.clone();
    world.kinds.insert(
        result.target.clone(),
        geosem_engine::classes_counting_as(&result.target),
    );
    let mut sim = Sim::new(&world, seed)?;
    for r in &result.records {
        if !r.decision.action.is_stop() {
            sim.execute(r.decision.action);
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
