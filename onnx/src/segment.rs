//! [`OnnxFreeSpace`]: free space from a semantic-segmentation model on ONNX
//! Runtime (ADE20K-style label maps), behind the engine's
//! [`FreeSpaceEstimator`] trait.
//!
//! A frame is stretched into the model's input and normalised
//! ([`SegmentationConfig`]: input size, scale, mean and std, channel
//! order). The model gives either logits `[1, classes, h, w]` (float; the
//! label of a pixel is the class of its highest score) or a label map
//! `[1, h, w]` (integer label ids). The label map may be smaller than the
//! input (SegFormer's is a quarter): image column `u` reads label column
//! `u * w / width`. Which labels are floor is configuration
//! ([`SegmentationConfig::floor_labels`], 0-based class indices); per column
//! the floor boundary is geosem-freespace's [`floor_top`] on the label map,
//! scaled to image rows, and the distance is geosem-freespace's
//! [`CameraGeometry`] for that row, as for the appearance estimator.
//!
//! A model whose output is neither layout is refused at load; a frame that
//! cannot be read (an empty image, a run that fails, an empty label map)
//! is an error from [`OnnxFreeSpace::try_columns`] and "nothing known"
//! through the trait, never a panic.

use crate::detector::describe;
use crate::preprocess::{stretch_into, StretchSpec};
use crate::{runtime, OnnxError, RgbImage};
use geosem_engine::{FreeSpace, FreeSpaceEstimator, SceneLayout};
use geosem_freespace::{floor_top, frame_key, per_area, CameraGeometry};
use ort::session::Session;
use ort::value::{TensorElementType, TensorRef, ValueType};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// ADE20K's floor and rug (objectInfo150's 1-based "floor" 4 and "rug" 29),
/// 0-based as SegFormer and mmsegmentation exports number their classes.
pub const ADE20K_FLOOR_LABELS: [u32; 2] = [3, 28];

/// How a segmentation model is fed and read; serde defaults, so a config
/// file gives only what it changes. The defaults suit ADE20K SegFormer
/// exports (ImageNet normalisation of RGB 0..1, floor and rug are floor).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegmentationConfig {
    /// The labels that are floor: 0-based class indices, the channel of a
    /// `[1, classes, h, w]` output, the value of a `[1, h, w]` label map.
    /// Default [`ADE20K_FLOOR_LABELS`].
    pub floor_labels: Vec<u32>,
    /// Input `[width, height]` for a model whose input size is dynamic;
    /// ignored when it is fixed. Default 512x512.
    pub input_size: Option<[u32; 2]>,
    /// Multiplies 0..255 pixel values. Default 1/255.
    pub scale: f32,
    /// Taken off each scaled channel (R, G, B). Default ImageNet's.
    pub mean: [f32; 3],
    /// Divides each channel after `mean` (R, G, B). Default ImageNet's.
    pub std: [f32; 3],
    /// The model takes BGR (mmsegmentation's Caffe-style exports). Default false.
    pub bgr: bool,
    /// Non-floor label rows in a row that end the floor in a column. Default 2.
    pub min_run: u32,
    /// The percentile of column distances reported per scene area. Default 0.1.
    pub percentile: f32,
    /// ONNX Runtime intra-op threads; 0 lets ONNX Runtime choose. Default 1.
    pub threads: usize,
}

impl Default for SegmentationConfig {
    fn default() -> Self {
        SegmentationConfig {
            floor_labels: ADE20K_FLOOR_LABELS.to_vec(),
            input_size: None,
            scale: 1.0 / 255.0,
            mean: [0.485, 0.456, 0.406],
            std: [0.229, 0.224, 0.225],
            bgr: false,
            min_run: 2,
            percentile: 0.1,
            threads: 1,
        }
    }
}

