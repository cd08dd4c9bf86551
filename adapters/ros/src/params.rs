//! Node parameters, read from a ROS 2 parameter file:
//!
//! ```yaml
//! geosem:
//!   ros__parameters:
//!     camera_topic: /camera/image_raw
//!     linear_speed: 0.5
//! ```
//!
//! The section is picked by node name (`geosem`, `/geosem`) or the wildcard
//! `/**`; keys left out keep their defaults, unknown keys are an error (a
//! typo should not silently keep a default). `ROS_DOMAIN_ID`,
//! `ROS_LOCALHOST_ONLY=1` and `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST` are
//! read from the environment, as `rcl` does.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Why parameters could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ParamError {
    #[error("cannot read parameter file {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("parameter file {path}: {source}")]
    Yaml {
        path: PathBuf,
        #[source]
        source: Box<serde_saphyr::Error>,
    },
    #[error("parameter file {path}, node {node}: {message}")]
    Invalid {
        path: PathBuf,
        node: String,
        message: String,
    },
    /// The node's `ros__parameters` are not its parameters (an unknown
    /// key, a wrong type).
    #[error("parameter file {path}, node {node}: {source}")]
    Schema {
        path: PathBuf,
        node: String,
        #[source]
        source: serde_json::Error,
    },
    #[error("ROS_DOMAIN_ID={0:?} is not a domain id (0..=232)")]
    DomainId(String),
}

/// DDS reliability of the camera subscription.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    /// Matches reliable publishers only (`rclcpp` default QoS).
    Reliable,
    /// Matches both (the `SensorDataQoS` of most camera drivers).
    BestEffort,
}

/// Which detector turns camera frames into detections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DetectorKind {
    /// The simulator's colour-key detector (simulation only).
    ColourKey,
    /// YOLOX / YOLOv8 through ONNX Runtime (real cameras).
    Onnx,
}

/// Where the ONNX brain's free floor comes from (`detector: onnx`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FreeSpaceKind {
    /// Not measured: every area reads as open, the floor grid never fills
    /// (a camera whose mounting is not known).
    Unknown,
    /// geosem-freespace's appearance estimator: the floor boundary per image
    /// column from the floor's look at the bottom of the view, through the
    /// camera's height, pitch and field of view.
    Appearance,
    /// geosem-onnx's segmentation estimator: the floor labels
    /// (`free_space_floor_labels`) of an ADE20K-style ONNX model
    /// (`free_space_model`), through the same camera geometry (Cargo
    /// feature `onnx`).
    Onnx,
}

