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
//!
//! ```
//! use geosem_freespace::{AppearanceFreeSpace, CameraGeometry};
//! let est = AppearanceFreeSpace::new(CameraGeometry::new(0.8, -20.0, 70.0)?, Default::default());
//! let image = geosem_engine::RgbImage::from_pixel(64, 48, image::Rgb([90, 80, 70]));
//! let cols = est.try_columns(&image)?;
//! assert!(cols.iter().all(|d| d.is_infinite()), "floor up to the top");
//! # Ok::<(), geosem_freespace::FreeSpaceError>(())
//! ```

pub mod appearance;
pub mod geometry;

pub use appearance::{AppearanceConfig, AppearanceFreeSpace};
pub use geometry::CameraGeometry;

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
