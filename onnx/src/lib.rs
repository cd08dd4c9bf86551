//! geosem-onnx: object detectors and a segmentation free-space estimator
//! on ONNX Runtime for geosem's perception.
//!
//! [`OnnxDetector`] runs YOLOX (raw grid output, like the YOLOX-nano COCO
//! export) and Ultralytics YOLOv8/YOLO11 detection exports through the `ort`
//! crate, and implements the engine's [`Detector`](geosem_engine::Detector)
//! trait, so it drops into a [`DetectorChain`](geosem_engine::DetectorChain)
//! as primary or fallback.
//!
//! [`OnnxFreeSpace`] reads the floor from a semantic-segmentation model
//! (ADE20K-style logits or label maps; which labels are floor is
//! configuration) and implements the engine's
//! [`FreeSpaceEstimator`](geosem_engine::FreeSpaceEstimator), with
//! geosem-freespace's camera geometry.
//!
//! ONNX Runtime is loaded at run time from `$ORT_DYLIB_PATH` or
//! `<repo>/.ort/libonnxruntime.so.1.31.1` (`runtime.rs`); `scripts/fetch-onnxruntime`
//! puts it there. Nothing in the simulator path touches this crate.
//!
//! ```no_run
//! use geosem_onnx::{ClassMap, DetectorConfig, OnnxDetector};
//! use geosem_engine::Detector;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut det = OnnxDetector::load("yolox_nano.onnx", &ClassMap::coco(), DetectorConfig::default())?;
//! let frame = geosem_onnx::load_image("coffee.png".as_ref())?;
//! for d in det.detect(&frame)? {
//!     println!("{} {:.2} {:?}", d.class, d.confidence, d.bbox);
//! }
//! # Ok(()) }
//! ```

mod annotate;
mod classes;
mod config;
mod decode;
mod detector;
mod error;
mod preprocess;
mod runtime;
mod segment;

pub use annotate::annotate;
pub use classes::{ClassMap, ClassNames, Mapping, COCO_CLASS_MAP};
pub use config::{DetectorConfig, LayoutKind};
pub use detector::{LabeledDetection, ModelInfo, OnnxDetector};
pub use error::OnnxError;
pub use geosem_engine::{BBox, Detection, RgbImage};
/// Re-exported so users decode and draw images with the same version.
pub use image;
pub use preprocess::{InputSpec, Letterbox};
pub use segment::{
    LabelMap, OnnxFreeSpace, SegmentationConfig, SegmentationInfo, SegmentationModel,
    SegmentationOutput, ADE20K_FLOOR_LABELS,
};

use std::path::Path;

/// Reads and decodes an image file (PNG, JPEG) into RGB.
pub fn load_image(path: &Path) -> Result<RgbImage, OnnxError> {
    let bytes = std::fs::read(path).map_err(|error| OnnxError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    decode_image(&bytes, path)
}

/// Decodes image bytes into RGB; `path` names them in errors.
pub fn decode_image(bytes: &[u8], path: &Path) -> Result<RgbImage, OnnxError> {
    let img = image::load_from_memory(bytes).map_err(|source| OnnxError::Image {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(img.into_rgb8())
}