/// Parameters of the `geosem` node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NodeParams {
    /// Start looking for this class at once (no goal needed); empty: wait
    /// for a `find_object` goal.
    pub target: String,
    pub camera_topic: String,
    pub cmd_vel_topic: String,
    pub map_topic: String,
    pub status_topic: String,
    /// `std_msgs/String` `moved` / `blocked` from the base, if it reports
    /// (the sim bridge does); without reports every action counts as moved.
    pub outcome_topic: String,
    pub action_name: String,
    /// `nav_msgs/Odometry` of the base; each step then ends when the
    /// odometry measures it (empty: timed steps, open loop).
    pub odom_topic: String,
    /// A step whose odometry shows no progress for this long ends as
    /// blocked, s.
    pub odom_timeout_s: f64,
    /// The odometry's fixed frame and the robot's frame.
    pub odom_frame: String,
    pub base_frame: String,
    /// Where the node publishes the transform `map_frame -> odom_frame`.
    pub tf_topic: String,
    /// `diagnostic_msgs/DiagnosticArray` of the node's counters and latencies.
    pub diagnostics_topic: String,
    /// With a goal running, warn (log and status) when no camera frame has
    /// come for this long, s.
    pub camera_timeout_s: f64,
    pub image_reliability: Reliability,
    /// Forward / backward speed, m/s.
    pub linear_speed: f64,
    /// Rotation speed, rad/s.
    pub angular_speed: f64,
    /// Length of one forward / backward step, m.
    pub step_m: f64,
    /// Angle of one rotation step, rad.
    pub rotation_step: f64,
    /// Wait after a motion before a frame is used, s (the base settles, the
    /// camera catches up).
    pub settle_s: f64,
    /// Wait at most this long after a motion for the base's `moved` /
    /// `blocked` report on `outcome_topic` before the next frame is used, s;
    /// 0: the base does not report (every action counts as moved). A base
    /// that reports (the sim bridge) should get a positive value, so a slow
    /// base never has its report or its new view missed.
    pub outcome_timeout_s: f64,
    /// A goal stops as not found after this many actions.
    pub max_steps: u32,
    pub detector: DetectorKind,
    /// ONNX model file, YOLOX or Ultralytics YOLOv8/YOLO11 (`detector: onnx`).
    pub onnx_model: String,
    /// Class names of the model, one per line (empty: the model's metadata,
    /// else a `*classes.txt` beside the model).
    pub onnx_classes: String,
    /// Class map file, model label -> ontology class (empty: the COCO map
    /// shipped in `models/classes/coco.yaml`).
    pub onnx_class_map: String,
    /// Keep detections scoring at least this, 0..1.
    pub onnx_score_threshold: f64,
    /// ONNX Runtime intra-op threads (0: ONNX Runtime chooses).
    pub onnx_threads: u32,
    /// A second model run only on frames where `onnx_model` finds nothing
    /// (the paper's detector chain); empty: none. It shares the class map
    /// and threshold; its class names come from its metadata or a file
    /// beside it.
    pub onnx_fallback_model: String,
    /// Horizontal field of view of the camera, degrees.
    pub camera_hfov_deg: f64,
    /// The ONNX brain's free space (`unknown`, `appearance` or `onnx`).
    pub free_space: FreeSpaceKind,
    /// `free_space: onnx`: the segmentation model file (logits
    /// `[1, classes, h, w]` or a label map `[1, h, w]`; ImageNet
    /// normalisation of RGB input).
    pub free_space_model: String,
    /// `free_space: onnx`: the labels that are floor, 0-based class indices
    /// (default ADE20K's floor 3 and rug 28).
    pub free_space_floor_labels: Vec<u32>,
    /// The camera's height above the floor, m (`free_space: appearance`).
    pub camera_height_m: f64,
    /// The camera's pitch, degrees, negative looking down (`free_space:
    /// appearance`).
    pub camera_pitch_deg: f64,
    /// `detector: colour-key`: the simulator world whose camera geometry the
    /// floor free-space estimator uses (empty: the default camera), and
    /// whose lattice the engine takes. Read by geosem-ros-sim's brain
    /// factory; geosem-ros's own refuses it.
    pub sim_world: String,
    /// The frame of the GeoSem map (markers, poses in feedback and
    /// result): the robot's pose at the goal's start; the node publishes
    /// it on `tf_topic` as the parent of `odom_frame`.
    pub map_frame: String,
    /// Use only the loopback interface for DDS (discovery and data). Set
    /// false to reach other hosts (RViz on a laptop).
    pub loopback_only: bool,
    /// Serve the browser viewer of the node's episodes (the page of
    /// `geosem watch`; geosem-ros-sim's `WebViewer`, which the `geosem`
    /// binary gives the node) on this port; 0: off.
    pub serve_port: u16,
    /// The viewer's address: loopback unless another is named.
    pub serve_bind: String,
    /// The rules' parameters file (rules/params.yaml's format, as `geosem
    /// run --params`), read at start-up; empty: the checkout's
    /// rules/params.yaml, else the one built in.
    pub params_file: String,
}

