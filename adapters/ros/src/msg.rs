//! ROS 2 message types, as serde structs whose CDR encoding is the one
//! `rmw` uses (field order is the wire format: keep it in the `.msg` order).
//!
//! Only the messages geosem speaks are here: `sensor_msgs/Image` (its `data`
//! goes through `serde_bytes`, about 25x faster than a plain `Vec<u8>` for a
//! 640x480 frame, same bytes on the wire), `geometry_msgs/Twist`,
//! `visualization_msgs/MarkerArray` with what it needs, `std_msgs/String`
//! and the `geosem_interfaces/action/FindObject` action
//! (`interfaces/geosem_interfaces/action/FindObject.action`).

use ros2_client::Message;
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// The current wall-clock time (what `rclcpp::Clock` gives by default).
    pub fn now() -> Time {
        let d = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        Time {
            sec: d.as_secs() as i32,
            nanosec: d.subsec_nanos(),
        }
    }
    pub fn as_secs_f64(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// `builtin_interfaces/Duration`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RosDuration {
    pub sec: i32,
    pub nanosec: u32,
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

impl Header {
    pub fn now(frame_id: &str) -> Header {
        Header {
            stamp: Time::now(),
            frame_id: frame_id.to_string(),
        }
    }
}

/// `std_msgs/String`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StringMsg {
    pub data: String,
}
impl Message for StringMsg {}

/// `std_msgs/ColorRGBA`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ColorRGBA {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

/// `sensor_msgs/Image`. `data` is `height * step` bytes, row-major.
#[derive(Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Image {
    pub header: Header,
    pub height: u32,
    pub width: u32,
    /// `rgb8`, `bgr8`, `mono8`, ... (see `sensor_msgs/image_encodings.hpp`).
    pub encoding: String,
    pub is_bigendian: u8,
    /// Bytes per row (at least `width * channels`).
    pub step: u32,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}
impl Message for Image {}

impl std::fmt::Debug for Image {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Image")
            .field("header", &self.header)
            .field("height", &self.height)
            .field("width", &self.width)
            .field("encoding", &self.encoding)
            .field("step", &self.step)
            .field("data_len", &self.data.len())
            .finish()
    }
}

/// `sensor_msgs/CompressedImage` (inside `Marker`, always empty here).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/Point`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `geometry_msgs/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}
impl Default for Quaternion {
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}
impl Quaternion {
    /// A rotation of `yaw` radians about +z.
    pub fn from_yaw(yaw: f64) -> Quaternion {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: (yaw * 0.5).sin(),
            w: (yaw * 0.5).cos(),
        }
    }

    /// The rotation about +z (a planar base's heading), radians.
    pub fn yaw(&self) -> f64 {
        let q = self;
        (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    }
}

/// `geometry_msgs/Pose`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Point,
    pub orientation: Quaternion,
}

/// `geometry_msgs/Twist`: `linear.x` forward (m/s), `angular.z`
/// counter-clockwise (rad/s).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}
impl Message for Twist {}

impl Twist {
    pub const ZERO: Twist = Twist {
        linear: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
    };
    /// A planar base command: forward speed and yaw rate.
    pub fn planar(linear_x: f64, angular_z: f64) -> Twist {
        Twist {
            linear: Vector3 {
                x: linear_x,
                ..Default::default()
            },
            angular: Vector3 {
                z: angular_z,
                ..Default::default()
            },
        }
    }
    pub fn is_zero(&self) -> bool {
        *self == Twist::ZERO
    }
}

/// `visualization_msgs/UVCoordinate`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct UVCoordinate {
    pub u: f32,
    pub v: f32,
}

/// `visualization_msgs/MeshFile`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshFile {
    pub filename: String,
    #[serde(with = "serde_bytes")]
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker` (Humble and later layout).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    pub r#type: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRGBA,
    pub lifetime: RosDuration,
    pub frame_locked: bool,
    pub points: Vec<Point>,
    pub colors: Vec<ColorRGBA>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UVCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}

impl Marker {
    pub const ARROW: i32 = 0;
    pub const CUBE: i32 = 1;
    pub const SPHERE: i32 = 2;
    pub const CYLINDER: i32 = 3;
    pub const LINE_STRIP: i32 = 4;
    pub const LINE_LIST: i32 = 5;
    pub const CUBE_LIST: i32 = 6;
    pub const SPHERE_LIST: i32 = 7;
    pub const POINTS: i32 = 8;
    pub const TEXT_VIEW_FACING: i32 = 9;
    pub const ADD: i32 = 0;
    pub const DELETE: i32 = 2;
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MarkerArray {
    pub markers: Vec<Marker>,
}
impl Message for MarkerArray {}

/// `geosem_interfaces/action/FindObject`: goal.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectGoal {
    /// An ontology class local name: `Cup`, `Laptop`, ...
    pub target_class: String,
}
impl Message for FindObjectGoal {}

/// `geosem_interfaces/action/FindObject`: result.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectResult {
    pub found: bool,
    pub steps: u32,
    pub time_s: f64,
    pub reason: String,
    /// The robot's pose in `map_frame` at the end.
    pub robot_pose: Pose,
    /// The target's estimated pose in `map_frame` (position only), valid
    /// when `object_known`.
    pub object_pose: Pose,
    pub object_known: bool,
}
impl Message for FindObjectResult {}

/// `geosem_interfaces/action/FindObject`: feedback.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FindObjectFeedback {
    /// `forward`, `rotate_left`, ... `stop_found`.
    pub action: String,
    /// The rule that chose the action (`rules/policy.dl` name and line).
    pub rule: String,
    /// The detected object the robot is heading for, or empty.
    pub best_candidate: String,
    pub steps: u32,
    /// The robot's pose in `map_frame`.
    pub robot_pose: Pose,
    /// The target's estimated pose in `map_frame`, valid when `object_known`.
    pub object_pose: Pose,
    pub object_known: bool,
}
impl Message for FindObjectFeedback {}

/// `geometry_msgs/PoseWithCovariance`: the covariance is 36 `float64`
/// (row-major 6x6), written as six rows of six (the same bytes on the wire:
/// a fixed array has no length prefix in CDR).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    pub covariance: [[f64; 6]; 6],
}

/// `geometry_msgs/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    pub covariance: [[f64; 6]; 6],
}

