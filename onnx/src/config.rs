//! Detector configuration: thresholds, NMS, threads and layout overrides,
//! with serde defaults so a YAML/JSON config may give only what it changes.

use crate::OnnxError;
use serde::{Deserialize, Serialize};

/// The output layouts this crate decodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum LayoutKind {
    /// YOLOX exported without in-graph decoding: `[1, N, 5 + C]`, raw grid
    /// offsets and log sizes over strides 8/16/32, objectness, class scores;
    /// input BGR 0..255, padded bottom/right with 114.
    Yolox,
    /// YOLOX exported with `decode_in_inference`: `[1, N, 5 + C]` with
    /// cx, cy, w, h already in input pixels.
    YoloxDecoded,
    /// Ultralytics YOLOv8 / YOLO11 detection: `[1, 4 + C, N]`, cx, cy, w, h in
    /// input pixels, class scores (no objectness); input RGB 0..1, letterbox
    /// centred with 114 grey.
    Ultralytics,
}

impl LayoutKind {
    pub fn name(&self) -> &'static str {
        match self {
            LayoutKind::Yolox => "yolox",
            LayoutKind::YoloxDecoded => "yolox_decoded",
            LayoutKind::Ultralytics => "ultralytics",
        }
    }
}

/// How an [`OnnxDetector`](crate::OnnxDetector) runs and filters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorConfig {
    /// Keep boxes whose score (objectness * class score for YOLOX, class
    /// score for Ultralytics) is at least this. Default 0.3.
    pub score_threshold: f32,
    /// NMS suppresses a box whose IoU with a better box (of the same class,
    /// unless `class_agnostic_nms`) is above this. Default 0.45.
    pub iou_threshold: f32,
    /// NMS across classes instead of per class. Default false.
    pub class_agnostic_nms: bool,
    /// At most this many detections per frame, best first. Default 100.
    pub max_detections: usize,
    /// ONNX Runtime intra-op threads; 0 lets ONNX Runtime choose. Default 1.
    pub threads: usize,
    /// Force a layout instead of recognising it from shapes and metadata.
    pub layout: Option<LayoutKind>,
    /// Input `[width, height]` for models whose input size is dynamic
    /// (default: the metadata's `imgsz`, else 640x640). Ignored when the
    /// model's input size is fixed.
    pub input_size: Option<[u32; 2]>,
    /// Letterbox grey level, 0..255. Default 114 (what YOLOX and Ultralytics train with).
    pub pad_value: u8,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        DetectorConfig {
            score_threshold: 0.3,
            iou_threshold: 0.45,
            class_agnostic_nms: false,
            max_detections: 100,
            threads: 1,
            layout: None,
            input_size: None,
            pad_value: 114,
        }
    }
}

impl DetectorConfig {
    /// Checks value ranges.
    pub fn validate(&self) -> Result<(), OnnxError> {
        if !(0.0..=1.0).contains(&self.score_threshold) {
            return Err(OnnxError::Config(format!(
                "score_threshold must be in 0..=1, got {}",
                self.score_threshold
            )));
        }
        if !(0.0..=1.0).contains(&self.iou_threshold) {
            return Err(OnnxError::Config(format!(
                "iou_threshold must be in 0..=1, got {}",
                self.iou_threshold
            )));
        }
        if self.max_detections == 0 {
            return Err(OnnxError::Config(
                "max_detections must be at least 1".into(),
            ));
        }
        if let Some([w, h]) = self.input_size {
            if w < 32 || h < 32 || w > 8192 || h > 8192 || w % 32 != 0 || h % 32 != 0 {
                return Err(OnnxError::Config(format!(
                    "input_size must be multiples of 32 between 32 and 8192, got {w}x{h}"
                )));
            }
        }
        Ok(())
    }
}