impl Default for NodeParams {
    fn default() -> Self {
        NodeParams {
            target: String::new(),
            camera_topic: "/camera/image_raw".into(),
            cmd_vel_topic: "/cmd_vel".into(),
            map_topic: "/geosem/map".into(),
            status_topic: "/geosem/status".into(),
            outcome_topic: "/geosem/outcome".into(),
            action_name: "/find_object".into(),
            odom_topic: "/odom".into(),
            odom_timeout_s: 2.0,
            odom_frame: "odom".into(),
            base_frame: "base_link".into(),
            tf_topic: "/tf".into(),
            diagnostics_topic: "/diagnostics".into(),
            camera_timeout_s: 5.0,
            image_reliability: Reliability::Reliable,
            linear_speed: 0.5,
            angular_speed: std::f64::consts::FRAC_PI_2,
            step_m: 0.25,
            rotation_step: std::f64::consts::FRAC_PI_4,
            settle_s: 0.2,
            outcome_timeout_s: 0.0,
            max_steps: 500,
            detector: DetectorKind::ColourKey,
            onnx_model: String::new(),
            onnx_classes: String::new(),
            onnx_class_map: String::new(),
            onnx_score_threshold: 0.3,
            onnx_threads: 1,
            onnx_fallback_model: String::new(),
            camera_hfov_deg: 70.0,
            free_space: FreeSpaceKind::Unknown,
            free_space_model: String::new(),
            free_space_floor_labels: vec![3, 28],
            camera_height_m: 0.8,
            camera_pitch_deg: -20.0,
            sim_world: String::new(),
            map_frame: "geosem_map".into(),
            loopback_only: true,
            serve_port: 0,
            serve_bind: "127.0.0.1".into(),
            params_file: String::new(),
        }
    }
}

/// Parameters of the `geosem_sim_bridge` node (geosem-ros-sim's
/// `SimBridge`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BridgeParams {
    pub world: String,
    pub camera_topic: String,
    pub cmd_vel_topic: String,
    pub outcome_topic: String,
    /// JSON `std_msgs/String`: pose, steps, whether the target is reached.
    pub sim_status_topic: String,
    /// Camera frames per second.
    pub camera_rate_hz: f64,
    /// `nav_msgs/Odometry` out (and `odom_frame -> base_frame` on `tf_topic`).
    pub odom_topic: String,
    pub tf_topic: String,
    pub odom_frame: String,
    pub base_frame: String,
    /// Wheel slip: the base moves this fraction slower than commanded (and
    /// the simulator's steps are closed-loop with this slip). Replaces the
    /// `slip` of `actuation`.
    pub slip: f64,
    /// The base's actuation noise, the spec of `geosem run --actuation`
    /// (`stall=0.05,odometry=0.02`; `none` or empty: the world file's). A
    /// stalled step does not move the base: the node sees no progress on
    /// the odometry and ends the step as blocked.
    pub actuation: String,
    pub loopback_only: bool,
}

impl Default for BridgeParams {
    fn default() -> Self {
        BridgeParams {
            world: "paper-cup".into(),
            camera_topic: "/camera/image_raw".into(),
            cmd_vel_topic: "/cmd_vel".into(),
            outcome_topic: "/geosem/outcome".into(),
            sim_status_topic: "/geosem/sim/status".into(),
            camera_rate_hz: 10.0,
            odom_topic: "/odom".into(),
            tf_topic: "/tf".into(),
            odom_frame: "odom".into(),
            base_frame: "base_link".into(),
            slip: 0.0,
            actuation: String::new(),
            loopback_only: true,
        }
    }
}

/// Read the section of `node` from a ROS 2 parameter file; defaults when the
/// file has no section for it.
pub fn load<T: DeserializeOwned + Default>(path: &Path, node: &str) -> Result<T, ParamError> {
    let text = std::fs::read_to_string(path).map_err(|source| ParamError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, node).map_err(|e| match e {
        ParamError::Yaml { source, .. } => ParamError::Yaml {
            path: path.to_path_buf(),
            source,
        },
        ParamError::Schema { node, source, .. } => ParamError::Schema {
            path: path.to_path_buf(),
            node,
            source,
        },
        ParamError::Invalid { node, message, .. } => ParamError::Invalid {
            path: path.to_path_buf(),
            node,
            message,
        },
        other => other,
    })
}

