//! geosem-ros-sim: where geosem's ROS 2 node (geosem-ros) meets the
//! simulator (geosem-sim) and the browser (geosem-web), so that the node
//! itself depends on neither.
//!
//! - [`bridge::SimBridge`]: the simulator as a ROS robot (ego view, odometry
//!   and TF out, `cmd_vel` in, with the actuation noise of `geosem run
//!   --actuation`: slip, stalls), for closed-loop tests through ROS alone.
//! - [`brain::factory`]: the brains the `detector` parameter asks for, with
//!   the simulator's: the colour-key detector and floor free space
//!   (`detector: colour-key`), and `sim_world`'s camera and lattice; the
//!   ONNX detector is geosem-ros's.
//! - [`viewer::WebViewer`]: the node's goals in the browser (`serve_port`),
//!   a [`geosem_ros::GoalObserver`].
//!
//! The `geosem` binary (`geosem ros`, `geosem ros sim-bridge`) wires them
//! into the node.

pub mod brain;
mod bridge;
mod viewer;

pub use bridge::SimBridge;
pub use viewer::WebViewer;
