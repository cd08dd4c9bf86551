//! The node's "brain": a frame in, a discrete action and its explanation
//! out. [`EngineBrain`] is the geosem engine with a detector (colour-key in
//! simulation, from geosem-ros-sim; ONNX on a robot) and a free-space
//! estimator ([`FreeSpaceFactory`]); [`ScriptedBrain`] plays a fixed list of
//! actions, for tests and for checking a base's wiring.

use geosem_engine::{Action, Outcome, RgbImage, StopReason};

/// One decision, as the node reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct BrainDecision {
    pub action: Action,
    /// The rule that chose the action.
    pub rule: String,
    /// The human-readable why (the engine's `Decision` `Display`).
    pub explanation: String,
    /// The object the robot heads for (`Table 0.81`), or empty: the target
    /// itself when it is in view.
    pub best_candidate: String,
    /// This frame's detections, `Class confidence@area` (`Cup 0.90@middle`).
    pub detections: Vec<String>,
    /// Seconds spent in perception (the detector and free space) for it.
    pub perception_s: f64,
}

/// A map cell the robot visited, on the lattice (steps of `cell_size_m`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    pub x: i32,
    pub y: i32,
    /// Landmark score, 0..1.
    pub score: f64,
}

/// An object on the map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapObject {
    pub class: String,
    pub x: f64,
    pub y: f64,
    pub confidence: f64,
}

/// What the node draws in RViz: lattice coordinates, `x` forward from the
/// start pose, `y` to the left.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapView {
    pub cell_size_m: f64,
    pub cells: Vec<MapCell>,
    pub objects: Vec<MapObject>,
    /// Lattice positions in visiting order.
    pub path: Vec<(f64, f64)>,
}

