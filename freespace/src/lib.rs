//! geosem-freespace: free space from a real RGB camera, for any robot (the
//! simulator and the ROS node both use it; neither owns it).
//!
//! Every estimator finds, per image column, the top row of the floor seen
//! from the bottom of the image up (the floor boundary), and turns it into
//! metres along the column's bearing with the ground-plane geometry of the
//! camera ([`CameraGeometry`]: height, pitch, horizontal field of view, from
//! parameters). That is the per-column free floor the engine's floor grid
//! takes ([`geosem_engine::FreeSpaceEstimator::columns`]), and per scene
//! area a low percentile of it ([`geosem_engine::FreeSpace`]).
//!
//! - [`AppearanceFreeSpace`]: model-free; the floor is what looks like a
//!   reference region at the bottom of the image (colour and texture
//!   statistics), remembered across frames.
//! - geosem-onnx's `OnnxFreeSpace`: a semantic-segmentation model's label
//!   map, through the same [`floor_top`] and [`CameraGeometry`].
//!
//! ```
//! use geosem_freespace::{AppearanceFreeSpace, CameraGeometry};
//! let est = AppearanceFreeSpace::new(CameraGeometry::new(0.8, -20.0, 70.0)?, Default::default());
//! // A brown floor up to row 30, a beige wall above.
//! let image = geosem_engine::RgbImage::from_fn(64, 48, |_, v| {
//!     image::Rgb(if v >= 30 { [112, 96, 84] } else { [204, 188, 160] })
//! });
//! let cols = est.try_columns(&image)?;
//! assert!(cols.iter().all(|d| (1.5..1.9).contains(d)), "a wall 1.5 m ahead: {cols:?}");
//! # Ok::<(), geosem_freespace::FreeSpaceError>(())
//! ```

mod appearance;
mod geometry;

pub use appearance::{AppearanceConfig, AppearanceFreeSpace};
pub use geometry::{per_area, CameraGeometry};

/// The floor boundary of one column of `h` rows: the top floor row seen
/// from the bottom up, where `min_run` (at least 1) non-floor rows in a row
/// begin (shorter runs are grout lines, noise or a thin cable); `h` when
/// the bottom rows are not floor, 0 when the floor reaches the top. Every
/// estimator decides the boundary this way, whatever `is_floor(v)` reads.
pub fn floor_top(h: u32, min_run: u32, mut is_floor: impl FnMut(u32) -> bool) -> u32 {
    let run = min_run.max(1);
    let mut top = h;
    let mut misses = 0;
    let mut v = h;
    while v > 0 {
        v -= 1;
        if is_floor(v) {
            misses = 0;
            top = v;
        } else {
            misses += 1;
            if misses >= run {
                break;
            }
        }
    }
    top
}

/// A key of an image's size and bytes (FNV-1a): estimators keep the last
/// frame's columns under it, since the engine asks for the per-area free
/// space and the columns of the same frame one after the other.
pub fn frame_key(image: &geosem_engine::RgbImage) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let (w, ht) = image.dimensions();
    for b in w
        .to_le_bytes()
        .iter()
        .chain(&ht.to_le_bytes())
        .chain(image.as_raw().iter())
    {
        h = (h ^ *b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Why free space could not be read from an image or set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FreeSpaceError {
    #[error("the image is empty ({width}x{height})")]
    EmptyImage { width: u32, height: u32 },
    #[error(
        "the image is {width}x{height}; the estimator needs at least {min_width}x{min_height}"
    )]
    ImageTooSmall {
        width: u32,
        height: u32,
        min_width: u32,
        min_height: u32,
    },
    #[error("{rows} floor rows for an image {width} pixels wide")]
    RowCountMismatch { rows: usize, width: u32 },
    #[error("camera {what} is {value}, which is {why}")]
    BadCamera {
        what: &'static str,
        value: f32,
        why: &'static str,
    },
    #[error("appearance setting {what} is {value}, which is {why}")]
    BadConfig {
        what: &'static str,
        value: f32,
        why: &'static str,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_boundary_skips_runs_shorter_than_min_run() {
        // Rows 0..10, bottom up: floor 9..6, a one-row gap at 5, floor 4..3, wall 2..0.
        let floor = |v: u32| (3..=9).contains(&v) && v != 5;
        assert_eq!(floor_top(10, 2, floor), 3);
        assert_eq!(floor_top(10, 1, floor), 6);
        assert_eq!(floor_top(10, 2, |_| false), 10, "no floor at the bottom");
        assert_eq!(floor_top(10, 2, |_| true), 0, "floor to the top");
        assert_eq!(floor_top(0, 2, |_| true), 0, "no rows");
    }
}
