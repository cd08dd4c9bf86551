//! The camera's geometry at one decision: where it is and which way it
//! looks (metres and radians, start frame), and the bearing of an image
//! column. The fact builder, the target tracker and the planner's worth
//! marks all place what is seen by it, so they agree on where a thing is.

use crate::map::GeoSemMap;
use nalgebra::{Isometry2, Point2, Vector2};

/// The camera of the robot at its map pose, with its horizontal field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Camera {
    /// Metres and radians, start frame (x forward at the start, y left).
    pub pose: Isometry2<f64>,
    hfov_deg: f64,
}

impl Camera {
    /// The camera at `map`'s pose.
    pub fn at(map: &GeoSemMap, hfov_deg: f64) -> Camera {
        let pose = map.pose();
        let (x, y) = map.metric((pose.x, pose.y));
        let yaw = pose.heading as f64 * std::f64::consts::TAU / map.headings() as f64;
        Camera {
            pose: Isometry2::new(Vector2::new(x, y), yaw),
            hfov_deg,
        }
    }

    /// The horizontal field of view, radians.
    pub fn hfov(&self) -> f64 {
        self.hfov_deg.to_radians()
    }

    /// Where the camera is.
    pub fn position(&self) -> Point2<f64> {
        Point2::from(self.pose.translation.vector)
    }

    /// The bearing (radians, left of the view's axis) of image column `x`
    /// (0 left, 1 right).
    pub fn bearing_in_view(&self, x: f64) -> f64 {
        let f = 0.5 / (self.hfov_deg.to_radians() * 0.5).tan();
        ((0.5 - x) / f).atan()
    }

    /// The bearing (radians, start frame) of a point at `x` (0..1, left to
    /// right) across the image, from the robot's heading.
    pub fn view_bearing(&self, x: f64) -> f64 {
        self.pose.rotation.angle() + self.bearing_in_view(x)
    }

    /// The point `distance` metres away along the bearing of image column `x`.
    pub fn point_at(&self, x: f64, distance: f64) -> (f64, f64) {
        let (px, py) = (self.pose.translation.x, self.pose.translation.y);
        let a = self.view_bearing(x);
        (px + distance * a.cos(), py + distance * a.sin())
    }
}