impl SegmentationConfig {
    /// Checks value ranges (the labels against the model at load).
    pub fn validate(&self) -> Result<(), OnnxError> {
        let bad = |m: String| Err(OnnxError::SegmentationConfig(m));
        if self.floor_labels.is_empty() {
            return bad("floor_labels is empty: no label would be floor".into());
        }
        if let Some([w, h]) = self.input_size {
            if !(1..=8192).contains(&w) || !(1..=8192).contains(&h) {
                return bad(format!("input_size must be 1..=8192 each, got {w}x{h}"));
            }
        }
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return bad(format!("scale must be positive, got {}", self.scale));
        }
        if self.mean.iter().any(|m| !m.is_finite()) {
            return bad(format!("mean must be finite, got {:?}", self.mean));
        }
        if self.std.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return bad(format!("std must be positive, got {:?}", self.std));
        }
        if self.min_run == 0 {
            return bad("min_run must be at least 1".into());
        }
        if !(0.0..=1.0).contains(&self.percentile) {
            return bad(format!(
                "percentile must be in 0..=1, got {}",
                self.percentile
            ));
        }
        Ok(())
    }
}

/// What the model's output is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SegmentationOutput {
    /// Float `[1, classes, h, w]`: the label is the best-scoring class.
    Logits { classes: usize },
    /// Integer `[1, h, w]` (or `[1, 1, h, w]`) label ids.
    Labels,
}

/// What loading found out about a segmentation model.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentationInfo {
    pub path: PathBuf,
    pub input_name: String,
    pub output_name: String,
    pub input_width: u32,
    pub input_height: u32,
    pub output: SegmentationOutput,
    /// The element type of a label map output.
    label_type: Option<TensorElementType>,
}

/// The model with its session. One [`SegmentationModel`] may serve several
/// estimators (one per camera geometry) through an [`Arc`]; runs take turns.
pub struct SegmentationModel {
    info: SegmentationInfo,
    config: SegmentationConfig,
    spec: StretchSpec,
    /// The session and its input buffer.
    run: Mutex<(Session, Vec<f32>)>,
}

impl std::fmt::Debug for SegmentationModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SegmentationModel")
            .field("info", &self.info)
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

/// A label map: `width` x `height` labels, row-major; `None` for a label
/// id the model's output cannot hold as a class index (negative).
#[derive(Debug, Clone, PartialEq)]
pub struct LabelMap {
    pub width: u32,
    pub height: u32,
    pub labels: Vec<Option<u32>>,
}

fn is_label_type(t: TensorElementType) -> bool {
    matches!(
        t,
        TensorElementType::Int64
            | TensorElementType::Int32
            | TensorElementType::Uint8
            | TensorElementType::Int8
            | TensorElementType::Uint16
            | TensorElementType::Int16
    )
}

