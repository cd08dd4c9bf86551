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
use geosem_freespace::CameraGeometry;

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

    /// The camera's ground-plane geometry (geosem-freespace's, shared with
    /// the estimators for real cameras).
    pub fn geometry(&self) -> CameraGeometry {
        // The world's camera was checked when the world was read.
        CameraGeometry {
            height: self.camera.height,
            pitch: self.camera.pitch,
            hfov: self.camera.hfov,
        }
    }

    /// Ground distance (metres, along the column's bearing) of the floor
    /// point seen at continuous row `y` and column centre `u` in an image of
    /// `w` x `h` pixels; INFINITY at or above the horizon.
    pub fn ground_distance(&self, u: f32, y: f32, w: u32, h: u32) -> f32 {
        self.geometry().ground_distance(u, y, w, h)
    }

    /// The nearest floor distance the camera sees (at the bottom row's edge,
    /// image centre), for an image of `w` x `h`.
    pub fn blind_distance(&self, w: u32, h: u32) -> f32 {
        self.geometry().blind_distance(w, h)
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
        self.distances_of_rows(&rows, h)
    }

    /// Distance per column from the top floor row of each column (counted
    /// from the bottom up, as [`crate::Renderer::floor_rows`] gives it) of an
    /// image `rows.len()` wide and `h` high: 0 for `h` (no floor at the
    /// bottom), INFINITY for 0 (floor to the top).
    pub fn distances_of_rows(&self, rows: &[u32], h: u32) -> Vec<f32> {
        let w = u32::try_from(rows.len()).unwrap_or(u32::MAX);
        // One row per column by construction: the count cannot mismatch.
        self.geometry()
            .distances_of_rows(rows, w, h)
            .unwrap_or_default()
    }

    /// Per scene area, the [`FloorFreeSpace::percentile`] of the column
    /// distances `cols` of an image `w` pixels wide.
    pub fn per_area(&self, cols: &[f32], w: u32, layout: &SceneLayout) -> FreeSpace {
        geosem_freespace::per_area(cols, w, layout, self.percentile)
    }
}

impl FreeSpaceEstimator for FloorFreeSpace {
    fn estimate(&self, image: &RgbImage, layout: &SceneLayout) -> FreeSpace {
        self.per_area(&self.column_distances(image), image.width(), layout)
    }
    fn columns(&self, image: &RgbImage) -> Vec<f32> {
        self.column_distances(image)
    }
}
