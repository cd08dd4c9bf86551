//! Engine configuration: actuation steps, the scene layout and the
//! parameters the rules read through `param(name, value)`.

use crate::scene::SceneLayout;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Everything the engine needs besides knowledge and rules. Every field has
/// a default; a YAML file may set any subset (`deny_unknown_fields`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EngineConfig {
    /// Forward/backward step, metres (M in the paper).
    pub step_m: f64,
    /// Rotation step in degrees: 45 (8 headings) or 90 (4 headings).
    pub rotation_deg: u32,
    /// Camera horizontal field of view, degrees (for scan coverage).
    pub hfov_deg: f64,
    /// The scene areas.
    pub layout: SceneLayout,
    /// A location scanned within this many metres makes a new scan unneeded.
    pub scan_radius_m: f64,
    /// Event-time window of recent detections and target sightings,
    /// seconds (the stop's confirmation counts frames within it).
    pub window_s: f64,
    /// How many decisions a glimpse of the target is remembered.
    pub target_memory_steps: u32,
    /// How many locations back "recent path" reaches for the landmark trend.
    pub landmark_history: usize,
    /// How far along a detection's bearing the map is asked whether the way
    /// is new (metres): the `novelty` fact.
    pub novelty_range_m: f64,
    /// Algorithm 1's knowledge.updateRelations: every processed scene adds
    /// co-occurrence evidence to the learned graph (read by the queries when
    /// the engine is next built, so learning carries over between episodes).
    pub learn_online: bool,
    /// The robot's radius, metres: how far the floor grid keeps paths from
    /// obstacles.
    pub robot_radius_m: f64,
    /// The nearest floor the camera sees, metres (a column whose bottom
    /// pixel is not floor has an obstacle about this close).
    pub floor_blind_m: f64,
    /// Seconds per rotation step and per forward step: the costs of the
    /// floor grid's paths.
    pub turn_s: f64,
    pub move_s: f64,
    /// The apparent size a camera sees of an object of typical dimensions
    /// (the knowledge's `object_size`, rules/queries/object_size.rq): seen
    /// at an angle a box shows more than its side (up to its diagonal), and
    /// a camera above it sees its top as well. Across: `apparent_across` x
    /// the larger of width and depth; up: `apparent_up` x the height, or
    /// for a flat object (a plate, a book lying flat) `apparent_top` x the
    /// larger of width and depth when that is more (its top, foreshortened).
    /// A detection's distance (`det_distance`) is focal length x apparent
    /// size / box size: the larger side of each, or the width alone when the
    /// box is cut at the top or bottom of the image (the height alone when
    /// cut at a side).
    pub apparent_across: f64,
    pub apparent_up: f64,
    pub apparent_top: f64,
    /// Values the rules read as `param(name, value)`: rules/params.yaml
    /// (`params.rs`); a configuration file may set some of them.
    pub params: BTreeMap<String, f64>,
}

/// The largest [`EngineConfig::turn_threshold`]: a camera so narrow that
/// one turn sweeps most of the view still turns toward a target at its
/// edge (the outer twentieth on either side). Not a parameter: the rules'
/// `turn_threshold` is this bound on the robot's own turn.
const TURN_THRESHOLD_MAX: f64 = 0.45;

impl Default for EngineConfig {
    fn default() -> Self {
        // rules/params.yaml, built in; `validate` reports it if it is broken.
        let params = crate::params::ParamFile::embedded()
            .map(crate::params::ParamFile::values)
            .unwrap_or_default();
        EngineConfig {
            step_m: 0.25,
            rotation_deg: 45,
            hfov_deg: 70.0,
            layout: SceneLayout::default(),
            scan_radius_m: 1.0,
            window_s: 10.0,
            target_memory_steps: 8,
            landmark_history: 12,
            learn_online: true,
            novelty_range_m: 2.0,
            robot_radius_m: 0.22,
            floor_blind_m: 0.73,
            turn_s: 0.5,
            move_s: 0.5,
            apparent_across: 1.3,
            apparent_up: 1.15,
            apparent_top: 0.22,
            params,
        }
    }
}