impl SegmentationModel {
    /// Loads `model` and checks it is a segmentation model this module
    /// reads, and that every floor label is one of its classes.
    pub fn load(
        model: impl AsRef<Path>,
        config: SegmentationConfig,
    ) -> Result<SegmentationModel, OnnxError> {
        let path = model.as_ref().to_path_buf();
        config.validate()?;
        if !path.is_file() {
            return Err(OnnxError::ModelMissing { path });
        }
        let session = runtime::open_session(&path, config.threads)?;
        let unsupported = |reason: String| OnnxError::UnsupportedSegmenter {
            path: path.clone(),
            reason,
            inputs: describe(session.inputs()),
            outputs: describe(session.outputs()),
        };

        if session.inputs().len() != 1 {
            let n = session.inputs().len();
            return Err(unsupported(format!("expected one image input, found {n}")));
        }
        let input = &session.inputs()[0];
        let in_dims = match input.dtype() {
            ValueType::Tensor {
                ty: TensorElementType::Float32,
                shape,
                ..
            } if shape.len() == 4
                && (shape[0] == 1 || shape[0] == -1)
                && (shape[1] == 3 || shape[1] == -1) =>
            {
                shape.to_vec()
            }
            _ => {
                return Err(unsupported(
                    "the input is not a float32 [1, 3, H, W] image tensor".into(),
                ))
            }
        };
        let [fw, fh] = config.input_size.unwrap_or([512, 512]);
        let dim = |d: i64, f: u32| if d > 0 { d as u32 } else { f };
        let (in_w, in_h) = (dim(in_dims[3], fw), dim(in_dims[2], fh));
        if !(1..=8192).contains(&in_w) || !(1..=8192).contains(&in_h) {
            return Err(unsupported(format!(
                "input size {in_w}x{in_h} is out of range"
            )));
        }

        let Some(out) = session.outputs().first() else {
            return Err(unsupported("the model has no output".into()));
        };
        let (ty, shape) = match out.dtype() {
            ValueType::Tensor { ty, shape, .. } => (*ty, shape.to_vec()),
            _ => return Err(unsupported("the first output is not a tensor".into())),
        };
        let batch_ok = |d: i64| d == 1 || d < 0;
        let output = match (ty, shape.as_slice()) {
            (TensorElementType::Float32, [b, c, _, _]) if batch_ok(*b) && *c > 1 => {
                SegmentationOutput::Logits {
                    classes: *c as usize,
                }
            }
            (TensorElementType::Float32, [b, c, _, _]) if batch_ok(*b) && *c < 0 => {
                return Err(unsupported(
                    "the number of classes (dimension 1 of the logits) is dynamic; \
                     export the model with it fixed"
                        .into(),
                ))
            }
            (t, [b, _, _]) if batch_ok(*b) && is_label_type(t) => SegmentationOutput::Labels,
            (t, [b, 1, _, _]) if batch_ok(*b) && is_label_type(t) => SegmentationOutput::Labels,
            _ => {
                let found = format!("{ty:?} {shape:?}");
                return Err(unsupported(format!(
                    "the first output is {found}; expected float32 logits \
                     [1, classes, h, w] or an integer label map [1, h, w]"
                )));
            }
        };
        if let SegmentationOutput::Logits { classes } = output {
            if let Some(l) = config.floor_labels.iter().find(|&&l| l as usize >= classes) {
                return Err(OnnxError::SegmentationConfig(format!(
                    "floor label {l} is not a class of {} (0-based; it scores {classes} classes)",
                    path.display()
                )));
            }
        }
        let info = SegmentationInfo {
            path: path.clone(),
            input_name: input.name().to_string(),
            output_name: out.name().to_string(),
            input_width: in_w,
            input_height: in_h,
            output,
            label_type: matches!(output, SegmentationOutput::Labels).then_some(ty),
        };
        let spec = StretchSpec {
            width: in_w,
            height: in_h,
            bgr: config.bgr,
            scale: config.scale,
            mean: config.mean,
            std: config.std,
        };
        let buffer = vec![0.0; 3 * in_w as usize * in_h as usize];
        Ok(SegmentationModel {
            info,
            config,
            spec,
            run: Mutex::new((session, buffer)),
        })
    }

    pub fn info(&self) -> &SegmentationInfo {
        &self.info
    }

    pub fn config(&self) -> &SegmentationConfig {
        &self.config
    }

