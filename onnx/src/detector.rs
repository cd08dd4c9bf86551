//! [`OnnxDetector`]: a YOLOX or Ultralytics YOLOv8/YOLO11 model on ONNX
//! Runtime, behind the engine's [`Detector`] trait.
//!
//! Loading recognises the layout from the model's input and output shapes
//! and its metadata (Ultralytics exports carry `names`, `task`, `imgsz`);
//! when an output dimension is dynamic, one inference on a grey frame
//! measures it. A frame is letterboxed straight into the input tensor, the
//! output decoded, thresholded and suppressed class by class, boxes mapped
//! back to the original image, and model labels mapped to ontology classes
//! through a [`ClassMap`]. Labels the map does not give a class are dropped
//! from [`Detector::detect`] and counted.

use crate::classes::{ClassMap, ClassNames, Mapping};
use crate::config::{DetectorConfig, LayoutKind};
use crate::decode::{self, Candidate};
use crate::preprocess::{letterbox_into, InputSpec, Letterbox};
use crate::{runtime, BBox, OnnxError, RgbImage};
use geosem_engine::Detection;
use geosem_engine::{DetectError, Detector};
use ort::session::Session;
use ort::value::{Outlet, TensorElementType, TensorRef, ValueType};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What loading found out about a model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    pub path: PathBuf,
    pub layout: LayoutKind,
    pub input_name: String,
    pub output_name: String,
    /// Input tensor width and height.
    pub input_width: u32,
    pub input_height: u32,
    /// Number of classes the model scores.
    pub classes: usize,
    /// Number of candidate boxes per frame (grid cells or anchors).
    pub anchors: usize,
    pub class_names: ClassNames,
}

/// One detection with the model's own label; `class` is the ontology class,
/// `None` when the class map drops the label.
#[derive(Debug, Clone, PartialEq)]
pub struct LabeledDetection {
    pub class_id: usize,
    pub label: String,
    pub class: Option<String>,
    pub confidence: f32,
    /// In the original image's pixels.
    pub bbox: BBox,
}

/// An ONNX object detector; see the module docs.
pub struct OnnxDetector {
    session: Session,
    info: ModelInfo,
    spec: InputSpec,
    config: DetectorConfig,
    ontology: Vec<Option<String>>,
    name: String,
    input: Vec<f32>,
    output: Vec<f32>,
    best: Vec<(f32, u32)>,
    candidates: Vec<Candidate>,
    frames: u64,
    unmapped: u64,
    unmapped_by_label: BTreeMap<String, u64>,
}

/// A model's inputs or outputs, named with their types, for messages.
pub(crate) fn describe(outlets: &[Outlet]) -> String {
    let parts: Vec<String> = outlets
        .iter()
        .map(|o| format!("{}: {}", o.name(), o.dtype()))
        .collect();
    format!("[{}]", parts.join(", "))
}

fn float_tensor_dims(dtype: &ValueType) -> Option<Vec<i64>> {
    match dtype {
        ValueType::Tensor {
            ty: TensorElementType::Float32,
            shape,
            ..
        } => Some(shape.to_vec()),
        _ => None,
    }
}

/// Parses Ultralytics' `imgsz` metadata (`[640, 640]`, height first) as (w, h).
fn parse_imgsz(s: &str) -> Option<(u32, u32)> {
    let nums: Vec<u32> = s
        .trim_matches(|c| c == '[' || c == ']' || c == '(' || c == ')')
        .split(',')
        .map(|t| t.trim().parse().ok())
        .collect::<Option<_>>()?;
    match nums.as_slice() {
        [n] => Some((*n, *n)),
        [h, w] => Some((*w, *h)),
        _ => None,
    }
}

impl OnnxDetector {
    /// Loads `model`, finding its class names next to it or in its metadata,
    /// and mapping them with `class_map`.
    pub fn load(
        model: impl AsRef<Path>,
        class_map: &ClassMap,
        config: DetectorConfig,
    ) -> Result<Self, OnnxError> {
        Self::load_with_classes(model, None, class_map, config)
    }

