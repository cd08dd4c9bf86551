//! The ground-plane geometry of a camera: which floor distance a pixel row
//! shows. The camera is `height` metres above a flat floor, pitched by
//! `pitch` degrees (negative: looking down), with a horizontal field of
//! view of `hfov` degrees and square pixels; the image may have any size
//! (the focal length follows from its width).
//!
//! A boundary within a pixel of the horizon, or more than 30 m away, is the
//! floor running out of sight, not an obstacle: it reads as open floor
//! (`f32::INFINITY`). A camera cannot see the floor right in front of it:
//! [`CameraGeometry::blind_distance`].

use crate::FreeSpaceError;
use geosem_engine::{FreeSpace, SceneLayout};

/// Beyond this many metres a floor boundary reads as open floor.
pub(crate) const MAX_RANGE_M: f32 = 30.0;

/// Camera height, pitch and field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraGeometry {
    /// Metres above the floor.
    pub height: f32,
    /// Degrees, negative looking down.
    pub pitch: f32,
    /// Horizontal field of view, degrees.
    pub hfov: f32,
}

impl CameraGeometry {
    /// A checked geometry: height > 0, pitch in (-90, 90), hfov in (0, 180).
    pub fn new(height: f32, pitch: f32, hfov: f32) -> Result<CameraGeometry, FreeSpaceError> {
        let bad = |what, value, why| Err(FreeSpaceError::BadCamera { what, value, why });
        if !(height.is_finite() && height > 0.0) {
            return bad("height", height, "not a positive number of metres");
        }
        if !(pitch.is_finite() && pitch.abs() < 90.0) {
            return bad("pitch", pitch, "not within (-90, 90) degrees");
        }
        if !(hfov.is_finite() && hfov > 0.0 && hfov < 180.0) {
            return bad("hfov", hfov, "not within (0, 180) degrees");
        }
        Ok(CameraGeometry {
            height,
            pitch,
            hfov,
        })
    }

    /// Focal length in pixels for an image `width` wide.
    pub fn focal_px(&self, width: u32) -> f32 {
        (width as f32 * 0.5) / (self.hfov.to_radians() * 0.5).tan()
    }

    /// Ground distance (metres, along the column's bearing) of the floor
    /// point seen at continuous row `y` and column centre `u` in an image of
    /// `w` x `h` pixels; INFINITY at or above the horizon.
    pub fn ground_distance(&self, u: f32, y: f32, w: u32, h: u32) -> f32 {
        let f = self.focal_px(w.max(1));
        let below = ((y - h as f32 * 0.5) / f).atan() - self.pitch.to_radians();
        if below <= 1e-4 {
            return f32::INFINITY;
        }
        let depth = self.height / below.tan();
        if depth > MAX_RANGE_M {
            return f32::INFINITY;
        }
        let tan = (u - w as f32 * 0.5) / f;
        depth * (1.0 + tan * tan).sqrt()
    }

    /// The nearest floor distance the camera sees (the bottom edge, image
    /// centre), for an image of `w` x `h`.
    pub fn blind_distance(&self, w: u32, h: u32) -> f32 {
        self.ground_distance(w as f32 * 0.5, h as f32, w, h)
    }

    /// Free floor per column from the top floor row of each column (counted
    /// from the bottom up): 0 for `h` (no floor in the bottom row), INFINITY
    /// for 0 (floor to the top), else the distance of the edge between rows
    /// `v - 1` and `v`, where an obstacle's foot meets the floor.
    pub fn distances_of_rows(
        &self,
        rows: &[u32],
        w: u32,
        h: u32,
    ) -> Result<Vec<f32>, FreeSpaceError> {
        if rows.len() != w as usize {
            return Err(FreeSpaceError::RowCountMismatch {
                rows: rows.len(),
                width: w,
            });
        }
        Ok(rows
            .iter()
            .enumerate()
            .map(|(u, &v)| {
                if v >= h {
                    0.0
                } else if v == 0 {
                    f32::INFINITY
                } else {
                    self.ground_distance(u as f32 + 0.5, v as f32, w, h)
                }
            })
            .collect())
    }

    /// The floor row (continuous, from the top) at which a floor point
    /// `distance` metres straight ahead is seen; None beyond the horizon.
    pub fn row_of_distance(&self, distance: f32, h: u32, w: u32) -> Option<f32> {
        if !(distance.is_finite() && distance > 0.0) {
            return None;
        }
        let f = self.focal_px(w.max(1));
        let below = (self.height / distance).atan();
        let a = below + self.pitch.to_radians();
        (a > -1.5 && a < 1.5).then(|| h as f32 * 0.5 + f * a.tan())
    }
}

/// Per scene area, the `percentile` (0..1) of the column distances `cols`
/// of an image `w` pixels wide: a robust minimum (one odd column does not
/// decide); INFINITY for an area without columns.
pub fn per_area(cols: &[f32], w: u32, layout: &SceneLayout, percentile: f32) -> FreeSpace {
    let per_area = (0..layout.areas.len())
        .map(|a| {
            let (x0, x1) = layout.x_span(a);
            let u0 = ((x0.clamp(0.0, 1.0) * w as f32).floor() as usize).min(cols.len());
            let u1 = ((x1.clamp(0.0, 1.0) * w as f32).ceil() as usize).clamp(u0, cols.len());
            let mut d: Vec<f32> = cols[u0..u1].to_vec();
            if d.is_empty() {
                return f32::INFINITY;
            }
            d.sort_by(f32::total_cmp);
            let k = ((d.len() - 1) as f32 * percentile.clamp(0.0, 1.0)).round() as usize;
            d[k.min(d.len() - 1)]
        })
        .collect();
    FreeSpace { per_area }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_and_its_distance_invert_each_other() {
        let g = CameraGeometry::new(0.8, -20.0, 70.0).unwrap();
        for d in [1.0f32, 2.0, 4.0, 8.0] {
            let y = g.row_of_distance(d, 240, 320).unwrap();
            let back = g.ground_distance(160.0, y, 320, 240);
            assert!((back - d).abs() < 1e-3 * d, "{d} -> row {y} -> {back}");
        }
        let blind = g.blind_distance(320, 240);
        assert!(blind > 0.65 && blind < 0.8, "{blind}");
    }

    #[test]
    fn a_bad_camera_is_a_typed_error() {
        for (h, p, f) in [
            (0.0, -20.0, 70.0),
            (0.8, 95.0, 70.0),
            (0.8, -20.0, 0.0),
            (f32::NAN, 0.0, 70.0),
        ] {
            assert!(matches!(
                CameraGeometry::new(h, p, f),
                Err(FreeSpaceError::BadCamera { .. })
            ));
        }
    }

    #[test]
    fn rows_of_the_wrong_count_are_a_typed_error() {
        let g = CameraGeometry::new(0.8, -20.0, 70.0).unwrap();
        assert_eq!(
            g.distances_of_rows(&[10, 10], 3, 10),
            Err(FreeSpaceError::RowCountMismatch { rows: 2, width: 3 })
        );
        let d = g.distances_of_rows(&[10, 0, 5], 3, 10).unwrap();
        assert_eq!(d[0], 0.0);
        assert!(d[1].is_infinite());
    }
}