/// Why the brain could not decide.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BrainError {
    #[error("perception: {0}")]
    Perception(#[from] geosem_engine::DetectError),
    /// The engine could not be built (its knowledge or queries) or could
    /// not decide.
    #[error("engine: {0}")]
    Engine(#[from] geosem_engine::EngineError),
    #[error("cannot set up the brain: {0}")]
    Setup(String),
    /// `params_file` (or the checkout's rules/params.yaml) could not be used.
    #[error("cannot set up the brain: params_file: {0}")]
    Params(#[from] geosem_engine::ParamsError),
    /// A part the brain is built from (a world, a simulator) failed;
    /// `what` names it.
    #[error("cannot set up the brain: {what}: {source}")]
    Part {
        what: String,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// `free_space: appearance` or `onnx` with a camera the estimator refuses.
    #[error("cannot set up the brain: free_space: {kind}: the camera (camera_height_m, camera_pitch_deg, camera_hfov_deg): {source}")]
    Camera {
        kind: &'static str,
        #[source]
        source: geosem_freespace::FreeSpaceError,
    },
    /// The ONNX detector or segmentation model could not be loaded
    /// (`detector: onnx`, `free_space: onnx`).
    #[cfg(feature = "onnx")]
    #[error("ONNX: {0}")]
    Onnx(#[from] geosem_onnx::OnnxError),
}

/// Image in, decision out. One brain serves one goal (one target).
pub trait Brain: Send {
    fn on_frame(
        &mut self,
        image: &RgbImage,
        time: f64,
        last_outcome: Outcome,
    ) -> Result<BrainDecision, BrainError>;
    /// As [`Brain::on_frame`], with the pose the odometry measured after
    /// the last action (metres and radians from the goal's start, x
    /// forward, y left): a brain with a map starts from it.
    fn on_frame_measured(
        &mut self,
        image: &RgbImage,
        time: f64,
        last_outcome: Outcome,
        _measured: (f64, f64, f64),
    ) -> Result<BrainDecision, BrainError> {
        self.on_frame(image, time, last_outcome)
    }
    /// The GeoSem map so far, if the brain keeps one.
    fn map(&self) -> Option<MapView> {
        None
    }
    /// The pose the brain believes it is in: metres and radians from the
    /// goal's start (x forward, y left), if it keeps one.
    fn pose(&self) -> Option<(f64, f64, f64)> {
        None
    }
    /// Where the brain believes the target is, metres from the goal's start.
    fn target_estimate(&self) -> Option<(f64, f64)> {
        None
    }
    /// The engine's last decision with its explanation and the frame's
    /// detections, if the brain is the engine (for the browser viewer).
    fn explained(&self) -> Option<(&geosem_engine::Decision, &[geosem_engine::Detection])> {
        None
    }
}

/// Makes the brain for a goal's target class.
pub type BrainFactory = Box<dyn FnMut(&str) -> Result<Box<dyn Brain>, BrainError> + Send>;

/// Plays `actions` in order, then stops (found when `found_at_end`).
#[derive(Debug, Clone)]
pub struct ScriptedBrain {
    actions: Vec<Action>,
    next: usize,
    found_at_end: bool,
    /// The outcomes it was given, in order (for tests).
    pub outcomes: Vec<Outcome>,
    path: Vec<(f64, f64)>,
}

impl ScriptedBrain {
    pub fn new(actions: Vec<Action>, found_at_end: bool) -> Self {
        ScriptedBrain {
            actions,
            next: 0,
            found_at_end,
            outcomes: Vec::new(),
            path: vec![(0.0, 0.0)],
        }
    }
    /// Forward for ever (until the step limit or a cancel).
    pub fn forever(action: Action) -> Self {
        let mut b = ScriptedBrain::new(vec![action], false);
        b.next = usize::MAX;
        b
    }
}

impl Brain for ScriptedBrain {
    fn on_frame(
        &mut self,
        _image: &RgbImage,
        _time: f64,
        last_outcome: Outcome,
    ) -> Result<BrainDecision, BrainError> {
        self.outcomes.push(last_outcome);
        let action = if self.next == usize::MAX {
            self.actions
                .first()
                .copied()
                .unwrap_or(Action::Stop(StopReason::NotFound))
        } else if let Some(a) = self.actions.get(self.next) {
            self.next += 1;
            *a
        } else if self.found_at_end {
            Action::Stop(StopReason::Found)
        } else {
            Action::Stop(StopReason::NotFound)
        };
        if action == Action::Forward {
            let n = self.path.len() as f64;
            self.path.push((n, 0.0));
        }
        Ok(BrainDecision {
            action,
            rule: "scripted".into(),
            explanation: format!("{action}: scripted"),
            best_candidate: String::new(),
            detections: Vec::new(),
            perception_s: 0.0,
        })
    }
    fn map(&self) -> Option<MapView> {
        Some(MapView {
            cell_size_m: 0.25,
            cells: self
                .path
                .iter()
                .map(|&(x, y)| MapCell {
                    x: x as i32,
                    y: y as i32,
                    score: 0.5,
                })
                .collect(),
            objects: vec![],
            path: self.path.clone(),
        })
    }
}

/// The geosem engine with a perception front end: the real brain.
pub struct EngineBrain {
    engine: geosem_engine::Engine,
    perception: geosem_engine::Perception,
    target: String,
    last: Option<(geosem_engine::Decision, Vec<geosem_engine::Detection>)>,
}

impl EngineBrain {
    /// The engine with its embedded rules, ontology and configuration,
    /// looking for `target`.
    pub fn new(
        target: &str,
        detector: Box<dyn geosem_engine::Detector>,
        free_space: Box<dyn geosem_engine::FreeSpaceEstimator>,
    ) -> Result<EngineBrain, BrainError> {
        Self::with_config(
            geosem_engine::EngineConfig::default(),
            target,
            detector,
            free_space,
        )
    }

    /// The engine with the embedded rules, ontology and queries and the given
    /// configuration (step sizes and field of view must be the robot's).
    pub fn with_config(
        config: geosem_engine::EngineConfig,
        target: &str,
        detector: Box<dyn geosem_engine::Detector>,
        free_space: Box<dyn geosem_engine::FreeSpaceEstimator>,
    ) -> Result<EngineBrain, BrainError> {
        // The engine's error shows a knowledge error as it is.
        let knowledge =
            geosem_engine::Knowledge::embedded().map_err(geosem_engine::EngineError::from)?;
        let queries =
            geosem_engine::QuerySet::embedded().map_err(geosem_engine::EngineError::from)?;
        let engine = geosem_engine::Engine::new(config, knowledge, queries, target)?;
        let layout = engine.layout().clone();
        Ok(EngineBrain {
            engine,
            perception: geosem_engine::Perception::new(detector, free_space, layout),
            target: target.to_string(),
            last: None,
        })
    }

    pub fn engine(&self) -> &geosem_engine::Engine {
        &self.engine
    }
}

impl Brain for EngineBrain {
    fn on_frame(
        &mut self,
        image: &RgbImage,
        time: f64,
        last_outcome: Outcome,
    ) -> Result<BrainDecision, BrainError> {
        let t0 = std::time::Instant::now();
        let (obs, floor) = self.perception.observe_floor(image, time)?;
        let perception_s = t0.elapsed().as_secs_f64();
        let d = self.engine.decide_with_floor(&obs, &floor, last_outcome)?;
        let dets = &d.why.detections;
        let target = dets
            .iter()
            .filter(|x| x.class == self.target)
            .max_by(|a, b| a.confidence.total_cmp(&b.confidence));
        let best_candidate = target
            .or_else(|| {
                dets.iter()
                    .max_by(|a, b| a.evidence().total_cmp(&b.evidence()))
            })
            .map(|d| {
                let (class, conf, area) = (&d.class, d.confidence, &d.area);
                if *class == self.target {
                    format!("{class} {conf:.2}@{area} (target)")
                } else {
                    format!("{class} {conf:.2}@{area} RP {:.2}", d.rp)
                }
            })
            .unwrap_or_default();
        let out = BrainDecision {
            action: d.action,
            rule: d.rule.clone(),
            explanation: d.to_string(),
            best_candidate,
            detections: dets
                .iter()
                .map(|d| format!("{} {:.2}@{}", d.class, d.confidence, d.area))
                .collect(),
            perception_s,
        };
        self.last = Some((d, obs.detections));
        Ok(out)
    }

    fn explained(&self) -> Option<(&geosem_engine::Decision, &[geosem_engine::Detection])> {
        self.last.as_ref().map(|(d, v)| (d, v.as_slice()))
    }

    fn on_frame_measured(
        &mut self,
        image: &RgbImage,
        time: f64,
        last_outcome: Outcome,
        measured: (f64, f64, f64),
    ) -> Result<BrainDecision, BrainError> {
        let (x, y, yaw) = measured;
        if x.is_finite() && y.is_finite() && yaw.is_finite() {
            let m = self.engine.map();
            let step = m.step_m().max(1e-6);
            let n = m.headings().max(1) as f64;
            let turn = std::f64::consts::TAU / n;
            // Snapped to the lattice (the heading after the last action
            // is applied, as the map counts it).
            let heading = ((yaw / turn).round().rem_euclid(n)) as u8;
            let pose = geosem_engine::Pose {
                x: (x / step).round().clamp(-1e6, 1e6) as i32,
                y: (y / step).round().clamp(-1e6, 1e6) as i32,
                heading,
            };
            self.engine.set_measured_pose(pose);
        }
        self.on_frame(image, time, last_outcome)
    }

    fn pose(&self) -> Option<(f64, f64, f64)> {
        let m = self.engine.map();
        let p = m.pose();
        let (x, y) = m.metric((p.x, p.y));
        let turn = std::f64::consts::TAU / m.headings().max(1) as f64;
        Some((x, y, p.heading as f64 * turn))
    }

    fn target_estimate(&self) -> Option<(f64, f64)> {
        self.engine.target_estimate()
    }

    fn map(&self) -> Option<MapView> {
        let m = self.engine.map();
        let mut cells = Vec::new();
        let mut objects = Vec::new();
        for (&(x, y), c) in m.cells() {
            cells.push(MapCell {
                x,
                y,
                score: c.landmark,
            });
            for (class, conf) in &c.objects {
                objects.push(MapObject {
                    class: class.clone(),
                    x: x as f64,
                    y: y as f64,
                    confidence: *conf as f64,
                });
            }
        }
        cells.sort_by_key(|c| (c.x, c.y));
        // One marker per class: where it was seen with the best confidence.
        objects.sort_by(|a, b| {
            a.class
                .cmp(&b.class)
                .then(b.confidence.total_cmp(&a.confidence))
        });
        objects.dedup_by(|a, b| a.class == b.class);
        Some(MapView {
            cell_size_m: m.step_m(),
            cells,
            objects,
            path: m.path().iter().map(|p| (p.x as f64, p.y as f64)).collect(),
        })
    }
}

/// Free space unknown: every area open (a real base's own safety layer,
/// bumpers or a collision monitor, must stop it; blocked moves reported on
/// the outcome topic are what the engine learns from).
#[derive(Debug, Clone, Copy, Default)]
pub struct UnknownFreeSpace;

impl geosem_engine::FreeSpaceEstimator for UnknownFreeSpace {
    fn estimate(
        &self,
        _image: &RgbImage,
        layout: &geosem_engine::SceneLayout,
    ) -> geosem_engine::FreeSpace {
        geosem_engine::FreeSpace {
            per_area: vec![f32::INFINITY; layout.areas.len()],
        }
    }
}

/// Makes the free-space estimator of each goal's brain: where an
/// image-based estimator for a real camera plugs in ([`free_space_factory`]).
pub type FreeSpaceFactory =
    Box<dyn FnMut() -> Result<Box<dyn geosem_engine::FreeSpaceEstimator>, BrainError> + Send>;

/// [`UnknownFreeSpace`] for every goal: what the ONNX brain uses.
pub fn unknown_free_space() -> FreeSpaceFactory {
    Box::new(|| Ok(Box::new(UnknownFreeSpace) as Box<dyn geosem_engine::FreeSpaceEstimator>))
}

/// The free space the `free_space` parameter asks for: unknown,
/// geosem-freespace's appearance estimator, or geosem-onnx's segmentation
/// estimator on `free_space_model`, with the camera of `camera_height_m`,
/// `camera_pitch_deg` and `camera_hfov_deg` (checked here, and the model
/// loaded here, so a bad camera or model fails at start-up); each goal gets
/// a fresh estimator (its floor statistics start over; the model is shared).
pub fn free_space_factory(
    params: &crate::params::NodeParams,
) -> Result<FreeSpaceFactory, BrainError> {
    use crate::params::FreeSpaceKind;
    let camera = |kind: &'static str| {
        geosem_freespace::CameraGeometry::new(
            params.camera_height_m as f32,
            params.camera_pitch_deg as f32,
            params.camera_hfov_deg as f32,
        )
        .map_err(|source| BrainError::Camera { kind, source })
    };
    match params.free_space {
        FreeSpaceKind::Unknown => Ok(unknown_free_space()),
        FreeSpaceKind::Appearance => {
            let camera = camera("appearance")?;
            Ok(Box::new(move || {
                Ok(Box::new(geosem_freespace::AppearanceFreeSpace::new(
                    camera,
                    geosem_freespace::AppearanceConfig::default(),
                ))
                    as Box<dyn geosem_engine::FreeSpaceEstimator>)
            }))
        }
        FreeSpaceKind::Onnx => onnx_free_space(params, camera("onnx")?),
    }
}

/// `free_space: onnx`: the model loaded once, an estimator per goal.
#[cfg(feature = "onnx")]
fn onnx_free_space(
    params: &crate::params::NodeParams,
    camera: geosem_freespace::CameraGeometry,
) -> Result<FreeSpaceFactory, BrainError> {
    if params.free_space_model.is_empty() {
        return Err(BrainError::Setup(
            "free_space: onnx needs free_space_model, the segmentation model file".into(),
        ));
    }
    let config = geosem_onnx::SegmentationConfig {
        floor_labels: params.free_space_floor_labels.clone(),
        ..Default::default()
    };
    let model = std::sync::Arc::new(geosem_onnx::SegmentationModel::load(
        &params.free_space_model,
        config,
    )?);
    Ok(Box::new(move || {
        Ok(Box::new(geosem_onnx::OnnxFreeSpace::new(
            std::sync::Arc::clone(&model),
            camera,
        )) as Box<dyn geosem_engine::FreeSpaceEstimator>)
    }))
}

#[cfg(not(feature = "onnx"))]
fn onnx_free_space(
    _params: &crate::params::NodeParams,
    _camera: geosem_freespace::CameraGeometry,
) -> Result<FreeSpaceFactory, BrainError> {
    Err(BrainError::Setup(
        "free_space: onnx needs geosem-ros built with its `onnx` feature (the `geosem` binary's default `ros` feature turns it on)".into(),
    ))
}

/// The brain factory the `detector` parameter asks for, without the
/// simulator: the ONNX detector (`onnx`) with the free space of
/// [`free_space_factory`].
/// `detector: colour-key` and `sim_world` need the simulator: they are
/// geosem-ros-sim's (its `brain::factory`, which the `geosem` binary uses).
pub fn factory(params: &crate::params::NodeParams) -> Result<BrainFactory, BrainError> {
    use crate::params::DetectorKind;
    if !params.sim_world.is_empty() {
        return Err(BrainError::Setup(format!(
            "sim_world {} needs the simulator: geosem-ros-sim's brain factory reads it",
            params.sim_world
        )));
    }
    match params.detector {
        DetectorKind::ColourKey => Err(BrainError::Setup(
            "detector: colour-key is the simulator's detector: geosem-ros-sim's brain factory makes it".into(),
        )),
        DetectorKind::Onnx => onnx_factory(params, engine_config(params)?, free_space_factory(params)?),
    }
}

/// The engine configuration for the node's robot: the GeoSem lattice is the
/// motion's step sizes, the field of view the camera's, the rules'
/// parameters those of [`rule_params`]. (`sim_world`, the simulator's
/// camera and lattice, is geosem-ros-sim's brain factory's.)
pub fn engine_config(
    params: &crate::params::NodeParams,
) -> Result<geosem_engine::EngineConfig, BrainError> {
    let rotation_deg = params.rotation_step.to_degrees().round() as u32;
    let config = geosem_engine::EngineConfig {
        step_m: params.step_m,
        rotation_deg,
        hfov_deg: params.camera_hfov_deg,
        ..geosem_engine::EngineConfig::default()
    };
    Ok(config.with_params(&rule_params(params)?))
}

/// The rules' parameters of every goal: `params_file`, else the checkout's
/// rules/params.yaml, else the ones built in (the rule of `geosem run
/// --params`, [`geosem_engine::resolve_params`]). Read once, at start-up,
/// so a bad file stops the node before it takes a goal; the values that
/// differ from the built-in ones are logged.
pub fn rule_params(
    params: &crate::params::NodeParams,
) -> Result<geosem_engine::ParamFile, BrainError> {
    let explicit =
        (!params.params_file.is_empty()).then(|| std::path::Path::new(&params.params_file));
    let (file, path) = geosem_engine::resolve_params(explicit)?;
    if let (Some(path), Ok(built)) = (path, geosem_engine::ParamFile::embedded()) {
        let changed = file.differences(built);
        if !changed.is_empty() {
            log::info!("parameters from {}: {}", path.display(), changed.join(", "));
        }
    }
    Ok(file)
}

/// The ONNX detector's brains (`detector: onnx`) with `config` and the free
/// space of `free_space`: an error without the Cargo feature `onnx`.
#[cfg(not(feature = "onnx"))]
pub fn onnx_factory(
    _params: &crate::params::NodeParams,
    _config: geosem_engine::EngineConfig,
    _free_space: FreeSpaceFactory,
) -> Result<BrainFactory, BrainError> {
    Err(BrainError::Setup(
        "detector: onnx needs geosem-ros built with its `onnx` feature (the `geosem` binary's default `ros` feature turns it on)".into(),
    ))
}

/// The ONNX detector's brains (`detector: onnx`) with `config` and the free
/// space of `free_space`. The detector is loaded once here, so a missing
/// model or runtime fails at start-up; the first goal gets that detector,
/// later goals a fresh one (each brain owns its detector's buffers).
#[cfg(feature = "onnx")]
pub fn onnx_factory(
    params: &crate::params::NodeParams,
    config: geosem_engine::EngineConfig,
    mut free_space: FreeSpaceFactory,
) -> Result<BrainFactory, BrainError> {
    let settings = crate::onnx::OnnxSettings::from_params(params)?;
    let mut first = Some(crate::onnx::detector(&settings)?);
    Ok(Box::new(move |target: &str| {
        let det = match first.take() {
            Some(d) => d,
            None => crate::onnx::detector(&settings)?,
        };
        Ok(Box::new(EngineBrain::with_config(
            config.clone(),
            target,
            det,
            free_space()?,
        )?) as Box<dyn Brain>)
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{FreeSpaceKind, NodeParams};

    /// A brown floor below row `floor_from`, a beige wall above.
    fn room(w: u32, h: u32, floor_from: u32) -> RgbImage {
        RgbImage::from_fn(w, h, |_, v| {
            if v >= floor_from {
                image::Rgb([112, 96, 84])
            } else {
                image::Rgb([204, 188, 160])
            }
        })
    }

    #[test]
    fn free_space_appearance_measures_the_floor_and_a_bad_camera_is_refused_at_start_up() {
        let layout = geosem_engine::SceneLayout::default();
        let img = room(320, 240, 150);
        let mut p = NodeParams::default();
        let unknown = free_space_factory(&p).unwrap()().unwrap();
        assert!(
            unknown
                .estimate(&img, &layout)
                .per_area
                .iter()
                .all(|d| d.is_infinite()),
            "unknown: every area open"
        );
        p.free_space = FreeSpaceKind::Appearance;
        let measured = free_space_factory(&p).unwrap()().unwrap();
        let free = measured.estimate(&img, &layout).per_area;
        assert_eq!(free.len(), layout.areas.len());
        assert!(
            free.iter().all(|d| d.is_finite() && *d > 0.5 && *d < 10.0),
            "a wall foot at row 150 is a few metres off: {free:?}"
        );
        p.camera_height_m = -1.0;
        let e = free_space_factory(&p).err().expect("refused").to_string();
        assert!(e.contains("camera_height_m") && e.contains("height"), "{e}");
    }

    #[cfg(feature = "onnx")]
    #[test]
    fn free_space_onnx_reads_the_floor_labels_and_a_missing_model_fails_at_start_up() {
        let layout = geosem_engine::SceneLayout::default();
        let mut p = NodeParams {
            free_space: FreeSpaceKind::Onnx,
            ..NodeParams::default()
        };
        let e = free_space_factory(&p).err().expect("refused").to_string();
        assert!(e.contains("free_space_model"), "{e}");
        p.free_space_model = "/nonexistent/seg.onnx".into();
        let e = free_space_factory(&p).err().expect("refused").to_string();
        assert!(e.contains("/nonexistent/seg.onnx"), "{e}");
        // The tiny ADE20K-style model: warm pixels are floor (label 3).
        p.free_space_model = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../onnx/tests/fixtures/seg_labels_tiny.onnx"
        )
        .into();
        let img = RgbImage::from_fn(320, 240, |_, v| {
            image::Rgb(if v >= 150 {
                [150, 100, 60]
            } else {
                [120, 125, 140]
            })
        });
        let measured = free_space_factory(&p).unwrap()().unwrap();
        let free = measured.estimate(&img, &layout).per_area;
        assert!(
            free.iter().all(|d| d.is_finite() && *d > 0.5 && *d < 10.0),
            "a wall foot at row 150 is a few metres off: {free:?}"
        );
        assert_eq!(measured.columns(&img).len(), 320);
        // A rug-only floor list: the warm floor is an obstacle right in front.
        p.free_space_floor_labels = vec![28];
        let rug_only = free_space_factory(&p).unwrap()().unwrap();
        assert!(rug_only.columns(&img).iter().all(|&d| d == 0.0));
    }
}
