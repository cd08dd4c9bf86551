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
    pub(crate) fn at(map: &GeoSemMap, hfov_deg: f64) -> Camera {
        let pose = map.pose();
        let (x, y) = map.metric((pose.x, pose.y));
        let yaw = pose.heading as f64 * std::f64::consts::TAU / map.headings() as f64;
        Camera {
            pose: Isometry2::new(Vector2::new(x, y), yaw),
            hfov_deg,
        }
    }

    /// The horizontal field of view, radians.
    pub(crate) fn hfov(&self) -> f64 {
        self.hfov_deg.to_radians()
    }

    /// Where the camera is.
    pub(crate) fn position(&self) -> Point2<f64> {
        Point2::from(self.pose.translation.vector)
    }

    /// The bearing (radians, left of the view's axis) of image column `x`
    /// (0 left, 1 right).
    pub(crate) fn bearing_in_view(&self, x: f64) -> f64 {
        let f = 0.5 / (self.hfov_deg.to_radians() * 0.5).tan();
        ((0.5 - x) / f).atan()
    }

    /// The bearing (radians, start frame) of a point at `x` (0..1, left to
    /// right) across the image, from the robot's heading.
    pub(crate) fn view_bearing(&self, x: f64) -> f64 {
        self.pose.rotation.angle() + self.bearing_in_view(x)
    }

    /// The point `distance` metres away along the bearing of image column `x`.
    pub(crate) fn point_at(&self, x: f64, distance: f64) -> (f64, f64) {
        let (px, py) = (self.pose.translation.x, self.pose.translation.y);
        let a = self.view_bearing(x);
        (px + distance * a.cos(), py + distance * a.sin())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::{Action, Outcome};

    const EPS: f64 = 1e-12;

    #[test]
    fn the_image_centre_is_straight_ahead_and_the_edges_half_the_view_off() {
        let map = GeoSemMap::new(8, 0.25);
        let camera = Camera::at(&map, 90.0);
        assert!(camera.bearing_in_view(0.5).abs() < EPS);
        assert!((camera.bearing_in_view(0.0) - 45f64.to_radians()).abs() < EPS);
        assert!((camera.bearing_in_view(1.0) + 45f64.to_radians()).abs() < EPS);
    }

    #[test]
    fn a_turned_robot_sees_along_its_heading() {
        let mut map = GeoSemMap::new(8, 0.25);
        map.apply(Action::RotateLeft, Outcome::Moved);
        map.apply(Action::RotateLeft, Outcome::Moved);
        let camera = Camera::at(&map, 60.0);
        assert!((camera.view_bearing(0.5) - std::f64::consts::FRAC_PI_2).abs() < EPS);
        // Two metres along its heading: left of the start, in the start frame.
        let (x, y) = camera.point_at(0.5, 2.0);
        assert!(x.abs() < 1e-9 && (y - 2.0).abs() < 1e-9, "({x}, {y})");
    }

    #[test]
    fn a_step_forward_moves_the_camera_one_step() {
        let mut map = GeoSemMap::new(8, 0.25);
        map.apply(Action::Forward, Outcome::Moved);
        let camera = Camera::at(&map, 60.0);
        assert!((camera.position().x - 0.25).abs() < EPS);
        assert!(camera.position().y.abs() < EPS);
    }
}