/// `nav_msgs/Odometry`: the base's pose in `header.frame_id` (`odom`) and
/// its velocity in `child_frame_id` (`base_link`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}
impl Message for Odometry {}

impl Odometry {
    /// A planar odometry message: `(x, y, yaw)` in `frame`, velocity in `child`.
    pub fn planar(frame: &str, child: &str, x: f64, y: f64, yaw: f64, twist: Twist) -> Odometry {
        Odometry {
            header: Header::now(frame),
            child_frame_id: child.to_string(),
            pose: PoseWithCovariance {
                pose: Pose {
                    position: Point { x, y, z: 0.0 },
                    orientation: Quaternion::from_yaw(yaw),
                },
                covariance: [[0.0; 6]; 6],
            },
            twist: TwistWithCovariance {
                twist,
                covariance: [[0.0; 6]; 6],
            },
        }
    }
    /// `(x, y, yaw)` of the pose (yaw from the quaternion, about +z).
    pub fn planar_pose(&self) -> (f64, f64, f64) {
        let p = &self.pose.pose;
        (p.position.x, p.position.y, p.orientation.yaw())
    }
}

/// `geometry_msgs/Transform`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`: `child_frame_id` in `header.frame_id`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}

impl TransformStamped {
    /// `child` at `(x, y, yaw)` in `parent`, stamped now.
    pub fn planar(parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> TransformStamped {
        TransformStamped {
            header: Header::now(parent),
            child_frame_id: child.to_string(),
            transform: Transform {
                translation: Vector3 { x, y, z: 0.0 },
                rotation: Quaternion::from_yaw(yaw),
            },
        }
    }
}

/// `tf2_msgs/TFMessage` (the `/tf` and `/tf_static` topics).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TFMessage {
    pub transforms: Vec<TransformStamped>,
}
impl Message for TFMessage {}

/// `diagnostic_msgs/KeyValue`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    pub key: String,
    pub value: String,
}

/// `diagnostic_msgs/DiagnosticStatus`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// [`DiagnosticStatus::OK`], `WARN`, `ERROR` or `STALE`.
    pub level: u8,
    pub name: String,
    pub message: String,
    pub hardware_id: String,
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    pub const OK: u8 = 0;
    pub const WARN: u8 = 1;
    pub const ERROR: u8 = 2;
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/DiagnosticArray` (the `/diagnostics` topic).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    pub header: Header,
    pub status: Vec<DiagnosticStatus>,
}
impl Message for DiagnosticArray {}

impl Pose {
    /// A planar pose: `(x, y)` and a heading.
    pub fn planar(x: f64, y: f64, yaw: f64) -> Pose {
        Pose {
            position: Point { x, y, z: 0.0 },
            orientation: Quaternion::from_yaw(yaw),
        }
    }
}

/// ROS type names, as ros2-client wants them.
pub mod types {
    use ros2_client::{ActionTypeName, MessageTypeName};
    pub fn image() -> MessageTypeName {
        MessageTypeName::new("sensor_msgs", "Image")
    }
    pub fn twist() -> MessageTypeName {
        MessageTypeName::new("geometry_msgs", "Twist")
    }
    pub fn marker_array() -> MessageTypeName {
        MessageTypeName::new("visualization_msgs", "MarkerArray")
    }
    pub fn string() -> MessageTypeName {
        MessageTypeName::new("std_msgs", "String")
    }
    pub fn odometry() -> MessageTypeName {
        MessageTypeName::new("nav_msgs", "Odometry")
    }
    pub fn tf() -> MessageTypeName {
        MessageTypeName::new("tf2_msgs", "TFMessage")
    }
    pub fn diagnostics() -> MessageTypeName {
        MessageTypeName::new("diagnostic_msgs", "DiagnosticArray")
    }
    pub fn find_object() -> ActionTypeName {
        ActionTypeName::new("geosem_interfaces", "FindObject")
    }
}
