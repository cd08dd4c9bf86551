//! The fact builder: what the rules see of one decision. It turns an
//! [`Observation`] into detections placed in scene areas (with the box's
//! distance from the class's typical size) and free space per area, keeps
//! the knowledge rows and their converted form, and assembles the
//! [`Snapshot`] from the frame and what the engine's parts know.

use crate::config::EngineConfig;
use crate::course::Course;
use crate::executor::PlanExecutor;
use crate::facts::{
    evaluate, evaluate_prepared, AreaDetection, Evaluation, FactError, KnowledgeRows,
    PreparedKnowledge, Snapshot,
};
use crate::map::GeoSemMap;
use crate::planner::Planner;
use crate::stream::DetectionWindow;
use crate::tracker::TargetTracker;
use crate::types::{BBox, Observation, Outcome};
use std::collections::{BTreeMap, HashMap};

/// The knowledge rows the rules read, the apparent size of each class
/// they give, and the rows converted for the rules once.
pub(crate) struct FactBuilder {
    rows: KnowledgeRows,
    /// The apparent size `[across, up]` (metres) of every class of the
    /// knowledge's `object_size` rows ([`EngineConfig::apparent_size`]).
    sizes: HashMap<String, [f64; 2]>,
    /// `rows` converted for the rules (none: not yet, or the rows changed).
    prepared: Option<PreparedKnowledge>,
}

/// One frame in the rules' terms.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FrameFacts {
    /// The detections of finite confidence inside a scene area.
    pub detections: Vec<AreaDetection>,
    /// The box of each of `detections`.
    pub boxes: Vec<BBox>,
    /// Free space per area, metres.
    pub free: BTreeMap<String, f64>,
}

impl FrameFacts {
    /// Free space straight ahead (the `middle` area; 0 without one).
    pub fn free_ahead(&self) -> f64 {
        self.free.get("middle").copied().unwrap_or(0.0)
    }

    /// The classes seen and their confidence, as the map and learning take them.
    pub fn objects(&self) -> Vec<(String, f32)> {
        self.detections
            .iter()
            .map(|d| (d.class.clone(), d.confidence as f32))
            .collect()
    }
}

/// Where the facts of a decision besides the frame come from.
pub(crate) struct Sources<'a> {
    pub target: &'a str,
    pub config: &'a EngineConfig,
    pub map: &'a GeoSemMap,
    pub window: &'a DetectionWindow,
    pub course: &'a Course,
    pub planner: &'a Planner,
    pub executor: &'a PlanExecutor,
    pub tracker: &'a TargetTracker,
}

impl FactBuilder {
    pub fn new(config: &EngineConfig, rows: KnowledgeRows) -> FactBuilder {
        FactBuilder {
            sizes: apparent_sizes(config, &rows),
            rows,
            prepared: None,
        }
    }

    /// Replace the knowledge rows (the sizes follow them).
    pub fn set_rows(&mut self, config: &EngineConfig, rows: KnowledgeRows) {
        *self = FactBuilder::new(config, rows);
    }

    pub fn rows(&self) -> &KnowledgeRows {
        &self.rows
    }

    pub fn sizes(&self) -> &HashMap<String, [f64; 2]> {
        &self.sizes
    }

    /// The first column of every row of knowledge relation `rel` (a class).
    pub fn classes_in(&self, rel: &str) -> Vec<&str> {
        self.rows
            .get(rel)
            .into_iter()
            .flatten()
            .filter_map(|r| r.first().and_then(|v| v.as_str()))
            .collect()
    }

    /// Run the rules over `snap`, converting the rows first if they changed.
    pub fn evaluate(
        &mut self,
        snap: &Snapshot,
        params: &BTreeMap<String, f64>,
    ) -> Result<Evaluation, FactError> {
        if self.prepared.is_none() {
            self.prepared = Some(PreparedKnowledge::new(&self.rows)?);
        }
        match &self.prepared {
            Some(k) => evaluate_prepared(snap, k, params),
            None => evaluate(snap, &self.rows, params),
        }
    }

