//! geosem-ros: geosem as a ROS 2 node, in pure Rust (ros2-client over
//! RustDDS; no ROS installation needed to build or run).
//!
//! - [`node::GeosemNode`]: camera (`sensor_msgs/Image`) in, `cmd_vel`
//!   (`geometry_msgs/Twist`) out, a `find_object` action server, the GeoSem
//!   map as `visualization_msgs/MarkerArray` and a JSON status topic.
//! - `client.rs`: a `find_object` goal client.
//! - `onnx` (Cargo feature `onnx`): the YOLOX / YOLOv8 detector on real
//!   cameras (`detector: onnx`).
//! - [`observer::GoalObserver`]: what watches the goals from outside ROS
//!   (the browser viewer).
//! - [`netns`]: run DDS tests inside a private network namespace that has
//!   only loopback.
//!
//! The adapter knows nothing of rules: the brain ([`brain::Brain`]) is the
//! geosem engine with a detector, or a scripted stand-in for tests. Nor does
//! it know the simulator: the sim bridge (the simulator as a ROS robot),
//! the colour-key brain and the browser viewer are in geosem-ros-sim, and
//! the `geosem` binary wires them in.

pub mod brain;
mod client;
pub mod dds;
pub mod image;
mod markers;
mod motion;
pub mod msg;
pub mod netns;
mod node;
mod observer;
/// The ONNX detector (`detector: onnx`), with the Cargo feature `onnx`.
#[cfg(feature = "onnx")]
mod onnx;
mod params;
mod stats;

pub use brain::{
    Brain, BrainDecision, BrainError, BrainFactory, FreeSpaceFactory, MapView, ScriptedBrain,
};
pub use client::{find_object, FindOutcome};
pub use dds::{Network, RosError};
pub use motion::{wrap_angle, MotionError, Planar, TwistIntegrator};
pub use node::GeosemNode;
pub use observer::GoalObserver;
pub use params::{
    load as load_params, parse as parse_params, BridgeParams, DetectorKind, FreeSpaceKind,
    NodeParams, ParamError, Reliability,
};
pub use stats::{NodeStats, StatsSnapshot};

/// Process plumbing for the `geosem ros` commands.
pub mod process {
    use std::future::Future;

    /// `env_logger` at `info` for geosem (override with `RUST_LOG`), on stderr.
    pub fn init_logging() {
        let env =
            env_logger::Env::default().default_filter_or("warn,rustdds=error,geosem_ros=info");
        let _ = env_logger::Builder::from_env(env)
            .format_timestamp_millis()
            .try_init();
    }

    /// A future that resolves on Ctrl-C (SIGINT) or SIGTERM. Call once per
    /// process.
    pub fn shutdown_signal() -> Result<impl Future<Output = ()> + Send + 'static, crate::RosError> {
        let (tx, rx) = smol::channel::bounded::<()>(1);
        ctrlc::set_handler(move || {
            let _ = tx.try_send(());
        })
        .map_err(crate::RosError::Signal)?;
        Ok(async move {
            let _ = rx.recv().await;
        })
    }
}
