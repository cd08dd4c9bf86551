//! geosem-sim: the simulator adapter of geosem.
//!
//! It stands in for the paper's Webots set-up: a building described in YAML
//! (`world.rs`), discrete actuation with rapier2d collision (`physics.rs`), an
//! RGB ego view from a 2.5D column ray caster (`render.rs`), a colour-key
//! detector (`detector.rs`) and a floor-boundary free-space estimator
//! (`freespace.rs`) implementing the engine's perception traits, and a
//! top-down picture of an episode (`topdown.rs`). [`Sim`] ties them together.
//! One episode loop ([`episode::drive`]) runs whatever decides (a
//! [`Driver`]: geosem's engine in [`run::run_episode`], the bench's
//! policies), and one set of metrics scores it ([`metrics`]).
//!
//! The engine sees only what a robot would: the rendered image and the
//! outcome of each action. Ground truth ([`Sim::is_success_pose`],
//! [`Sim::distance_to_target`], [`Sim::occupancy_grid`]) is for scoring.
//!
//! ```no_run
//! use geosem_sim::{Sim, World};
//! use geosem_engine::{Action, Detector};
//! let world = World::embedded("paper-cup")?;
//! let mut sim = Sim::new(&world, 0)?;
//! let mut detector = sim.detector(Default::default());
//! let detections = detector.detect(&sim.render())?;
//! let outcome = sim.execute(Action::Forward);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod actuation;
mod annotate;
mod detector;
mod episode;
mod freespace;
pub mod generate;
mod geometry;
pub mod metrics;
mod noise;
mod palette;
mod physics;
mod reach;
mod render;
mod replay;
mod run;
mod scene;
mod sim;
mod surface;
mod text;
mod topdown;
mod world;

pub use actuation::{Actuation, ActuationError};
pub use annotate::{annotate, Annotation};
pub use detector::{ColourKeyDetector, ColourKeyOptions};
pub use episode::{
    drive, top_down_of, Aborted, Choice, Clock, Decided, DriveOptions, Driver, EgoView,
    EpisodeResult, StepRecord,
};
pub use freespace::FloorFreeSpace;
pub use generate::{GenerateError, GenerateOptions, Generator};
pub use geometry::Obb;
pub use metrics::{spl, Standing};
pub use noise::{Noise, NoiseError};
pub use palette::{Palette, PaletteError, Rgb, DEFAULT_PALETTE_YAML};
pub use physics::Lattice;
pub use render::{piece_colours, Frame, Renderer};
pub use replay::Replay;
pub use run::{
    engine_config_for, run_episode, EngineDriver, EpisodeError, EpisodeOptions, Floor, FloorSense,
    FreeSpaceFactory,
};
pub use scene::{Piece, PieceKind, Scene};
pub use sim::{Grid, Sim, SimError, SuccessPose, MIN_VISIBLE_PIXELS};
pub use surface::{FloorMaterial, Surfaces};
pub use topdown::{score_colour, top_down, top_down_map, MapTransform, Overlay, TARGET_RING};
pub use world::{
    yaml_error_parts, CameraSpec, Gap, Object, Problem, RobotSpec, Room, StartPose, Wall, World,
    WorldError, Zone,
};