    /// Like [`load`](Self::load), with an explicit class names file (one label per line).
    pub fn load_with_classes(
        model: impl AsRef<Path>,
        classes: Option<&Path>,
        class_map: &ClassMap,
        config: DetectorConfig,
    ) -> Result<Self, OnnxError> {
        let path = model.as_ref().to_path_buf();
        config.validate()?;
        if !path.is_file() {
            return Err(OnnxError::ModelMissing { path });
        }
        let explicit = classes.map(ClassNames::load).transpose()?;
        let mut session = runtime::open_session(&path, config.threads)?;

        let unsupported = |session: &Session, reason: String| OnnxError::UnsupportedModel {
            path: path.clone(),
            reason,
            inputs: describe(session.inputs()),
            outputs: describe(session.outputs()),
        };
        let (names_meta, imgsz, task, ultralytics_marked) = match session.metadata() {
            Ok(meta) => {
                let author = meta.custom("author").unwrap_or_default();
                let names = meta.custom("names");
                let task = meta.custom("task");
                let marked = names.is_some() || author.to_lowercase().contains("ultralytics");
                (
                    names,
                    meta.custom("imgsz").and_then(|s| parse_imgsz(&s)),
                    task,
                    marked,
                )
            }
            Err(_) => (None, None, None, false),
        };
        if let Some(task) = task.as_deref().filter(|t| *t != "detect") {
            return Err(unsupported(
                &session,
                format!("the metadata says task `{task}`; only `detect` models are supported"),
            ));
        }

        // The input: one float32 [1, 3, H, W] image.
        if session.inputs().len() != 1 {
            let n = session.inputs().len();
            return Err(unsupported(
                &session,
                format!("expected one image input, found {n}"),
            ));
        }
        let input_name = session.inputs()[0].name().to_string();
        let in_dims = float_tensor_dims(session.inputs()[0].dtype())
            .filter(|d| d.len() == 4 && (d[0] == 1 || d[0] == -1) && (d[1] == 3 || d[1] == -1))
            .ok_or_else(|| {
                unsupported(
                    &session,
                    "the input is not a float32 [1, 3, H, W] image tensor".into(),
                )
            })?;
        let fallback = config
            .input_size
            .map(|[w, h]| (w, h))
            .or(imgsz)
            .unwrap_or((640, 640));
        let dim = |d: i64, f: u32| if d > 0 { d as u32 } else { f };
        let (in_w, in_h) = (dim(in_dims[3], fallback.0), dim(in_dims[2], fallback.1));
        if !(1..=8192).contains(&in_w) || !(1..=8192).contains(&in_h) {
            return Err(unsupported(
                &session,
                format!("input size {in_w}x{in_h} is out of range"),
            ));
        }

        // The output: float32 [1, A, B]; dynamic dimensions measured with one run.
        let output_name = session
            .outputs()
            .first()
            .map(|o| o.name().to_string())
            .ok_or_else(|| unsupported(&session, "the model has no output".into()))?;
        let out_dims = float_tensor_dims(session.outputs()[0].dtype()).ok_or_else(|| {
            unsupported(&session, "the first output is not a float32 tensor".into())
        })?;
        let mut input = vec![0.0f32; 3 * in_w as usize * in_h as usize];
        let out_dims = if out_dims.iter().any(|&d| d < 0) {
            probe(&mut session, &input, in_w, in_h, &output_name).map_err(|m| {
                unsupported(
                    &session,
                    format!("a probe run with a {in_w}x{in_h} input failed: {m}"),
                )
            })?
        } else {
            out_dims
        };
        let shape_text = format!("{out_dims:?}");
        let [batch, a, b] = out_dims[..] else {
            return Err(unsupported(&session, format!("the first output has shape {shape_text}; expected [1, N, 5 + classes] (YOLOX) or [1, 4 + classes, N] (Ultralytics)")));
        };
        let (a, b) = (a as usize, b as usize);
        if batch != 1 {
            return Err(unsupported(
                &session,
                format!("the first output has shape {shape_text}; batch must be 1"),
            ));
        }
        let grid = decode::yolox_anchor_count(in_w, in_h);
        let kind = match config.layout {
            Some(kind) => kind,
            None if ultralytics_marked => LayoutKind::Ultralytics,
            None if b >= 6 && a == grid => LayoutKind::Yolox,
            None if a >= 5 && b > a => LayoutKind::Ultralytics,
            None => {
                return Err(unsupported(&session, format!(
                    "cannot tell the layout of output shape {shape_text}: not YOLOX ([1, {grid}, 5 + classes] for a {in_w}x{in_h} input) \
                     and not Ultralytics ([1, 4 + classes, N] with N > 4 + classes); set `layout` to force one"
                )))
            }
        };
        if kind == LayoutKind::Ultralytics && ultralytics_marked && b == 6 && a > 6 {
            return Err(unsupported(
                &session,
                format!(
                    "output shape {shape_text} looks like an end-to-end (NMS in the graph) Ultralytics export; \
                     export the detection head without it (`format=onnx`, no `nms=True` / end2end) for [1, 4 + classes, N]"
                ),
            ));
        }
        let (classes, anchors) = match kind {
            LayoutKind::Ultralytics if a >= 5 => (a - 4, b),
            LayoutKind::Yolox if b >= 6 && a == grid => (b - 5, a),
            LayoutKind::YoloxDecoded if b >= 6 => (b - 5, a),
            _ => {
                return Err(unsupported(
                    &session,
                    format!(
                        "output shape {shape_text} does not fit the {} layout{}",
                        kind.name(),
                        if kind == LayoutKind::Yolox {
                            format!(" ({grid} grid cells for a {in_w}x{in_h} input)")
                        } else {
                            String::new()
                        }
                    ),
                ))
            }
        };

        // Class names: explicit file, then metadata, then a file beside the model.
        let class_names = match explicit {
            Some(n) => n,
            None => match names_meta {
                Some(meta) => ClassNames::from_metadata(&meta)
                    .map_err(|m| unsupported(&session, format!("cannot read the `names` metadata: {m}")))?,
                None => match ClassNames::find_beside(&path) {
                    Some(file) => ClassNames::load(&file)?,
                    None => {
                        return Err(OnnxError::NoClassNames {
                            model: path.clone(),
                            message: "no classes file was given, the model metadata has no `names`, and there is no \
                                      <stem>.classes.txt, <stem>_classes.txt, classes.txt or single *classes.txt beside it"
                                .into(),
                        })
                    }
                },
            },
        };
        if class_names.names.len() != classes {
            return Err(OnnxError::ClassCountMismatch {
                model: path.clone(),
                model_classes: classes,
                names: class_names.names.len(),
                names_from: class_names.source.clone(),
            });
        }
        let ontology = class_names
            .names
            .iter()
            .map(|label| match class_map.lookup(label) {
                Mapping::Class(c) => Some(c.to_string()),
                Mapping::Dropped | Mapping::Unknown => None,
            })
            .collect();

        let spec = match kind {
            LayoutKind::Yolox | LayoutKind::YoloxDecoded => InputSpec {
                width: in_w,
                height: in_h,
                bgr: true,
                scale: 1.0,
                pad_value: config.pad_value,
                centered: false,
            },
            LayoutKind::Ultralytics => InputSpec {
                width: in_w,
                height: in_h,
                bgr: false,
                scale: 1.0 / 255.0,
                pad_value: config.pad_value,
                centered: true,
            },
        };
        input.fill(0.0);
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "onnx".into());
        Ok(OnnxDetector {
            session,
            info: ModelInfo {
                path,
                layout: kind,
                input_name,
                output_name,
                input_width: in_w,
                input_height: in_h,
                classes,
                anchors,
                class_names,
            },
            spec,
            config,
            ontology,
            name,
            input,
            output: Vec::with_capacity(a * b),
            best: Vec::new(),
            candidates: Vec::new(),
            frames: 0,
            unmapped: 0,
            unmapped_by_label: BTreeMap::new(),
        })
    }

    /// What loading found out about the model.
    pub fn info(&self) -> &ModelInfo {
        &self.info
    }

    pub fn config(&self) -> &DetectorConfig {
        &self.config
    }

    /// The ontology class of a model class index, if the class map gives one.
    pub fn ontology_class(&self, class_id: usize) -> Option<&str> {
        self.ontology.get(class_id).and_then(|c| c.as_deref())
    }

    /// Frames processed so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Detections dropped so far because their label has no ontology class.
    pub fn unmapped_dropped(&self) -> u64 {
        self.unmapped
    }

    /// [`unmapped_dropped`](Self::unmapped_dropped), per model label.
    pub fn unmapped_by_label(&self) -> &BTreeMap<String, u64> {
        &self.unmapped_by_label
    }

    /// Every detection of a frame after NMS, with model labels; those whose
    /// label has no ontology class have `class: None` (and are counted).
    pub fn detect_labeled(&mut self, image: &RgbImage) -> Result<Vec<LabeledDetection>, OnnxError> {
        let lb = self.preprocess(image)?;
        self.infer()?;
        Ok(self.postprocess(&lb))
    }

    /// Step 1 of [`detect_labeled`](Self::detect_labeled): letterboxes the
    /// frame into the input tensor.
    pub fn preprocess(&mut self, image: &RgbImage) -> Result<Letterbox, OnnxError> {
        let (width, height) = image.dimensions();
        if width == 0 || height == 0 {
            return Err(OnnxError::BadFrame {
                width,
                height,
                message: "the image is empty".into(),
            });
        }
        letterbox_into(image, &self.spec, &mut self.input).ok_or_else(|| OnnxError::BadFrame {
            width,
            height,
            message: "cannot letterbox the image into the input tensor".into(),
        })
    }

    /// Step 2: runs the model on the input tensor, keeping its output.
    pub fn infer(&mut self) -> Result<(), OnnxError> {
        let model = &self.info.path;
        let err = |message: String| OnnxError::Inference {
            model: model.clone(),
            message,
        };
        let shape = [
            1usize,
            3,
            self.spec.height as usize,
            self.spec.width as usize,
        ];
        let tensor = TensorRef::from_array_view((shape, self.input.as_slice()))
            .map_err(|e| err(e.to_string()))?;
        let outputs = self
            .session
            .run(ort::inputs![tensor])
            .map_err(|e| err(e.to_string()))?;
        let value = outputs
            .get(&self.info.output_name)
            .ok_or_else(|| err(format!("no output named `{}`", self.info.output_name)))?;
        let (shape, data) = value
            .try_extract_tensor::<f32>()
            .map_err(|e| err(e.to_string()))?;
        let rows = match self.info.layout {
            LayoutKind::Ultralytics => self.info.classes + 4,
            _ => self.info.classes + 5,
        };
        if data.len() != rows * self.info.anchors {
            return Err(err(format!(
                "output shape {shape} differs from the {} x {} seen at load time",
                rows, self.info.anchors
            )));
        }
        self.output.clear();
        self.output.extend_from_slice(data);
        self.frames += 1;
        Ok(())
    }

    /// Step 3: decodes the kept output, applies the score threshold and NMS,
    /// maps boxes to the image and labels to ontology classes.
    pub fn postprocess(&mut self, lb: &Letterbox) -> Vec<LabeledDetection> {
        self.candidates.clear();
        let threshold = self.config.score_threshold;
        match self.info.layout {
            LayoutKind::Ultralytics => decode::decode_ultralytics(
                &self.output,
                self.info.classes,
                self.info.anchors,
                threshold,
                &mut self.best,
                &mut self.candidates,
            ),
            LayoutKind::Yolox | LayoutKind::YoloxDecoded => decode::decode_yolox(
                &self.output,
                self.info.classes,
                (self.spec.width, self.spec.height),
                self.info.layout == LayoutKind::Yolox,
                threshold,
                &mut self.candidates,
            ),
        }
        let kept = decode::nms(
            std::mem::take(&mut self.candidates),
            self.config.iou_threshold,
            self.config.class_agnostic_nms,
            self.config.max_detections,
        );
        let mut out = Vec::with_capacity(kept.len());
        for c in kept {
            let (x0, y0) = lb.to_image(c.bbox.x0, c.bbox.y0);
            let (x1, y1) = lb.to_image(c.bbox.x1, c.bbox.y1);
            let bbox = BBox::new(x0, y0, x1, y1);
            if bbox.area() <= 0.0 {
                continue; // entirely in the padding
            }
            let label = self
                .info
                .class_names
                .names
                .get(c.class)
                .cloned()
                .unwrap_or_default();
            let class = self.ontology.get(c.class).cloned().flatten();
            if class.is_none() {
                self.unmapped += 1;
                *self.unmapped_by_label.entry(label.clone()).or_insert(0) += 1;
            }
            out.push(LabeledDetection {
                class_id: c.class,
                label,
                class,
                confidence: c.score,
                bbox,
            });
        }
        out
    }
}