/// A configuration file could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error(transparent)]
    Params(#[from] crate::params::ParamsError),
    #[error("{path}: {field}: {message}")]
    Invalid {
        path: String,
        field: String,
        message: String,
    },
}

impl EngineConfig {
    /// The apparent `[across, up]` size (metres) of an object of typical
    /// `width`, `height` and `depth` (see `apparent_across`).
    pub fn apparent_size(&self, width: f64, height: f64, depth: f64) -> [f64; 2] {
        let side = width.max(depth);
        [
            self.apparent_across * side,
            (self.apparent_up * height).max(self.apparent_top * side),
        ]
    }

    /// This configuration with the parameters of `file` (a run's
    /// `--params`, the checkout's rules/params.yaml).
    pub fn with_params(mut self, file: &crate::params::ParamFile) -> Self {
        self.params = file.values();
        self
    }

    /// How far off centre (a fraction of the view's width) a target may
    /// sit before a turn toward it helps: a turn moves the view by
    /// rotation/hfov image widths, so turning toward something nearer the
    /// centre than half of that overshoots it. The engine gives it to the
    /// rules as `turn_threshold`; the bench's baselines turn by it too.
    pub fn turn_threshold(&self) -> f64 {
        let half_turn = 0.5 * self.rotation_deg as f64 / self.hfov_deg.max(1.0);
        half_turn.min(TURN_THRESHOLD_MAX)
    }

    /// Headings in a full turn.
    pub fn headings(&self) -> u8 {
        (360 / self.rotation_deg.max(1)) as u8
    }

    pub fn from_yaml_str(path: &str, text: &str) -> Result<Self, ConfigError> {
        let mut cfg: EngineConfig =
            serde_saphyr::from_str(text).map_err(|e| ConfigError::Parse {
                path: path.to_string(),
                message: e.to_string(),
            })?;
        // A file that sets some params keeps the defaults of the others.
        let defaults = EngineConfig::default().params;
        for (k, v) in defaults {
            cfg.params.entry(k).or_insert(v);
        }
        cfg.validate(path)?;
        Ok(cfg)
    }

    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_yaml_str(&path.display().to_string(), &text)
    }

    pub fn validate(&self, path: &str) -> Result<(), ConfigError> {
        let bad = |field: &str, message: &str| ConfigError::Invalid {
            path: path.to_string(),
            field: field.to_string(),
            message: message.to_string(),
        };
        if !(self.step_m.is_finite() && self.step_m > 0.0) {
            return Err(bad("step_m", "must be a positive number of metres"));
        }
        if !matches!(self.rotation_deg, 45 | 90) {
            return Err(bad("rotation_deg", "must be 45 or 90 (the GeoSem lattice)"));
        }
        if self.layout.areas.is_empty() {
            return Err(bad("layout.areas", "needs at least one area"));
        }
        let middle = crate::names::AREA_MIDDLE;
        if !self.layout.areas.iter().any(|a| a.name == middle) {
            return Err(bad(
                "layout.areas",
                &format!("needs an area named `{middle}` (the way ahead)"),
            ));
        }
        for (field, v) in [
            ("apparent_across", self.apparent_across),
            ("apparent_up", self.apparent_up),
            ("apparent_top", self.apparent_top),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, "must be a number >= 0"));
            }
        }
        let known = crate::params::ParamFile::embedded()?;
        for (k, v) in &self.params {
            known
                .check(k, *v)
                .map_err(|m| bad(&format!("params.{k}"), &m))?;
        }
        if let Some(name) = known.params.keys().find(|n| !self.params.contains_key(*n)) {
            return Err(crate::params::ParamsError::Missing {
                path: path.to_string(),
                name: name.clone(),
            }
            .into());
        }
        Ok(())
    }
}
