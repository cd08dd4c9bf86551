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
use crate::params::EngineParams;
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
    pub(crate) fn free_ahead(&self) -> f64 {
        self.free
            .get(crate::names::AREA_MIDDLE)
            .copied()
            .unwrap_or(0.0)
    }

    /// The classes seen and their confidence, as the map and learning take them.
    pub(crate) fn objects(&self) -> Vec<(String, f32)> {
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
    pub params: &'a EngineParams,
    pub map: &'a GeoSemMap,
    pub window: &'a DetectionWindow,
    pub course: &'a Course,
    pub planner: &'a Planner,
    pub executor: &'a PlanExecutor,
    pub tracker: &'a TargetTracker,
}

impl FactBuilder {
    pub(crate) fn new(config: &EngineConfig, rows: KnowledgeRows) -> FactBuilder {
        FactBuilder {
            sizes: apparent_sizes(config, &rows),
            rows,
            prepared: None,
        }
    }

    /// Replace the knowledge rows (the sizes follow them).
    pub(crate) fn set_rows(&mut self, config: &EngineConfig, rows: KnowledgeRows) {
        *self = FactBuilder::new(config, rows);
    }

    pub(crate) fn rows(&self) -> &KnowledgeRows {
        &self.rows
    }

    pub(crate) fn sizes(&self) -> &HashMap<String, [f64; 2]> {
        &self.sizes
    }

    /// The first column of every row of knowledge relation `rel` (a class).
    pub(crate) fn classes_in(&self, rel: &str) -> Vec<&str> {
        self.rows
            .get(rel)
            .into_iter()
            .flatten()
            .filter_map(|r| r.first().and_then(|v| v.as_str()))
            .collect()
    }

