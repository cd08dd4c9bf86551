//! The typed facts that cross the engine's boundary: detections, actions,
//! outcomes, poses and the scene layout. Adapters (simulator, ROS, ONNX)
//! speak only these types.

use serde::{Deserialize, Serialize};
use std::fmt;

/// An RGB image, 8 bits per channel, row-major (re-exported from `image`).
pub type RgbImage = image::RgbImage;

/// An axis-aligned box in image pixels: `x0 <= x1`, `y0 <= y1`, origin top-left.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BBox {
    pub x0: f32,
    pub y0: f32,
    pub x1: f32,
    pub y1: f32,
}

impl BBox {
    pub fn new(x0: f32, y0: f32, x1: f32, y1: f32) -> Self {
        BBox {
            x0: x0.min(x1),
            y0: y0.min(y1),
            x1: x0.max(x1),
            y1: y0.max(y1),
        }
    }
    pub fn width(&self) -> f32 {
        self.x1 - self.x0
    }
    pub fn height(&self) -> f32 {
        self.y1 - self.y0
    }
    pub fn area(&self) -> f32 {
        self.width().max(0.0) * self.height().max(0.0)
    }
    pub fn center(&self) -> (f32, f32) {
        ((self.x0 + self.x1) * 0.5, (self.y0 + self.y1) * 0.5)
    }
    /// Intersection over union; 0 when either box is empty.
    pub fn iou(&self, other: &BBox) -> f32 {
        let ix = (self.x1.min(other.x1) - self.x0.max(other.x0)).max(0.0);
        let iy = (self.y1.min(other.y1) - self.y0.max(other.y0)).max(0.0);
        let inter = ix * iy;
        let union = self.area() + other.area() - inter;
        if union <= 0.0 {
            0.0
        } else {
            inter / union
        }
    }
}

/// One object found in a frame. `class` is an ontology class local name
/// (`Cup`, `Table`, `Door`), already mapped from the detector's own labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    pub class: String,
    pub confidence: f32,
    pub bbox: BBox,
}

/// The discrete action space of a wheeled base (paper, section III).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Action {
    Forward,
    Backward,
    RotateLeft,
    RotateRight,
    Stop(StopReason),
}

/// Why the robot stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum StopReason {
    /// The target is in view with enough confidence and close enough.
    Found,
    /// Every reachable location was scanned and nothing is left to try.
    NotFound,
}

impl Action {
    /// The name used in rules and fixtures: `forward`, `backward`,
    /// `rotate_left`, `rotate_right`, `stop_found`, `stop_not_found`.
    pub fn name(&self) -> &'static str {
        match self {
            Action::Forward => "forward",
            Action::Backward => "backward",
            Action::RotateLeft => "rotate_left",
            Action::RotateRight => "rotate_right",
            Action::Stop(StopReason::Found) => "stop_found",
            Action::Stop(StopReason::NotFound) => "stop_not_found",
        }
    }
    pub fn from_name(name: &str) -> Option<Action> {
        Some(match name {
            "forward" => Action::Forward,
            "backward" => Action::Backward,
            "rotate_left" => Action::RotateLeft,
            "rotate_right" => Action::RotateRight,
            "stop_found" => Action::Stop(StopReason::Found),
            "stop_not_found" => Action::Stop(StopReason::NotFound),
            _ => return None,
        })
    }
    pub const ALL: [Action; 6] = [
        Action::Forward,
        Action::Backward,
        Action::RotateLeft,
        Action::RotateRight,
        Action::Stop(StopReason::Found),
        Action::Stop(StopReason::NotFound),
    ];
    pub fn is_stop(&self) -> bool {
        matches!(self, Action::Stop(_))
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What happened to the last action, as the base reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// No action yet (the first frame of an episode).
    Start,
    /// The action was carried out.
    Moved,
    /// A translation would have collided and was not carried out.
    Blocked,
}

impl Outcome {
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Start => "start",
            Outcome::Moved => "moved",
            Outcome::Blocked => "blocked",
        }
    }
}

/// A pose on the GeoSem lattice: cell (x, y) in steps of M metres from the
/// start, heading in units of the rotation step (0 = the start heading,
/// counter-clockwise positive). With 45 degree rotations there are 8 headings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Pose {
    pub x: i32,
    pub y: i32,
    pub heading: u8,
}

/// Free space ahead, as estimated from the image: for each scene area the
/// distance in metres to the nearest obstacle seen along the floor
/// (`f32::INFINITY` when the floor reaches the horizon or image edge).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FreeSpace {
    pub per_area: Vec<f32>,
}

/// What the robot perceived in one frame, after detection.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Event time of the frame, seconds since the episode started.
    pub time: f64,
    /// Image size in pixels (width, height): needed to place boxes in areas.
    pub image_size: (u32, u32),
    pub detections: Vec<Detection>,
    pub free_space: FreeSpace,
}