    /// The label map of a frame.
    pub fn labels(&self, image: &RgbImage) -> Result<LabelMap, OnnxError> {
        let (width, height) = image.dimensions();
        if width == 0 || height == 0 {
            return Err(OnnxError::BadFrame {
                width,
                height,
                message: "the image is empty".into(),
            });
        }
        let model = &self.info.path;
        let err = |message: String| OnnxError::Inference {
            model: model.clone(),
            message,
        };
        let mut guard = self.run.lock().unwrap_or_else(|p| p.into_inner());
        let (session, input) = &mut *guard;
        stretch_into(image, &self.spec, input).ok_or_else(|| OnnxError::BadFrame {
            width,
            height,
            message: "cannot resize the image into the input tensor".into(),
        })?;
        let shape = [
            1usize,
            3,
            self.spec.height as usize,
            self.spec.width as usize,
        ];
        let tensor = TensorRef::from_array_view((shape, input.as_slice()))
            .map_err(|e| err(e.to_string()))?;
        let outputs = session
            .run(ort::inputs![tensor])
            .map_err(|e| err(e.to_string()))?;
        let value = outputs
            .get(&self.info.output_name)
            .ok_or_else(|| err(format!("no output named `{}`", self.info.output_name)))?;
        let bad_map = |shape: &[i64], reason: &str| OnnxError::LabelMap {
            model: model.clone(),
            shape: format!("{shape:?}"),
            reason: reason.to_string(),
        };
        match self.info.output {
            SegmentationOutput::Logits { classes } => {
                let (shape, data) = value
                    .try_extract_tensor::<f32>()
                    .map_err(|e| err(e.to_string()))?;
                let [1, c, h, w] = shape[..] else {
                    return Err(bad_map(shape, "logits must be [1, classes, h, w]"));
                };
                if c as usize != classes {
                    return Err(bad_map(shape, "the number of classes changed since load"));
                }
                let (h, w) = map_size(h, w).ok_or_else(|| bad_map(shape, "the map is empty"))?;
                Ok(argmax(data, classes, w, h))
            }
            SegmentationOutput::Labels => {
                let (shape, labels) = extract_labels(value, self.info.label_type)
                    .map_err(|m| err(format!("cannot read the label map: {m}")))?;
                let (h, w) = match shape[..] {
                    [1, h, w] | [1, 1, h, w] => map_size(h, w),
                    _ => None,
                }
                .ok_or_else(|| bad_map(&shape, "a label map must be [1, h, w], not empty"))?;
                Ok(LabelMap {
                    width: w as u32,
                    height: h as u32,
                    labels,
                })
            }
        }
    }
}

/// A label map's (rows, columns) when neither is zero and both fit.
fn map_size(h: i64, w: i64) -> Option<(usize, usize)> {
    (h > 0 && w > 0 && h <= 1 << 16 && w <= 1 << 16).then_some((h as usize, w as usize))
}

/// The best class per pixel of `[classes, h, w]` logits (NaN never wins).
fn argmax(data: &[f32], classes: usize, w: usize, h: usize) -> LabelMap {
    let plane = w * h;
    let mut best = vec![f32::NEG_INFINITY; plane];
    let mut labels = vec![None; plane];
    for c in 0..classes {
        let Some(scores) = data.get(c * plane..(c + 1) * plane) else {
            break;
        };
        for ((b, l), &s) in best.iter_mut().zip(labels.iter_mut()).zip(scores) {
            if s > *b {
                *b = s;
                *l = Some(c as u32);
            }
        }
    }
    LabelMap {
        width: w as u32,
        height: h as u32,
        labels,
    }
}

/// An integer label map as class indices (negative ids are no class).
fn extract_labels(
    value: &ort::value::DynValue,
    ty: Option<TensorElementType>,
) -> Result<(Vec<i64>, Vec<Option<u32>>), String> {
    fn read<T: ort::value::PrimitiveTensorElementType + Copy + TryInto<i64>>(
        value: &ort::value::DynValue,
    ) -> Result<(Vec<i64>, Vec<Option<u32>>), String> {
        let (shape, data) = value.try_extract_tensor::<T>().map_err(|e| e.to_string())?;
        let labels = data
            .iter()
            .map(|&x| x.try_into().ok().and_then(|v: i64| u32::try_from(v).ok()))
            .collect();
        Ok((shape.to_vec(), labels))
    }
    match ty {
        Some(TensorElementType::Int64) => read::<i64>(value),
        Some(TensorElementType::Int32) => read::<i32>(value),
        Some(TensorElementType::Int16) => read::<i16>(value),
        Some(TensorElementType::Int8) => read::<i8>(value),
        Some(TensorElementType::Uint16) => read::<u16>(value),
        Some(TensorElementType::Uint8) => read::<u8>(value),
        other => Err(format!("label type {other:?} is not an integer type")),
    }
}