    /// Run the rules over `snap`, converting the rows first if they changed.
    pub(crate) fn evaluate(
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
    pub(crate) fn frame(
        &self,
        obs: &Observation,
        config: &EngineConfig,
        map: &GeoSemMap,
    ) -> FrameFacts {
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
    let frontier = map.frontier(src.params.clearance);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::{Detection, FreeSpace};
    use geosem_knowledge::Value;

    const EPS: f64 = 1e-9;

    fn sized(class: &str, dims: [f64; 3]) -> Vec<Value> {
        let mut row = vec![Value::Name(class.into())];
        row.extend(dims.iter().map(|&d| Value::Number(d)));
        row
    }

    fn builder(config: &EngineConfig) -> FactBuilder {
        let mut rows = KnowledgeRows::new();
        rows.insert(
            "object_size".into(),
            vec![
                sized("Cup", [0.1, 0.1, 0.1]),
                sized("Table", [1.2, 0.75, 0.8]),
            ],
        );
        FactBuilder::new(config, rows)
    }

    fn seen(class: &str, confidence: f32, bbox: BBox) -> Detection {
        Detection {
            class: class.into(),
            confidence,
            bbox,
        }
    }

    fn observe(detections: Vec<Detection>, free: Vec<f32>) -> Observation {
        Observation {
            time: 0.0,
            image_size: (300, 200),
            detections,
            free_space: FreeSpace { per_area: free },
        }
    }

    #[test]
    fn boxes_are_placed_in_their_area_and_non_finite_confidences_dropped() {
        let config = EngineConfig::default();
        let map = GeoSemMap::new(config.headings(), config.step_m);
        let obs = observe(
            vec![
                seen("Cup", 0.8, BBox::new(20.0, 50.0, 40.0, 70.0)),
                seen("Cup", f32::NAN, BBox::new(140.0, 50.0, 160.0, 70.0)),
                seen("Table", f32::INFINITY, BBox::new(140.0, 50.0, 160.0, 70.0)),
                seen("Table", 1.5, BBox::new(220.0, 0.0, 280.0, 70.0)),
            ],
            vec![1.0, 2.0, 3.0],
        );
        let frame = builder(&config).frame(&obs, &config, &map);
        let placed: Vec<(&str, &str, f64)> = frame
            .detections
            .iter()
            .map(|d| (d.class.as_str(), d.area.as_str(), d.confidence))
            .collect();
        assert_eq!(
            placed,
            vec![("Cup", "left", 0.8f32 as f64), ("Table", "right", 1.0)]
        );
        assert_eq!(frame.boxes.len(), 2);
        assert!((frame.detections[0].x.unwrap() - 0.1).abs() < 1e-6);
        assert!(!frame.detections[0].at_top);
        assert!(
            frame.detections[1].at_top,
            "a box at y0 = 0 touches the top"
        );
        assert!(frame.detections[0].distance.is_some(), "Cup has a size");
        assert_eq!(frame.objects()[1], ("Table".to_string(), 1.0));
    }

    #[test]
    fn free_space_per_area_reads_nan_as_none_and_missing_as_open() {
        let config = EngineConfig::default();
        let map = GeoSemMap::new(config.headings(), config.step_m);
        let frame = builder(&config).frame(&observe(vec![], vec![f32::NAN, -1.0]), &config, &map);
        assert_eq!(frame.free["left"], 0.0);
        assert_eq!(frame.free["middle"], 0.0);
        assert_eq!(frame.free["right"], f64::INFINITY);
        assert_eq!(frame.free_ahead(), 0.0);
    }

    #[test]
    fn a_box_cut_at_the_top_reads_its_width_and_one_cut_at_a_side_its_height() {
        let image = (320, 240);
        let size = [0.5, 0.25];
        // 40 x 80 pixels, focal length 100 pixels.
        let whole = BBox::new(100.0, 10.0, 140.0, 90.0);
        let cut_top = BBox::new(100.0, 0.0, 140.0, 80.0);
        let cut_side = BBox::new(0.0, 10.0, 40.0, 90.0);
        let d = |b: &BBox| box_distance(b, image, size, 100.0).unwrap();
        assert!((d(&whole) - 100.0 * 0.5 / 80.0).abs() < EPS);
        assert!((d(&cut_top) - 100.0 * 0.5 / 40.0).abs() < EPS);
        assert!((d(&cut_side) - 100.0 * 0.25 / 80.0).abs() < EPS);
        let flat = BBox::new(100.0, 10.0, 100.0, 10.0);
        assert_eq!(box_distance(&flat, image, size, 100.0), None);
    }

    #[test]
    fn sizes_that_are_not_three_positive_numbers_give_no_distance() {
        let config = EngineConfig::default();
        let mut rows = KnowledgeRows::new();
        rows.insert(
            "object_size".into(),
            vec![
                sized("Cup", [0.1, 0.1, 0.1]),
                sized("Flat", [0.1, 0.0, 0.1]),
                sized("Odd", [f64::NAN, 0.1, 0.1]),
                vec![Value::Name("Short".into()), Value::Number(0.1)],
            ],
        );
        let facts = FactBuilder::new(&config, rows);
        let mut classes: Vec<&String> = facts.sizes().keys().collect();
        classes.sort();
        assert_eq!(classes, vec!["Cup"]);
        assert_eq!(facts.sizes()["Cup"], config.apparent_size(0.1, 0.1, 0.1));
    }

    #[test]
    fn classes_in_reads_the_first_column_and_new_rows_replace_the_sizes() {
        let config = EngineConfig::default();
        let mut facts = builder(&config);
        assert!(facts.sizes().contains_key("Table"));
        let mut rows = KnowledgeRows::new();
        rows.insert(
            "target_class".into(),
            vec![vec![Value::Name("Cup".into())], vec![Value::Number(1.0)]],
        );
        facts.set_rows(&config, rows);
        assert_eq!(facts.classes_in("target_class"), vec!["Cup"]);
        assert!(facts.classes_in("passage_class").is_empty());
        assert!(facts.sizes().is_empty(), "the sizes follow the rows");
    }
}
