//! The ONNX detector of the node (`detector: onnx`, Cargo feature `onnx`):
//! the node's parameters turned into a [`geosem_onnx::OnnxDetector`], or a
//! [`DetectorChain`](geosem_engine::DetectorChain) of two when `onnx_fallback_model` is set (the fallback
//! runs only on frames where the first model finds nothing).
//!
//! ONNX Runtime is loaded at run time from `$ORT_DYLIB_PATH` or a `.ort/`
//! directory (`scripts/fetch-onnxruntime`); see `onnx/src/runtime.rs`.
//!
//! ```yaml
//! geosem:
//!   ros__parameters:
//!     detector: onnx
//!     onnx_model: /opt/models/yolox_nano.onnx
//!     onnx_score_threshold: 0.3
//! ```

use crate::brain::BrainError;
use crate::params::NodeParams;
use geosem_engine::{Detector, DetectorChain};
use geosem_onnx::{ClassMap, DetectorConfig, OnnxDetector};
use std::path::{Path, PathBuf};

/// What the ONNX detector is built from (the `onnx_*` parameters).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OnnxSettings {
    pub model: PathBuf,
    /// Class names file of `model`; `None`: metadata or a file beside it.
    pub classes: Option<PathBuf>,
    pub class_map: ClassMap,
    pub config: DetectorConfig,
    pub fallback: Option<PathBuf>,
}

fn path(s: &str) -> Option<PathBuf> {
    let s = s.trim();
    (!s.is_empty()).then(|| PathBuf::from(s))
}

impl OnnxSettings {
    /// Read the `onnx_*` parameters; the class map file is loaded here.
    pub(crate) fn from_params(p: &NodeParams) -> Result<OnnxSettings, BrainError> {
        let Some(model) = path(&p.onnx_model) else {
            return Err(BrainError::Setup(
                "detector: onnx needs the onnx_model parameter (a YOLOX or YOLOv8 .onnx file)"
                    .into(),
            ));
        };
        let class_map = match path(&p.onnx_class_map) {
            Some(f) => ClassMap::load(&f)?,
            None => ClassMap::coco(),
        };
        let config = DetectorConfig {
            score_threshold: p.onnx_score_threshold as f32,
            threads: p.onnx_threads as usize,
            ..DetectorConfig::default()
        };
        config.validate()?;
        Ok(OnnxSettings {
            model,
            classes: path(&p.onnx_classes),
            class_map,
            config,
            fallback: path(&p.onnx_fallback_model),
        })
    }
}

fn load(
    model: &Path,
    classes: Option<&Path>,
    s: &OnnxSettings,
) -> Result<OnnxDetector, BrainError> {
    let det = OnnxDetector::load_with_classes(model, classes, &s.class_map, s.config.clone())?;
    let info = det.info();
    log::info!(
        "ONNX detector {} ({}, {}x{} input, {} classes from {}), class map {}, score >= {}",
        model.display(),
        info.layout.name(),
        info.input_width,
        info.input_height,
        info.classes,
        info.class_names.source,
        s.class_map.source(),
        s.config.score_threshold
    );
    Ok(det)
}

/// Load the detector the settings describe.
pub(crate) fn detector(s: &OnnxSettings) -> Result<Box<dyn Detector>, BrainError> {
    let primary = load(&s.model, s.classes.as_deref(), s)?;
    Ok(match &s.fallback {
        None => Box::new(primary),
        Some(f) => Box::new(DetectorChain::new(
            Box::new(primary),
            Some(Box::new(load(f, None, s)?)),
        )),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_from_parameters() {
        let p = NodeParams {
            onnx_model: " /m/yolox.onnx ".into(),
            onnx_score_threshold: 0.5,
            onnx_fallback_model: "/m/big.onnx".into(),
            ..NodeParams::default()
        };
        let s = OnnxSettings::from_params(&p).unwrap();
        assert_eq!(s.model, PathBuf::from("/m/yolox.onnx"));
        assert_eq!(s.classes, None);
        assert_eq!(s.fallback, Some(PathBuf::from("/m/big.onnx")));
        assert_eq!(s.config.score_threshold, 0.5);
        assert_eq!(s.class_map, ClassMap::coco());
        let e = OnnxSettings::from_params(&NodeParams::default()).unwrap_err();
        assert!(e.to_string().contains("onnx_model"), "{e}");
        let bad = NodeParams {
            onnx_model: "m.onnx".into(),
            onnx_score_threshold: 1.5,
            ..NodeParams::default()
        };
        assert!(OnnxSettings::from_params(&bad).is_err());
        let missing = NodeParams {
            onnx_model: "/nonexistent/model.onnx".into(),
            ..NodeParams::default()
        };
        let s = OnnxSettings::from_params(&missing).unwrap();
        let e = detector(&s).err().unwrap();
        assert!(matches!(e, BrainError::Onnx(_)), "{e}");
    }
}
