//! Free space from the RGB image alone, by ground-plane geometry (the
//! paper's "future work: estimate depth from RGB").
//!
//! In each image column the estimator climbs from the bottom row while the
//! pixels have the floor colour. The first non-floor row is where an
//! obstacle meets the floor; with the camera's height and pitch known and the
//! floor flat, that row's viewing ray meets the floor at a known distance.
//! Per scene area the estimate is a low percentile of its columns (a robust
//! minimum: one odd column does not decide).
//!
//! Limits, by construction:
//! - The floor must be flat and its colour known and uniform (the sim's floor
//!   is; a real floor is textured and needs a segmentation model).
//! - Distances are along the floor to the obstacle's *base*: anything that
//!   overhangs the floor (a table top on legs, a shelf, a lintel) is seen at
//!   its foot, not at its nearest point. In the sim objects are solid boxes,
//!   so foot and face coincide.
//! - A camera cannot see the floor right in front of it: with the default
//!   camera (0.8 m high, tilted 20 degrees down, 70 degree hfov at 4:3) the
//!   floor appears from about 0.73 m on ([`FloorFreeSpace::blind_distance`]). An obstacle
//!   covering the bottom row is closer than that and is reported as 0.
//! - When the floor reaches the horizon (or the top of the image) the
//!   column is unbounded: `f32::INFINITY`.
//! - Resolution falls with distance: one pixel row spans ever more metres
//!   near the horizon (about 2.5% of the distance per row at 6 m by default).

use crate::palette::Rgb;
use crate::world::CameraSpec;
use geosem_engine::{FreeSpace, FreeSpaceEstimator, RgbImage, SceneLayout};

/// Floor-boundary free-space estimator; implements the engine's
/// [`FreeSpaceEstimator`].
#[derive(Debug, Clone, PartialEq)]
pub struct FloorFreeSpace {
    pub camera: CameraSpec,
    /// The floor's colour in the image.
    pub floor: Rgb,
    /// Per-channel tolerance of the floor match.
    pub tolerance: u8,
    /// The percentile (0..1) of column distances reported per area.
    pub percentile: f32,
}

impl FloorFreeSpace {
    pub fn new(camera: CameraSpec, floor: Rgb) -> FloorFreeSpace {
        FloorFreeSpace {
            camera,
            floor,
            tolerance: 0,
            percentile: 0.1,
        }
    }

    fn is_floor(&self, c: Rgb) -> bool {
        let t = self.tolerance as i32;
        (0..3).all(|i| (c[i] as i32 - self.floor[i] as i32).abs() <= t)
    }

    /// Ground distance (metres, along the column's bearing) of the floor
    /// point seen at continuous row `y` and column centre `u` in an image of
    /// `w` x `h` pixels; INFINITY at or above the horizon.
    pub fn ground_distance(&self, u: f32, y: f32, w: u32, h: u32) -> f32 {
        let f = self.camera.focal_px(w.max(1));
        let below = ((y - h as f32 * 0.5) / f).atan() - self.camera.pitch.to_radians();
        if below <= 1e-4 {
            return f32::INFINITY;
        }
        let depth = self.camera.height / below.tan();
        // A boundary within a pixel of the horizon is the floor running out
        // of sight, not an obstacle: no finite reading is meaningful there.
        if depth > MAX_RANGE_M {
            return f32::INFINITY;
        }
        let tan = (u - w as f32 * 0.5) / f;
        depth * (1.0 + tan * tan).sqrt()
    }

    /// The nearest floor distance the camera sees (at the bottom row's edge,
    /// image centre), for an image of `w` x `h`.
    pub fn blind_distance(&self, w: u32, h: u32) -> f32 {
        self.ground_distance(w as f32 * 0.5, h as f32, w, h)
    }

    /// Distance per column: 0 when the bottom row is not floor, INFINITY when
    /// the floor reaches the top.
    pub fn column_distances(&self, image: &RgbImage) -> Vec<f32> {
        let (w, h) = image.dimensions();
        let rows: Vec<u32> = (0..w)
            .map(|u| {
                let mut v = h;
                while v > 0 && self.is_floor(image.get_pixel(u, v - 1).0) {
                    v -= 1;
                }
                v
            })
            .collect();
        self.distances_of_rows(&rows, w, h)
    }

    /// Distance per column from the top floor row of each column (counted
    /// from the bottom up, as [`crate::Renderer::floor_rows`] gives it): 0
    /// for `h` (no floor at the bottom), INFINITY for 0 (floor to the top).
    pub fn distances_of_rows(&self, rows: &[u32], w: u32, h: u32) -> Vec<f32> {
        rows.iter()
            .enumerate()
            .map(|(u, &v)| {
                if v >= h {
                    0.0
                } else if v == 0 {
                    f32::INFINITY
                } else {
                    // The obstacle's foot lies on the edge between rows v-1 and v.
                    self.ground_distance(u as f32 + 0.5, v as f32, w, h)
                }
            })
            .collect()
    }

    /// Per scene area, the [`FloorFreeSpace::percentile`] of the column
    /// distances `cols` of an image `w` pixels wide.
    pub fn per_area(&self, cols: &[f32], w: u32, layout: &SceneLayout) -> FreeSpace {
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
                let k = ((d.len() - 1) as f32 * self.percentile.clamp(0.0, 1.0)).round() as usize;
                d[k.min(d.len() - 1)]
            })
            .collect();
        FreeSpace { per_area }
    }
}

/// Beyond this many metres a floor boundary reads as open floor.
const MAX_RANGE_M: f32 = 30.0;

impl FreeSpaceEstimator for FloorFreeSpace {
    fn estimate(&self, image: &RgbImage, layout: &SceneLayout) -> FreeSpace {
        self.per_area(&self.column_distances(image), image.width(), layout)
    }
    fn columns(&self, image: &RgbImage) -> Vec<f32> {
        self.column_distances(image)
    }
}
