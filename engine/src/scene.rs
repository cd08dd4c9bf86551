//! Scene areas: the ego view cut into segments (Left / Middle / Right by
//! default, or a grid of polygons as the paper describes). A detection
//! belongs to the area that holds the bottom-centre of its box (where the
//! object meets the floor or its support), which is where the robot would
//! drive to reach it.

use crate::types::{Action, BBox};
use serde::{Deserialize, Serialize};

/// One segment of the image, a convex or concave polygon in normalised image
/// coordinates (0..1 across, 0..1 down), with the move that heads towards it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneArea {
    pub name: String,
    pub polygon: Vec<(f32, f32)>,
    /// The action that brings this area to the centre of the view
    /// (`forward` for the middle).
    pub toward: Action,
}

/// The set of areas; detections are assigned to the first area that contains
/// their anchor point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneLayout {
    pub areas: Vec<SceneArea>,
}

impl Default for SceneLayout {
    fn default() -> Self {
        let [left, middle, right] = crate::names::AREAS;
        SceneLayout::columns(&[
            (left, Action::RotateLeft),
            (middle, Action::Forward),
            (right, Action::RotateRight),
        ])
    }
}

impl SceneLayout {
    /// Equal-width vertical strips, left to right.
    pub fn columns(names: &[(&str, Action)]) -> Self {
        let n = names.len().max(1) as f32;
        let areas = names
            .iter()
            .enumerate()
            .map(|(i, (name, toward))| {
                let x0 = i as f32 / n;
                let x1 = (i + 1) as f32 / n;
                SceneArea {
                    name: name.to_string(),
                    polygon: vec![(x0, 0.0), (x1, 0.0), (x1, 1.0), (x0, 1.0)],
                    toward: *toward,
                }
            })
            .collect();
        SceneLayout { areas }
    }

    /// The area index for a detection box in an image of `size` pixels.
    pub fn area_of(&self, bbox: &BBox, size: (u32, u32)) -> Option<usize> {
        let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
        let (cx, _) = bbox.center();
        let p = (
            (cx / w).clamp(0.0, 0.9999),
            (bbox.y1 / h).clamp(0.0, 0.9999),
        );
        self.areas
            .iter()
            .position(|a| point_in_polygon(p, &a.polygon))
    }

    /// The horizontal span (normalised) of an area: where its free space is read.
    pub fn x_span(&self, area: usize) -> (f32, f32) {
        let poly = &self.areas[area].polygon;
        let x0 = poly.iter().map(|p| p.0).fold(f32::INFINITY, f32::min);
        let x1 = poly.iter().map(|p| p.0).fold(f32::NEG_INFINITY, f32::max);
        (x0, x1)
    }
}

/// Even-odd rule; points on the left/top edge count as inside.
fn point_in_polygon(p: (f32, f32), poly: &[(f32, f32)]) -> bool {
    let mut inside = false;
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let mut j = n - 1;
    for i in 0..n {
        let (xi, yi) = poly[i];
        let (xj, yj) = poly[j];
        if (yi > p.1) != (yj > p.1) && p.0 < (xj - xi) * (p.1 - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_layout_assigns_boxes_by_bottom_centre() {
        let l = SceneLayout::default();
        let size = (300, 200);
        assert_eq!(l.area_of(&BBox::new(0.0, 0.0, 50.0, 50.0), size), Some(0));
        assert_eq!(
            l.area_of(&BBox::new(120.0, 0.0, 180.0, 199.0), size),
            Some(1)
        );
        assert_eq!(
            l.area_of(&BBox::new(250.0, 10.0, 300.0, 200.0), size),
            Some(2)
        );
    }
}