    /// The frame of `obs` seen from the pose of `map`: detections of a
    /// non-finite confidence or outside every area are left out.
    pub fn frame(&self, obs: &Observation, config: &EngineConfig, map: &GeoSemMap) -> FrameFacts {
        let layout = &config.layout;
        let focal =
            (obs.image_size.0.max(1) as f64 * 0.5) / (config.hfov_deg.to_radians() * 0.5).tan();
        let (mut detections, boxes): (Vec<AreaDetection>, Vec<BBox>) = obs
            .detections
            .iter()
            .filter(|d| d.confidence.is_finite())
            .filter_map(|d| {
                let a = layout.area_of(&d.bbox, obs.image_size)?;
                let x = (d.bbox.center().0 / obs.image_size.0.max(1) as f32) as f64;
                let bearing = (0.5 - x) * config.hfov_deg.to_radians();
                let distance = self
                    .sizes
                    .get(&d.class)
                    .and_then(|size| box_distance(&d.bbox, obs.image_size, *size, focal));
                Some((
                    AreaDetection {
                        class: d.class.clone(),
                        confidence: d.confidence.clamp(0.0, 1.0) as f64,
                        area: layout.areas[a].name.clone(),
                        x: Some(x),
                        novelty: Some(map.novelty(bearing, config.novelty_range_m)),
                        distance,
                        track: None,
                        at_top: false,
                    },
                    d.bbox,
                ))
            })
            .unzip();
        for (d, b) in detections.iter_mut().zip(&boxes) {
            d.at_top = b.y0 <= 0.5;
        }
        let free = layout
            .areas
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let d = obs
                    .free_space
                    .per_area
                    .get(i)
                    .copied()
                    .unwrap_or(f32::INFINITY);
                let d = if d.is_nan() { 0.0 } else { d.max(0.0) };
                (a.name.clone(), d as f64)
            })
            .collect();
        FrameFacts {
            detections,
            boxes,
            free,
        }
    }
}

/// The snapshot of one decision: `frame`, the last action's `outcome`, the
/// distance the target was lost over the top at (if it was), and the rest
/// from `src`.
pub(crate) fn snapshot(
    frame: FrameFacts,
    src: &Sources<'_>,
    outcome: Outcome,
    lost_above: Option<f64>,
) -> Snapshot {
    // One walk of the window numbers the poses of both.
    let (sightings, frames) = src.window.recent();
    let (map, config) = (src.map, src.config);
    let pose = map.pose();
    let here = (pose.x, pose.y);
    let clearance = config.params.get("clearance").copied().unwrap_or(0.5);
    let frontier = map.frontier(clearance);
    let scan = map.scan_state(config.scan_radius_m);
    let best_heading = if scan.0 == scan.1 {
        map.best_heading_here()
            .map(|(h, s)| (map.turn_toward(h).name().to_string(), s))
    } else {
        None
    };
    Snapshot {
        target: src.target.to_string(),
        detections: frame.detections,
        areas: config
            .layout
            .areas
            .iter()
            .map(|a| (a.name.clone(), a.toward.name().to_string()))
            .collect(),
        free: frame.free,
        last: src.course.last_fact(outcome),
        scan,
        plan_step: src.executor.plan_step(),
        target_memory: src.tracker.target_memory(
            map,
            src.course.steps(),
            config.target_memory_steps,
        ),
        recent_landmark: src.course.recent_landmark(here),
        steps_since_backtrack: src.executor.steps_since_backtrack(),
        backtrack_candidates: src.planner.best_backtrack_candidates(map, &frontier),
        best_heading,
        ahead_visited: map.ahead_visited(),
        frontier: frontier.len() as i64,
        approach: src.planner.approach_fact(),
        last_rule: src.course.last_rule().map(str::to_string),
        spins: src.course.spins(),
        state_visits: src.course.visits((pose.x, pose.y, pose.heading)),
        lost_above,
        hidden_nearer: src.tracker.hidden_nearer(),
        sightings: sightings
            .into_iter()
            .map(|s| (s.frames_ago, s.track, s.pose))
            .collect(),
        frames,
        explore: src.planner.explore_fact(),
    }
}

/// The distance to an object of apparent `size` ([width, height], metres)
/// whose box is `bbox` in an image of `image` pixels with focal length
/// `focal` pixels: the larger side of each; only the width when the box is
/// cut at the top or bottom (the object reaches out of view), only the
/// height when cut at a side. A box cut both ways gives an over-estimate.
fn box_distance(bbox: &BBox, image: (u32, u32), size: [f64; 2], focal: f64) -> Option<f64> {
    let (w, h) = (bbox.width() as f64, bbox.height() as f64);
    let cut_v = bbox.y0 <= 0.5 || bbox.y1 >= image.1 as f32 - 0.5;
    let cut_h = bbox.x0 <= 0.5 || bbox.x1 >= image.0 as f32 - 0.5;
    let (s, px) = match (cut_h, cut_v) {
        (false, true) => (size[0], w),
        (true, false) => (size[1], h),
        _ => (size[0].max(size[1]), w.max(h)),
    };
    (px > 0.0).then(|| focal * s / px)
}

/// The apparent size of every class with a typical size in the knowledge
/// rows (`object_size(class, width, height, depth)`); rows that are not
/// three positive finite numbers are left out (the class gets no distance).
fn apparent_sizes(config: &EngineConfig, rows: &KnowledgeRows) -> HashMap<String, [f64; 2]> {
    rows.get("object_size")
        .into_iter()
        .flatten()
        .filter_map(|r| {
            let class = r.first()?.as_str()?;
            let dim = |i: usize| {
                r.get(i)
                    .and_then(|v| v.as_f64())
                    .filter(|x| x.is_finite() && *x > 0.0)
            };
            let size = config.apparent_size(dim(1)?, dim(2)?, dim(3)?);
            Some((class.to_string(), size))
        })
        .collect()
}

