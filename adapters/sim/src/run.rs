//! geosem's engine as the simulator's robot: the engine configuration of a
//! world's robot and camera ([`engine_config_for`]), the engine on the
//! simulator's perception ([`EngineDriver`]: colour-key detector, free
//! floor from [`FloorSense`]), and [`run_episode`], one engine episode
//! through the one loop ([`crate::drive`]), as `geosem run` runs it.

use crate::episode::{drive, Clock, Decided, DriveOptions, Driver, EgoView, EpisodeResult};
use crate::{ColourKeyDetector, ColourKeyOptions, FloorFreeSpace, Palette, Sim, SimError, World};
use geosem_engine::{
    Decision, Engine, EngineConfig, EngineError, FreeSpace, FreeSpaceEstimator, Observation,
    Outcome, SceneLayout,
};
use std::sync::Arc;
use std::time::Instant;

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
pub(crate) type BuildFreeSpace = dyn Fn(&World) -> Box<dyn FreeSpaceEstimator> + Send + Sync;

/// Builds a free-space estimator for a world (its camera).
#[derive(Clone)]
pub struct FreeSpaceFactory(pub Arc<BuildFreeSpace>);

impl std::fmt::Debug for FreeSpaceFactory {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FreeSpaceFactory")
    }
}

/// The engine configuration that matches a world's robot and camera: the
/// one builder, for `geosem run`, the bench and the ROS node on a
/// simulated world.
pub fn engine_config_for(world: &World) -> EngineConfig {
    let r = &world.robot;
    let [w, h] = world.camera.image;
    let blind = FloorFreeSpace::new(world.camera, [0, 0, 0]).blind_distance(w, h);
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

/// The free floor of a frame: per scene area, and per image column.
#[derive(Debug, Clone)]
pub struct Floor {
    pub per_area: FreeSpace,
    /// Metres along each column's bearing, left to right (see
    /// [`FreeSpaceEstimator::columns`]).
    pub columns: Vec<f32>,
}

/// Where a robot's free floor comes from: the simulator's ground truth
/// ([`EgoView::floor_truth`]) through the camera's ground-plane geometry,
/// or an estimator on the image. The geometry gives the per-area reading
/// and the blind zone either way.
pub struct FloorSense {
    geometry: FloorFreeSpace,
    estimator: Option<Box<dyn FreeSpaceEstimator>>,
}

impl FloorSense {
    /// For `world`'s camera; the ground truth when `estimator` is `None`.
    pub fn new(world: &World, estimator: Option<Box<dyn FreeSpaceEstimator>>) -> FloorSense {
        FloorSense {
            geometry: FloorFreeSpace::new(world.camera, Palette::default().floor),
            estimator,
        }
    }

    /// The camera's ground-plane geometry (its blind zone).
    pub fn geometry(&self) -> &FloorFreeSpace {
        &self.geometry
    }

    /// The free floor of this frame.
    pub fn sense(&self, view: &EgoView<'_>, layout: &SceneLayout) -> Floor {
        match &self.estimator {
            None => {
                let columns = view.floor_truth.to_vec();
                Floor {
                    per_area: self.geometry.per_area(&columns, view.image.width(), layout),
                    columns,
                }
            }
            Some(e) => Floor {
                per_area: e.estimate(view.image, layout),
                columns: e.columns(view.image),
            },
        }
    }
}

/// geosem's engine on the simulator's perception: what
/// `Perception::observe_floor` does, with the floor from a [`FloorSense`].
pub struct EngineDriver {
    engine: Engine,
    detector: ColourKeyDetector,
    floor: FloorSense,
    no_floor_grid: bool,
}

impl EngineDriver {
    /// The colour-key detector (default palette) with `detector`'s options.
    pub fn new(engine: Engine, detector: ColourKeyOptions, floor: FloorSense) -> EngineDriver {
        EngineDriver {
            engine,
            detector: ColourKeyDetector::new(Palette::default(), detector),
            floor,
            no_floor_grid: false,
        }
    }

    /// The engine gets the per-area free space only, not the free floor per
    /// column: no floor grid.
    pub fn without_floor_grid(mut self) -> EngineDriver {
        self.no_floor_grid = true;
        self
    }

    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    pub fn into_engine(self) -> Engine {
        self.engine
    }
}

impl Driver for EngineDriver {
    type Decision = Decision;
    type Error = EpisodeError;

    fn decide(
        &mut self,
        view: &EgoView<'_>,
        outcome: Outcome,
    ) -> Result<Decided<Decision>, EpisodeError> {
        let detections =
            geosem_engine::Detector::detect(&mut self.detector, view.image).map_err(|source| {
                EpisodeError::Detect {
                    step: view.step,
                    source,
                }
            })?;
        let Floor {
            per_area,
            mut columns,
        } = self.floor.sense(view, self.engine.layout());
        let obs = Observation {
            time: view.time,
            image_size: view.image.dimensions(),
            detections,
            free_space: per_area,
        };
        if self.no_floor_grid {
            columns.clear();
        }
        let t1 = Instant::now();
        let decision = self.engine.decide_with_floor(&obs, &columns, outcome)?;
        Ok(Decided {
            decision,
            engine_time: Some(t1.elapsed()),
        })
    }
}

/// Run one episode with `engine` (built for the episode's target).
pub fn run_episode(
    world: &World,
    engine: Engine,
    options: &EpisodeOptions,
    on_step: impl FnMut(&crate::StepRecord),
) -> Result<EpisodeResult, EpisodeError> {
    let started = Instant::now();
    let target = options
        .target
        .clone()
        .unwrap_or_else(|| world.target.clone());
    // Success agrees with the rules' class hierarchy: what counts as the
    // target for the engine counts for the score.
    let mut world = world.clone();
    world.kinds.insert(target.clone(), engine.target_classes());
    let world = &world;
    let mut sim = Sim::new(world, options.seed)?;
    let estimator = options.free_space.as_ref().map(|f| (f.0)(world));
    sim.set_textured(estimator.is_some());
    let mut driver = EngineDriver::new(
        engine,
        options.detector.clone(),
        FloorSense::new(world, estimator),
    );
    if options.no_floor_grid {
        driver = driver.without_floor_grid();
    }
    let drive_options = DriveOptions {
        target,
        max_steps: options.max_steps,
        shortest: None,
        clock: Clock::MotionAndDecision,
    };
    let mut result = drive(&mut sim, &drive_options, &mut driver, on_step).map_err(|a| a.error)?;
    let mut engine = driver.into_engine();
    // The last scene's evidence, and any error of learning, now: not left
    // to the engine's Drop, which could only print it.
    result.learning_error = engine.flush_learning().err().map(Arc::new);
    result.landmarks = landmarks(&engine, &sim);
    result.wall_time = started.elapsed();
    Ok(result)
}

/// The landmarks of the engine's GeoSem map in world coordinates, scores
/// scaled to the best one.
fn landmarks(engine: &Engine, sim: &Sim) -> Vec<(f32, f32, f32)> {
    let map = engine.map();
    let scores: Vec<f64> = map.cells().map(|(_, c)| c.landmark).collect();
    let max_score = scores.iter().copied().fold(0.0, f64::max).max(1e-9);
    map.cells()
        .map(|(&(x, y), c)| {
            let (wx, wy, _) = sim.lattice_to_world(geosem_engine::Pose { x, y, heading: 0 });
            (wx, wy, (c.landmark / max_score) as f32)
        })
        .collect()
}
