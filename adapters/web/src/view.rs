//! The step record stream of the viewer: what any episode source (the
//! simulator, the ROS node) tells the page about one episode, and the
//! [`Hub`] that keeps it and wakes the streams waiting for more.
//!
//! An episode is a header ([`EpisodeHeader`]), one [`ViewStep`] with its
//! ego-view frame per decision, and an end ([`EpisodeEnd`]). A source calls
//! [`Hub::begin`], [`Hub::push`] for every step, and [`Hub::finish`]; a
//! later `begin` starts the next episode (the page reloads it).

use geosem_engine::{Action, Decision, Detection, Outcome, RgbImage};
use geosem_sim::MapTransform;
use serde::Serialize;
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// What the page needs before the first step.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EpisodeHeader {
    /// Where the episode runs: `sim` or `ros`.
    pub source: String,
    pub world: Option<String>,
    pub target: String,
    /// Ego-view size in pixels.
    pub image: [u32; 2],
    /// Start pose (x, y metres, yaw radians) in the frame of the steps' poses.
    pub start: [f32; 3],
    pub max_steps: Option<u32>,
    /// Where world points land on the backdrop picture, when there is one
    /// (a simulated world's map; a robot has none).
    pub map: Option<MapTransform>,
}

/// A detection box in ego-view pixels.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct BoxView {
    pub class: String,
    pub confidence: f32,
    pub x0: f32,
    pub y0: f32,
    pub x1: f32,
    pub y1: f32,
}

/// A detection as the rules saw it: its area and relation to the target.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FactView {
    pub class: String,
    pub confidence: f64,
    pub area: String,
    /// The relation probability RP to the target.
    pub rp: f64,
}

/// A candidate action that lost.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RunnerUp {
    pub rule: String,
    pub action: String,
    pub priority: i64,
    pub score: f64,
    pub because: String,
}

/// The zone the robot believes it is in and P(target in it).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ZoneView {
    pub zone: String,
    pub p: f64,
}

/// One decision as the viewer shows it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ViewStep {
    pub step: u32,
    pub action: String,
    /// `moved`, `blocked`, or `None` for a stop.
    pub outcome: Option<String>,
    pub rule: String,
    pub priority: i64,
    pub because: String,
    /// The plan the action belongs to (`bypass`, `backtrack`), if any.
    pub plan: Option<String>,
    pub facts: Vec<FactView>,
    pub boxes: Vec<BoxView>,
    pub runners_up: Vec<RunnerUp>,
    pub zone: Option<ZoneView>,
    /// Pose where the decision was taken (x, y metres, yaw radians), and
    /// the landmark score of that place: the GeoSem map's cell there.
    pub at: [f32; 3],
    pub landmark: f64,
    /// Pose after the action.
    pub pose: [f32; 3],
    /// Simulated (or robot) seconds since the start, after the action.
    pub time: f64,
}

impl ViewStep {
    /// A step from the engine's decision. `at` is the pose the decision was
    /// taken at and `pose` the pose after the action, both in the header's
    /// frame; `detections` are the frame's boxes.
    pub fn from_decision(
        step: u32,
        decision: &Decision,
        detections: &[Detection],
        outcome: Option<Outcome>,
        at: [f32; 3],
        pose: [f32; 3],
        time: f64,
    ) -> ViewStep {
        let w = &decision.why;
        ViewStep {
            step,
            action: decision.action.name().to_string(),
            outcome: outcome.map(|o| {
                match o {
                    Outcome::Blocked => "blocked",
                    _ => "moved",
                }
                .to_string()
            }),
            rule: decision.rule.clone(),
            priority: w.priority,
            because: w.because.clone(),
            plan: w.plan.clone(),
            facts: w
                .detections
                .iter()
                .map(|d| FactView {
                    class: d.class.clone(),
                    confidence: d.confidence,
                    area: d.area.clone(),
                    rp: d.rp,
                })
                .collect(),
            boxes: detections
                .iter()
                .map(|d| BoxView {
                    class: d.class.clone(),
                    confidence: d.confidence,
                    x0: d.bbox.x0,
                    y0: d.bbox.y0,
                    x1: d.bbox.x1,
                    y1: d.bbox.y1,
                })
                .collect(),
            runners_up: w
                .runners_up
                .iter()
                .map(|c| RunnerUp {
                    rule: c.rule.clone(),
                    action: c.action.clone(),
                    priority: c.priority,
                    score: c.score,
                    because: c.because.clone(),
                })
                .collect(),
            zone: w.zone.as_ref().map(|z| ZoneView {
                zone: z.zone.clone(),
                p: z.p,
            }),
            at,
            landmark: w.landmark,
            pose,
            time,
        }
    }