/// One run on a grey input to learn the output's concrete shape.
fn probe(
    session: &mut Session,
    input: &[f32],
    w: u32,
    h: u32,
    output: &str,
) -> Result<Vec<i64>, String> {
    let shape = [1usize, 3, h as usize, w as usize];
    let tensor = TensorRef::from_array_view((shape, input)).map_err(|e| e.to_string())?;
    let outputs = session
        .run(ort::inputs![tensor])
        .map_err(|e| e.to_string())?;
    let value = outputs
        .get(output)
        .ok_or_else(|| format!("no output named `{output}`"))?;
    let (shape, _) = value
        .try_extract_tensor::<f32>()
        .map_err(|e| e.to_string())?;
    Ok(shape.to_vec())
}

impl Detector for OnnxDetector {
    fn name(&self) -> &str {
        &self.name
    }

    fn detect(&mut self, image: &RgbImage) -> Result<Vec<Detection>, DetectError> {
        let found = self.detect_labeled(image).map_err(|e| match e {
            OnnxError::BadFrame { width, height, .. } => DetectError::ImageTooSmall {
                width,
                height,
                min_width: 1,
                min_height: 1,
            },
            other => DetectError::Backend {
                detector: self.name.clone(),
                message: other.to_string(),
            },
        })?;
        Ok(found
            .into_iter()
            .filter_map(|d| {
                d.class.map(|class| Detection {
                    class,
                    confidence: d.confidence,
                    bbox: d.bbox,
                })
            })
            .collect())
    }
}