/// [`load`] from text (errors carry an empty path).
pub fn parse<T: DeserializeOwned + Default>(text: &str, node: &str) -> Result<T, ParamError> {
    let doc: serde_json::Value = if text.trim().is_empty() {
        serde_json::Value::Null
    } else {
        serde_saphyr::from_str(text).map_err(|e| ParamError::Yaml {
            path: PathBuf::new(),
            source: Box::new(e),
        })?
    };
    let invalid = |message: String| ParamError::Invalid {
        path: PathBuf::new(),
        node: node.to_string(),
        message,
    };
    let section = match &doc {
        serde_json::Value::Null => None,
        serde_json::Value::Object(map) => [node.to_string(), format!("/{node}"), "/**".to_string()]
            .iter()
            .find_map(|k| map.get(k)),
        _ => return Err(invalid("the file must be a map of node names".into())),
    };
    let Some(section) = section else {
        return Ok(T::default());
    };
    let params = match section.get("ros__parameters") {
        Some(p) => p.clone(),
        None => {
            return Err(invalid(
                "the node section has no `ros__parameters` key".into(),
            ))
        }
    };
    serde_json::from_value(params).map_err(|source| ParamError::Schema {
        path: PathBuf::new(),
        node: node.to_string(),
        source,
    })
}

/// `ROS_DOMAIN_ID`, 0 when unset or empty.
pub(crate) fn domain_id_from_env() -> Result<u16, ParamError> {
    match std::env::var("ROS_DOMAIN_ID") {
        Err(_) => Ok(0),
        Ok(s) if s.trim().is_empty() => Ok(0),
        Ok(s) => match s.trim().parse::<u16>() {
            Ok(id) if id <= 232 => Ok(id),
            _ => Err(ParamError::DomainId(s)),
        },
    }
}

/// Whether the environment asks for localhost-only DDS.
pub(crate) fn localhost_only_from_env() -> bool {
    std::env::var("ROS_LOCALHOST_ONLY").is_ok_and(|v| v.trim() == "1")
        || std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE")
            .is_ok_and(|v| v.trim().eq_ignore_ascii_case("localhost"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ros_parameter_file_sections() {
        let yaml = "geosem:\n  ros__parameters:\n    linear_speed: 0.3\n    detector: onnx\n    image_reliability: best_effort\n\
                    geosem_sim_bridge:\n  ros__parameters:\n    camera_rate_hz: 5.0\n";
        let p: NodeParams = parse(yaml, "geosem").unwrap();
        assert_eq!(p.linear_speed, 0.3);
        assert_eq!(p.detector, DetectorKind::Onnx);
        assert_eq!(p.image_reliability, Reliability::BestEffort);
        assert_eq!(p.step_m, 0.25);
        let b: BridgeParams = parse(yaml, "geosem_sim_bridge").unwrap();
        assert_eq!(b.camera_rate_hz, 5.0);
        let w: NodeParams =
            parse("/**:\n  ros__parameters:\n    max_steps: 7\n", "geosem").unwrap();
        assert_eq!(w.max_steps, 7);
        let none: NodeParams = parse("other:\n  ros__parameters: {}\n", "geosem").unwrap();
        assert_eq!(none, NodeParams::default());
    }

    #[test]
    fn typos_are_errors() {
        let e = parse::<NodeParams>(
            "geosem:\n  ros__parameters:\n    linear_sped: 0.3\n",
            "geosem",
        )
        .unwrap_err();
        assert!(e.to_string().contains("linear_sped"), "{e}");
        // serde's error is kept as the cause, not only as text.
        assert!(matches!(e, ParamError::Schema { .. }), "{e:?}");
        assert!(std::error::Error::source(&e).is_some());
        assert!(parse::<NodeParams>("geosem:\n  linear_speed: 0.3\n", "geosem").is_err());
    }
}

#[cfg(test)]
mod example_file {
    #[test]
    fn shipped_parameter_file_parses() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("params/geosem.yaml");
        let n: super::NodeParams = super::load(&path, "geosem").unwrap();
        // The file writes pi/2 and pi/4 to 7 decimals.
        assert!((n.angular_speed - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert!((n.rotation_step - std::f64::consts::FRAC_PI_4).abs() < 1e-6);
        assert_eq!(
            n,
            super::NodeParams {
                angular_speed: n.angular_speed,
                rotation_step: n.rotation_step,
                ..Default::default()
            }
        );
        let b: super::BridgeParams = super::load(&path, "geosem_sim_bridge").unwrap();
        assert_eq!(b, super::BridgeParams::default());
    }
}