    /// Whether this step ended the episode by itself.
    pub fn is_stop(&self) -> bool {
        Action::from_name(&self.action).is_some_and(|a| a.is_stop())
    }
}

/// How the episode ended.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct EpisodeEnd {
    /// The robot declared the target found.
    pub declared_found: bool,
    /// Ground truth agreed (simulator only).
    pub success: Option<bool>,
    pub steps: u32,
    pub spl: Option<f64>,
    pub time: f64,
    /// One line for people: `FOUND`, `step limit reached`, ...
    pub verdict: String,
}

/// Everything the hub holds about the current episode.
#[derive(Debug, Default)]
pub(crate) struct State {
    /// Counts episodes begun: a stream seeing it change starts over.
    pub generation: u64,
    /// Counts every change: what a waiting stream waits for.
    pub version: u64,
    pub header: Option<EpisodeHeader>,
    pub backdrop: Option<Arc<Vec<u8>>>,
    pub steps: Vec<ViewStep>,
    /// PNG of each step's ego view, in step order.
    pub frames: Vec<Arc<Vec<u8>>>,
    pub end: Option<EpisodeEnd>,
}

/// The shared record of the episode being watched. Cheap to clone; every
/// clone is the same hub.
#[derive(Clone, Default)]
pub struct Hub {
    inner: Arc<(Mutex<State>, Condvar)>,
}

impl Hub {
    pub fn new() -> Hub {
        Hub::default()
    }

    fn change(&self, f: impl FnOnce(&mut State)) {
        let (lock, cvar) = &*self.inner;
        let mut s = lock.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut s);
        s.version += 1;
        cvar.notify_all();
    }

    /// Starts a new episode (dropping the previous one) with an optional
    /// backdrop picture that [`EpisodeHeader::map`] describes.
    pub fn begin(&self, header: EpisodeHeader, backdrop: Option<&RgbImage>) {
        let png = backdrop.map(|b| Arc::new(crate::png_bytes(b)));
        self.change(|s| {
            s.generation += 1;
            s.header = Some(header);
            s.backdrop = png;
            s.steps.clear();
            s.frames.clear();
            s.end = None;
        });
    }

    /// Adds a step and the ego view it was decided on.
    pub fn push(&self, step: ViewStep, frame: &RgbImage) {
        let png = Arc::new(crate::png_bytes(frame));
        self.change(|s| {
            s.steps.push(step);
            s.frames.push(png);
        });
    }

    /// Marks the episode finished; the page turns into a replay.
    pub fn finish(&self, end: EpisodeEnd) {
        self.change(|s| s.end = Some(end));
    }

    /// Runs `f` on the state.
    pub(crate) fn read<R>(&self, f: impl FnOnce(&State) -> R) -> R {
        let s = self.inner.0.lock().unwrap_or_else(|e| e.into_inner());
        f(&s)
    }

    /// Waits until the state's version passes `seen` or `timeout` passes;
    /// returns the version then.
    pub(crate) fn wait_past(&self, seen: u64, timeout: Duration) -> u64 {
        let (lock, cvar) = &*self.inner;
        let s = lock.lock().unwrap_or_else(|e| e.into_inner());
        let (s, _) = cvar
            .wait_timeout_while(s, timeout, |s| s.version <= seen)
            .unwrap_or_else(|e| e.into_inner());
        s.version
    }

    /// Steps pushed so far in the current episode.
    pub fn len(&self) -> usize {
        self.read(|s| s.steps.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the current episode has finished.
    pub fn is_finished(&self) -> bool {
        self.read(|s| s.end.is_some())
    }
}
