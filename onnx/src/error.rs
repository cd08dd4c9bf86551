//! The crate's error type: every variant says what went wrong and where
//! (which file, which line, which shape).

use std::path::PathBuf;

/// Why an ONNX detector or segmentation model could not be built or could
/// not process a frame.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OnnxError {
    /// libonnxruntime was found nowhere.
    #[error(
        "ONNX Runtime {version} ({lib}) not found; looked at: {tried}. Get it with \
         `scripts/fetch-onnxruntime` in the geosem repository (it runs `pip download --no-deps \
         --only-binary=:all: --platform manylinux_2_28_x86_64 --python-version 3.11 \
         onnxruntime=={version} -d <tmp>` and extracts onnxruntime/capi/{lib} into <repo>/.ort/), \
         or set ORT_DYLIB_PATH to a libonnxruntime.so of version 1.31 or newer",
        version = crate::runtime::ORT_VERSION,
        lib = crate::runtime::ORT_LIB_NAME
    )]
    RuntimeMissing {
        /// The places looked at, in order, joined for display.
        tried: String,
    },
    /// libonnxruntime was found but could not be loaded or initialised.
    #[error("cannot load ONNX Runtime from {path}: {source} (scripts/fetch-onnxruntime installs a working {lib})", lib = crate::runtime::ORT_LIB_NAME)]
    RuntimeLoad {
        path: PathBuf,
        #[source]
        source: std::sync::Arc<dyn std::error::Error + Send + Sync>,
    },
    /// The model file does not exist.
    #[error("model file {path} not found")]
    ModelMissing { path: PathBuf },
    /// ONNX Runtime refused the model file (truncated, not ONNX, unsupported operators).
    #[error("ONNX Runtime cannot load model {path}: {source}")]
    ModelLoad {
        path: PathBuf,
        #[source]
        source: ort::Error,
    },
    /// The model loads but its inputs or outputs match no detector layout this crate decodes.
    #[error("model {path} is not a detector geosem-onnx can read: {reason} (found inputs {inputs}, outputs {outputs})")]
    UnsupportedModel {
        path: PathBuf,
        reason: String,
        /// The model's inputs as `name: type [dims]`, -1 for dynamic dimensions.
        inputs: String,
        /// The model's outputs, same format.
        outputs: String,
    },
    /// A class names file (one label per line) is malformed.
    #[error("{path}:{line}: {message}")]
    ClassNames {
        path: PathBuf,
        line: usize,
        message: String,
    },
    /// No class names were found for a model.
    #[error("no class names for model {model}: {message}")]
    NoClassNames { model: PathBuf, message: String },
    /// The class names do not match the model's number of classes.
    #[error("model {model} has {model_classes} classes, but {names_from} lists {names}")]
    ClassCountMismatch {
        model: PathBuf,
        model_classes: usize,
        names: usize,
        /// Where the names came from (a file path or "the model metadata").
        names_from: String,
    },
    /// A class map (YAML) is malformed. `line` and `column` are 1-based; 0 when unknown.
    #[error("{path}:{line}:{column}: {message}")]
    ClassMap {
        path: PathBuf,
        line: u64,
        column: u64,
        message: String,
    },
    /// A file could not be read.
    #[error("cannot read {path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// An image file could not be decoded.
    #[error("cannot decode image {path}: {source}")]
    Image {
        path: PathBuf,
        #[source]
        source: image::ImageError,
    },
    /// The frame cannot be processed (for example an empty image).
    #[error("image is {width}x{height}: {message}")]
    BadFrame {
        width: u32,
        height: u32,
        message: String,
    },
    /// ONNX Runtime failed while running the model.
    #[error("inference with model {model} failed: {message}")]
    Inference { model: PathBuf, message: String },
    /// A configuration value is out of range.
    #[error("invalid detector configuration: {0}")]
    Config(String),
    /// The model loads but its input or output is not one the segmentation
    /// free-space estimator reads.
    #[error("model {path} is not a segmentation model geosem-onnx can read: {reason} (found inputs {inputs}, outputs {outputs})")]
    UnsupportedSegmenter {
        path: PathBuf,
        reason: String,
        inputs: String,
        outputs: String,
    },
    /// A run gave a label map (or logits) this crate cannot read.
    #[error("model {model} gave an output of shape {shape}: {reason}")]
    LabelMap {
        model: PathBuf,
        shape: String,
        reason: String,
    },
    /// A segmentation setting is out of range or does not fit the model.
    #[error("invalid segmentation configuration: {0}")]
    SegmentationConfig(String),
    /// The floor rows could not become distances (the camera geometry).
    #[error("free space: {0}")]
    FreeSpace(#[from] geosem_freespace::FreeSpaceError),
}