/// Free space from a segmentation model; implements the engine's
/// [`FreeSpaceEstimator`]. Remembers nothing across frames but the last
/// frame's columns (the engine asks for areas and columns of one frame).
#[derive(Debug)]
pub struct OnnxFreeSpace {
    model: Arc<SegmentationModel>,
    pub camera: CameraGeometry,
    last: Mutex<Option<(u64, Vec<f32>)>>,
}

impl OnnxFreeSpace {
    /// Loads `model` for a camera of `camera`'s geometry.
    pub fn load(
        model: impl AsRef<Path>,
        config: SegmentationConfig,
        camera: CameraGeometry,
    ) -> Result<OnnxFreeSpace, OnnxError> {
        Ok(OnnxFreeSpace::new(
            Arc::new(SegmentationModel::load(model, config)?),
            camera,
        ))
    }

    /// An estimator on an already loaded model (shared between cameras).
    pub fn new(model: Arc<SegmentationModel>, camera: CameraGeometry) -> OnnxFreeSpace {
        OnnxFreeSpace {
            model,
            camera,
            last: Mutex::new(None),
        }
    }

    pub fn model(&self) -> &Arc<SegmentationModel> {
        &self.model
    }

    /// The floor boundary per image column: the top floor row seen from
    /// the bottom up, in image rows (`height`: no floor at the bottom, 0:
    /// floor to the top).
    pub fn floor_rows(&self, image: &RgbImage) -> Result<Vec<u32>, OnnxError> {
        let map = self.model.labels(image)?;
        Ok(self.rows_of_map(&map, image.width(), image.height()))
    }

    /// [`floor_rows`](Self::floor_rows) of an image `w` x `h` from its label map.
    pub fn rows_of_map(&self, map: &LabelMap, w: u32, h: u32) -> Vec<u32> {
        let floor = &self.model.config.floor_labels;
        let (mw, mh) = (map.width as u64, map.height as u64);
        (0..w as u64)
            .map(|u| {
                let col = (((2 * u + 1) * mw) / (2 * w as u64)).min(mw.saturating_sub(1));
                let top = floor_top(map.height, self.model.config.min_run, |v| {
                    map.labels
                        .get((v as u64 * mw + col) as usize)
                        .copied()
                        .flatten()
                        .is_some_and(|l| floor.contains(&l))
                });
                // The label map's row edge `top` in image rows.
                ((top as u64 * h as u64 + mh / 2) / mh.max(1)) as u32
            })
            .collect()
    }

    /// Free floor per column, metres along the column's bearing (0: no
    /// floor at the bottom, INFINITY: floor to the top or the horizon).
    pub fn try_columns(&self, image: &RgbImage) -> Result<Vec<f32>, OnnxError> {
        let key = frame_key(image);
        if let Ok(last) = self.last.lock() {
            if let Some((k, cols)) = &*last {
                if *k == key {
                    return Ok(cols.clone());
                }
            }
        }
        let (w, h) = image.dimensions();
        let rows = self.floor_rows(image)?;
        let cols = self.camera.distances_of_rows(&rows, w, h)?;
        if let Ok(mut last) = self.last.lock() {
            *last = Some((key, cols.clone()));
        }
        Ok(cols)
    }
}

impl FreeSpaceEstimator for OnnxFreeSpace {
    /// Per area, the percentile of the column distances; every area open
    /// (INFINITY, nothing known) when the frame cannot be read.
    fn estimate(&self, image: &RgbImage, layout: &SceneLayout) -> FreeSpace {
        match self.try_columns(image) {
            Ok(cols) => per_area(&cols, image.width(), layout, self.model.config.percentile),
            Err(_) => FreeSpace {
                per_area: vec![f32::INFINITY; layout.areas.len()],
            },
        }
    }
    /// Empty (no floor grid) when the frame cannot be read.
    fn columns(&self, image: &RgbImage) -> Vec<f32> {
        self.try_columns(image).unwrap_or_default()
    }
}
