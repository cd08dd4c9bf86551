//! [`GeosemNode`]: the ROS 2 node.
//!
//! | interface | type | |
//! |---|---|---|
//! | `camera_topic` (`/camera/image_raw`) | `sensor_msgs/Image` | subscribed; `rgb8` / `bgr8` |
//! | `cmd_vel_topic` (`/cmd_vel`) | `geometry_msgs/Twist` | published: timed command per action, then zero |
//! | `map_topic` (`/geosem/map`) | `visualization_msgs/MarkerArray` | published after each decision (latched) |
//! | `status_topic` (`/geosem/status`) | `std_msgs/String` (JSON) | published after each decision (latched) |
//! | `outcome_topic` (`/geosem/outcome`) | `std_msgs/String` | subscribed: `moved` / `blocked` from the base (awaited after each action when `outcome_timeout_s > 0`; optional) |
//! | `odom_topic` (`/odom`) | `nav_msgs/Odometry` | subscribed: once it arrives, each step ends when the odometry measures it; no progress for `odom_timeout_s` is a blocked step |
//! | `diagnostics_topic` (`/diagnostics`) | `diagnostic_msgs/DiagnosticArray` | published after each decision and on a camera warning: frames received / used / dropped / bad, decision and detector latency |
//! | `tf_topic` (`/tf`) | `tf2_msgs/TFMessage` | published: `map_frame` (`geosem_map`, the robot's pose at the goal's start) -> `odom_frame` (`odom`) |
//! | `action_name` (`/find_object`) | `geosem_interfaces/action/FindObject` | action server |
//!
//! Threads: the ROS entities live in one async task set (`smol`), with the
//! spinner spawned on smol's executor; the brain and the timed motions run
//! on a control thread, so a slow decision never stalls the image reader.
//! The frame filter between them (the engine's [`FrameFilter`], dropping
//! while busy) keeps only the newest frame and drops (and counts) frames
//! that arrive while a decision and its motion run. After a
//! motion the control thread waits for the base's outcome report (when
//! `outcome_timeout_s > 0`) and `settle_s`; only a frame that arrives after
//! that is used, so each decision sees the view after the last action.
//!
//! Shutdown (the shutdown future resolves, e.g. on Ctrl-C): the control
//! thread sends a zero twist and ends, then the spinner is stopped and
//! publishers, subscriptions, the action server, the node and the context
//! are dropped, in that order.

use crate::brain::{Brain, BrainDecision, BrainFactory};
use crate::dds::{self, advertise, dds_err, subscribe, Network, RosError};
use crate::image as img;
use crate::markers::map_markers;
use crate::motion::{MotionProfile, Planar};
use crate::msg::{
    self, DiagnosticArray, DiagnosticStatus, FindObjectFeedback, FindObjectGoal, FindObjectResult,
    Image, KeyValue, MarkerArray, Odometry, StringMsg, TFMessage, TransformStamped, Twist,
};
use crate::observer::GoalObserver;
use crate::params::{NodeParams, Reliability};
use crate::stats::{NodeStats, StatsSnapshot};
use futures::stream::{FuturesUnordered, StreamExt};
use futures::FutureExt;
use geosem_engine::{Action, Outcome, RgbImage, StopReason};
use geosem_engine::{FrameFilter, Offered};
use log::{debug, error, info, warn};
use ros2_client::action::{
    ActionServerQosPolicies, AsyncActionServer, ExecutingGoalHandle, GoalEndStatus,
};
use ros2_client::{Context, Node, NodeName, NodeOptions, Publisher, ServiceMapping, Subscription};
use std::future::Future;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

type Server = AsyncActionServer<FindObjectGoal, FindObjectResult, FindObjectFeedback>;

/// The geosem ROS 2 node. Build it with [`GeosemNode::new`], then
/// [`GeosemNode::run`] it until a shutdown future resolves.
pub struct GeosemNode {
    params: NodeParams,
    profile: MotionProfile,
    stats: Arc<NodeStats>,
    brains: BrainFactory,
    /// [`GeosemNode::with_observer`]: the browser viewer, for example.
    observer: Option<Box<dyn GoalObserver>>,
    // ROS entities; dropped in this order after the spinner stops.
    pubs: Pubs,
    image_sub: Subscription<Image>,
    outcome_sub: Subscription<StringMsg>,
    odom_sub: Option<Subscription<Odometry>>,
    server: Server,
    node: Node,
    context: Context,
}

/// The publishers the control thread owns while the node runs.
struct Pubs {
    cmd_vel: Publisher<Twist>,
    tf: Publisher<TFMessage>,
    diagnostics: Publisher<DiagnosticArray>,
    map: Publisher<MarkerArray>,
    status: Publisher<StringMsg>,
}

impl GeosemNode {
    /// Join the DDS domain (`ROS_DOMAIN_ID`, loopback-only per the
    /// parameters and environment) and create the node's topics and action.
    pub fn new(params: NodeParams, brains: BrainFactory) -> Result<GeosemNode, RosError> {
        let network = Network::from_env(params.loopback_only)?;
        Self::with_network(params, network, brains)
    }

    /// As [`GeosemNode::new`] with the network given explicitly.
    pub fn with_network(
        params: NodeParams,
        network: Network,
        brains: BrainFactory,
    ) -> Result<GeosemNode, RosError> {
        let profile = MotionProfile::new(
            params.linear_speed,
            params.angular_speed,
            params.step_m,
            params.rotation_step,
        )?;
        for (name, v) in [
            ("settle_s", params.settle_s),
            ("outcome_timeout_s", params.outcome_timeout_s),
            ("odom_timeout_s", params.odom_timeout_s),
            ("camera_timeout_s", params.camera_timeout_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(RosError::Other(format!("{name} must be >= 0 (got {v})")));
            }
        }
        let context = network.context()?;
        let mut node = context
            .new_node(
                NodeName::new("/", "geosem").map_err(dds_err)?,
                NodeOptions::new().enable_rosout(true),
            )
            .map_err(dds_err)?;
        let image_qos = match params.image_reliability {
            Reliability::Reliable => dds::reliable(1),
            Reliability::BestEffort => dds::best_effort(1),
        };
        let image_sub = subscribe::<Image>(
            &mut node,
            &params.camera_topic,
            msg::types::image(),
            &image_qos,
        )?;
        let outcome_sub = subscribe::<StringMsg>(
            &mut node,
            &params.outcome_topic,
            msg::types::string(),
            &dds::reliable(10),
        )?;
        let odom_sub = if params.odom_topic.is_empty() {
            None
        } else {
            Some(subscribe::<Odometry>(
                &mut node,
                &params.odom_topic,
                msg::types::odometry(),
                &dds::best_effort(10),
            )?)
        };
        let tf = advertise::<TFMessage>(
            &mut node,
            &params.tf_topic,
            msg::types::tf(),
            &dds::reliable(100),
        )?;
        let diagnostics = advertise::<DiagnosticArray>(
            &mut node,
            &params.diagnostics_topic,
            msg::types::diagnostics(),
            &dds::reliable(10),
        )?;
        let cmd_vel = advertise::<Twist>(
            &mut node,
            &params.cmd_vel_topic,
            msg::types::twist(),
            &dds::reliable(10),
        )?;
        let map = advertise::<MarkerArray>(
            &mut node,
            &params.map_topic,
            msg::types::marker_array(),
            &dds::latched(),
        )?;
        let status = advertise::<StringMsg>(
            &mut node,
            &params.status_topic,
            msg::types::string(),
            &dds::latched(),
        )?;
        let q = dds::action_qos();
        let server = AsyncActionServer::new(
            node.create_action_server::<FindObjectGoal, FindObjectResult, FindObjectFeedback>(
                ServiceMapping::Enhanced,
                &dds::name(&params.action_name)?,
                &msg::types::find_object(),
                ActionServerQosPolicies {
                    goal_service: q.clone(),
                    result_service: q.clone(),
                    cancel_service: q.clone(),
                    feedback_publisher: q,
                    status_publisher: dds::latched(),
                },
            )
            .map_err(dds_err)?,
        );
        info!(
            "geosem node: domain {}, {}, camera {}, cmd_vel {}, action {}",
            network.domain_id,
            if network.loopback_only {
                "loopback only"
            } else {
                "all interfaces"
            },
            params.camera_topic,
            params.cmd_vel_topic,
            params.action_name
        );
        Ok(GeosemNode {
            params,
            profile,
            stats: Arc::new(NodeStats::default()),
            brains,
            observer: None,
            pubs: Pubs {
                cmd_vel,
                tf,
                diagnostics,
                map,
                status,
            },
            image_sub,
            outcome_sub,
            odom_sub,
            server,
            node,
            context,
        })
    }

    /// Tell `observer` about every goal: its start, each decision (with the
    /// frame), its end. The browser viewer of `serve_port` is one
    /// (geosem-ros-sim's `WebViewer`); without one the node serves nothing.
    pub fn with_observer(mut self, observer: Box<dyn GoalObserver>) -> GeosemNode {
        self.observer = Some(observer);
        self
    }

    /// The node's counters (live; keep the `Arc` to read them after `run`).
    pub fn stats(&self) -> Arc<NodeStats> {
        Arc::clone(&self.stats)
    }

    /// Run until `shutdown` resolves; then stop the base and shut down in
    /// order. Blocks the calling thread.
    pub fn run(self, shutdown: impl Future<Output = ()>) -> Result<StatsSnapshot, RosError> {
        let GeosemNode {
            params,
            profile,
            stats,
            brains,
            observer,
            pubs,
            image_sub,
            outcome_sub,
            odom_sub,
            server,
            mut node,
            context,
        } = self;
        // The classes a goal may name: the brains reason with the embedded
        // knowledge, so a class it lacks is refused before anything moves.
        let known = geosem_engine::Knowledge::embedded()
            .and_then(|k| k.object_classes())
            .map_err(|e| RosError::Knowledge(Box::new(e)))?;
        if let Some(why) = (!params.target.is_empty())
            .then(|| goal_refusal(&params.target, false, &known))
            .flatten()
        {
            return Err(RosError::Other(format!("target: {why}")));
        }
        let spinner = node.spinner().map_err(dds_err)?;
        let spin_task = smol::spawn(spinner.spin());
        let shared = Arc::new(Shared::new());
        if !params.target.is_empty() {
            info!("starting at once: target {}", params.target);
            shared.start(0, params.target.clone());
        }
        let (tx, rx) = smol::channel::unbounded::<GoalEvent>();
        if params.serve_port != 0 && observer.is_none() {
            warn!(
                "serve_port {} is set, but this node has no viewer to serve (the geosem binary wires one)",
                params.serve_port
            );
        }
        let control = {
            let shared = Arc::clone(&shared);
            let stats = Arc::clone(&stats);
            let params = params.clone();
            std::thread::Builder::new()
                .name("geosem-control".into())
                .spawn(move || {
                    let mut c = Control {
                        warning: None,
                        latency: Latency::default(),
                        shared,
                        stats,
                        params,
                        profile,
                        brains,
                        pubs,
                        events: tx,
                        goal: None,
                        observer,
                    };
                    c.run();
                    c.pubs
                })
                .map_err(RosError::Thread)?
        };

        smol::block_on(async {
            let images = image_loop(&image_sub, &shared, &stats).fuse();
            let outcomes = outcome_loop(&outcome_sub, &shared).fuse();
            let odom = async {
                match &odom_sub {
                    Some(sub) => odom_loop(sub, &shared).await,
                    None => futures::future::pending::<()>().await,
                }
            }
            .fuse();
            let goals = goal_loop(&server, &shared, rx, &known).fuse();
            let shutdown = shutdown.fuse();
            futures::pin_mut!(images, outcomes, odom, goals, shutdown);
            futures::select! {
                _ = shutdown => info!("shutting down"),
                _ = images => warn!("image subscription ended"),
                _ = outcomes => warn!("outcome subscription ended"),
                _ = odom => warn!("odometry subscription ended"),
                _ = goals => warn!("action server loop ended"),
            }
        });

        shared.shutdown();
        let pubs = control.join().map_err(|_| RosError::ControlThread);
        node.stop_spinner();
        smol::block_on(async {
            let _ = smol::future::FutureExt::or(spin_task, async {
                smol::Timer::after(Duration::from_secs(2)).await;
                Ok(())
            })
            .await;
        });
        let snapshot = stats.snapshot();
        drop(pubs);
        drop(image_sub);
        drop(outcome_sub);
        drop(odom_sub);
        drop(server);
        drop(node);
        drop(context);
        info!("stopped: {snapshot:?}");
        Ok(snapshot)
    }
}

/// What the control thread tells the action server side.
enum GoalEvent {
    Feedback {
        seq: u64,
        feedback: FindObjectFeedback,
    },
    Done {
        seq: u64,
        status: GoalEndStatus,
        result: FindObjectResult,
    },
}

/// The frame filter and the commands between the ROS side and the control
/// thread.
struct Shared {
    m: Mutex<State>,
    cv: Condvar,
}

#[derive(Default)]
struct State {
    /// The newest usable frame and when it arrived; busy while a decision
    /// or its motion runs, and what arrives meanwhile is dropped.
    frames: FrameFilter<(RgbImage, Instant)>,
    /// A goal is being pursued.
    active: bool,
    start: Option<(u64, String)>,
    cancel: Option<u64>,
    shutdown: bool,
    /// The base's last report (`moved` / `blocked`).
    outcome: Option<Outcome>,
    /// The newest odometry pose.
    odom: Option<Planar>,
    /// When the last image message (good or bad) came.
    last_image: Option<Instant>,
}

impl Shared {
    fn new() -> Shared {
        Shared {
            m: Mutex::new(State {
                frames: FrameFilter::dropping_while_busy(),
                ..State::default()
            }),
            cv: Condvar::new(),
        }
    }
    fn lock(&self) -> MutexGuard<'_, State> {
        self.m.lock().unwrap_or_else(|p| p.into_inner())
    }
    fn start(&self, seq: u64, target: String) {
        let mut s = self.lock();
        s.start = Some((seq, target));
        s.active = true;
        s.frames.clear();
        self.cv.notify_all();
    }
    fn cancel(&self, seq: u64) {
        self.lock().cancel = Some(seq);
        self.cv.notify_all();
    }
    fn shutdown(&self) {
        self.lock().shutdown = true;
        self.cv.notify_all();
    }
}

/// Check and filter one image message (called for every sample).
fn on_image(shared: &Shared, stats: &NodeStats, msg: &Image) {
    NodeStats::inc(&stats.frames_received);
    shared.lock().last_image = Some(Instant::now());
    if let Err(e) = img::check(msg) {
        NodeStats::inc(&stats.bad_messages);
        let n = stats
            .bad_messages
            .load(std::sync::atomic::Ordering::Relaxed);
        if n <= 10 || n.is_power_of_two() {
            warn!("dropped image message ({n} so far): {e}");
        }
        return;
    }
    {
        let s = shared.lock();
        if !s.active {
            NodeStats::inc(&stats.frames_idle);
            return;
        }
        if s.frames.is_busy() {
            NodeStats::inc(&stats.frames_dropped_busy);
            return;
        }
    }
    let arrived = Instant::now();
    let image = match img::to_rgb(msg) {
        Ok(i) => i,
        Err(e) => {
            NodeStats::inc(&stats.bad_messages);
            warn!("dropped image message: {e}");
            return;
        }
    };
    let mut s = shared.lock();
    if !s.active {
        NodeStats::inc(&stats.frames_dropped_busy);
        return;
    }
    match s.frames.offer((image, arrived)) {
        Offered::DroppedBusy => {
            NodeStats::inc(&stats.frames_dropped_busy);
            return;
        }
        Offered::Superseded => NodeStats::inc(&stats.frames_superseded),
        Offered::Waiting => {}
    }
    shared.cv.notify_all();
}

async fn image_loop(sub: &Subscription<Image>, shared: &Shared, stats: &NodeStats) {
    let stream = sub.async_stream();
    futures::pin_mut!(stream);
    while let Some(r) = stream.next().await {
        match r {
            Ok((m, _info)) => on_image(shared, stats, &m),
            Err(e) => {
                // A sample that does not deserialize as sensor_msgs/Image.
                NodeStats::inc(&stats.frames_received);
                NodeStats::inc(&stats.bad_messages);
                shared.lock().last_image = Some(Instant::now());
                warn!("dropped undecodable image sample: {e:?}");
            }
        }
    }
}

async fn odom_loop(sub: &Subscription<Odometry>, shared: &Shared) {
    let stream = sub.async_stream();
    futures::pin_mut!(stream);
    while let Some(r) = stream.next().await {
        match r {
            Ok((m, _)) => {
                let (x, y, yaw) = m.planar_pose();
                if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
                    warn!("ignored odometry with a non-finite pose");
                    continue;
                }
                shared.lock().odom = Some(Planar { x, y, yaw });
                shared.cv.notify_all();
            }
            Err(e) => warn!("dropped odometry sample: {e:?}"),
        }
    }
}

async fn outcome_loop(sub: &Subscription<StringMsg>, shared: &Shared) {
    let stream = sub.async_stream();
    futures::pin_mut!(stream);
    while let Some(r) = stream.next().await {
        match r {
            Ok((m, _)) => {
                let o = match m.data.trim() {
                    "moved" => Outcome::Moved,
                    "blocked" => Outcome::Blocked,
                    other => {
                        warn!("ignored outcome report {other:?} (want moved or blocked)");
                        continue;
                    }
                };
                shared.lock().outcome = Some(o);
                shared.cv.notify_all();
            }
            Err(e) => warn!("dropped outcome sample: {e:?}"),
        }
    }
}

/// Why a `find_object` goal for `target` is rejected, `None` to accept it:
/// another goal is `running`, the class is empty, or `known` (the object
/// classes of the knowledge) lacks it; then the reason names the nearest
/// known classes ("did you mean Cup?").
pub(crate) fn goal_refusal(
    target: &str,
    running: bool,
    known: &std::collections::HashSet<String>,
) -> Option<String> {
    let target = target.trim();
    if running {
        return Some("a goal is running (cancel it first)".into());
    }
    if target.is_empty() {
        return Some("empty target_class".into());
    }
    geosem_knowledge::classes::check_in(target, known, "object class")
        .err()
        .map(|e| e.to_string())
}

/// The `find_object` action server: one goal at a time; a goal that comes
/// while another runs is rejected (cancel the first), and so is one for a
/// class the knowledge does not know.
async fn goal_loop(
    server: &Server,
    shared: &Shared,
    events: smol::channel::Receiver<GoalEvent>,
    known: &std::collections::HashSet<String>,
) {
    let mut seq = 0u64;
    let mut active: Option<(u64, ExecutingGoalHandle<FindObjectGoal>)> = None;
    let mut results = FuturesUnordered::new();
    loop {
        futures::select! {
            g = server.receive_new_goal().fuse() => match g {
                Ok(handle) => {
                    let target = server.get_new_goal(handle.clone()).map(|g| g.target_class).unwrap_or_default();
                    if let Some(why) = goal_refusal(&target, active.is_some(), known) {
                        warn!("rejected goal {target:?}: {why}");
                        if let Err(e) = server.reject_goal(handle).await {
                            warn!("cannot reject goal: {e:?}");
                        }
                        continue;
                    }
                    let exec = match server.accept_goal(handle).await {
                        Ok(acc) => server.start_executing_goal(acc).await,
                        Err(e) => Err(e),
                    };
                    match exec {
                        Ok(h) => {
                            seq += 1;
                            info!("goal {seq}: find {target}");
                            active = Some((seq, h));
                            shared.start(seq, target.trim().to_string());
                        }
                        Err(e) => warn!("cannot accept goal: {e:?}"),
                    }
                }
                Err(e) => warn!("bad goal request: {e:?}"),
            },
            c = server.receive_cancel_request().fuse() => match c {
                Ok(ch) => {
                    let ids: Vec<_> = active.iter().filter(|(_, h)| ch.contains_goal(&h.goal_id())).map(|(_, h)| h.goal_id()).collect();
                    if let Err(e) = server.respond_to_cancel_requests(&ch, ids.iter().copied()).await {
                        warn!("cannot answer cancel request: {e:?}");
                    }
                    if let (false, Some((s, _))) = (ids.is_empty(), &active) {
                        info!("goal {s}: cancel requested");
                        shared.cancel(*s);
                    }
                }
                Err(e) => warn!("bad cancel request: {e:?}"),
            },
            ev = events.recv().fuse() => match ev {
                Ok(GoalEvent::Feedback { seq: s, feedback }) => {
                    if let Some((a, h)) = &active {
                        if *a == s {
                            if let Err(e) = server.publish_feedback(h.clone(), feedback).await {
                                warn!("cannot publish feedback: {e:?}");
                            }
                        }
                    }
                }
                Ok(GoalEvent::Done { seq: s, status, result }) => {
                    if let Some((a, h)) = active.clone() {
                        if a == s {
                            active = None;
                            info!("goal {s}: {status:?}, {result:?}");
                            results.push(async move {
                                let r = smol::future::FutureExt::or(server.send_result_response(h, status, result), async {
                                    smol::Timer::after(Duration::from_secs(60)).await;
                                    Err(ros2_client::action::GoalError::NoSuchGoal)
                                }).await;
                                if let Err(e) = r {
                                    warn!("goal {s}: result not delivered: {e:?}");
                                }
                            });
                        }
                    }
                }
                Err(_) => break,
            },
            _ = results.select_next_some() => {},
        }
    }
}

/// The control thread: brain, timed motions, feedback.
struct Control {
    shared: Arc<Shared>,
    stats: Arc<NodeStats>,
    params: NodeParams,
    profile: MotionProfile,
    brains: BrainFactory,
    pubs: Pubs,
    events: smol::channel::Sender<GoalEvent>,
    goal: Option<Goal>,
    /// [`GeosemNode::with_observer`].
    observer: Option<Box<dyn GoalObserver>>,
    /// What is wrong now (no camera frames), for the status.
    warning: Option<String>,
    latency: Latency,
}

/// The last and the worst decision and detector latency, seconds.
#[derive(Debug, Clone, Copy, Default)]
struct Latency {
    decision: f64,
    decision_max: f64,
    detector: f64,
    detector_max: f64,
}

struct Goal {
    seq: u64,
    target: String,
    brain: Box<dyn Brain>,
    started: Instant,
    steps: u32,
    last: Option<BrainDecision>,
    outcome: Outcome,
    /// The odometry pose at the goal's start: the origin of `map_frame`.
    origin: Option<Planar>,
}

enum Wake {
    Shutdown,
    Start(u64, String),
    Cancel(u64),
    Frame(RgbImage, Instant),
}

impl Control {
    fn run(&mut self) {
        self.publish_status("idle");
        loop {
            match self.wait() {
                Wake::Shutdown => {
                    self.stop_base();
                    if self.goal.is_some() {
                        self.finish(GoalEndStatus::Aborted, false, "node shut down".into());
                    }
                    // ros2-client has no wait-for-acknowledgements: give the
                    // reliable writer a moment to deliver the final zero
                    // twist before the publisher is dropped.
                    std::thread::sleep(Duration::from_millis(100));
                    self.stop_base();
                    std::thread::sleep(Duration::from_millis(200));
                    return;
                }
                Wake::Start(seq, target) => {
                    if self.goal.is_some() {
                        self.finish(
                            GoalEndStatus::Aborted,
                            false,
                            "preempted by a new goal".into(),
                        );
                    }
                    self.begin(seq, target);
                }
                Wake::Cancel(seq) => {
                    if self.goal.as_ref().is_some_and(|g| g.seq == seq) {
                        self.stop_base();
                        self.finish(GoalEndStatus::Canceled, false, "canceled".into());
                    }
                }
                Wake::Frame(image, arrived) => {
                    self.step(&image, arrived);
                    // Nothing waits: the filter dropped what came meanwhile.
                    self.shared.lock().frames.done();
                }
            }
        }
    }

    /// Sleep until something to do. Takes the frame (the filter is busy
    /// until `done`).
    fn wait(&mut self) -> Wake {
        let shared = Arc::clone(&self.shared);
        let mut s = shared.lock();
        loop {
            if s.shutdown {
                return Wake::Shutdown;
            }
            if let Some(seq) = s.cancel.take() {
                return Wake::Cancel(seq);
            }
            if let Some((seq, target)) = s.start.take() {
                return Wake::Start(seq, target);
            }
            if self.goal.is_some() {
                if let Some((image, arrived)) = s.frames.take() {
                    if self.warning.take().is_some() {
                        info!("camera frames arrive again on {}", self.params.camera_topic);
                    }
                    return Wake::Frame(image, arrived);
                }
            }
            let Some(started) = self.goal.as_ref().map(|g| g.started) else {
                s = shared.cv.wait(s).unwrap_or_else(|p| p.into_inner());
                continue;
            };
            // A goal runs: say so when the camera is silent.
            let since = s.last_image.map_or(started, |t| t.max(started));
            let timeout = Duration::from_secs_f64(self.params.camera_timeout_s);
            let now = Instant::now();
            if now >= since + timeout {
                if self.warning.is_none() {
                    drop(s);
                    self.camera_silent(now - since);
                    s = shared.lock();
                }
                s = shared
                    .cv
                    .wait_timeout(s, Duration::from_millis(500))
                    .map(|(g, _)| g)
                    .unwrap_or_else(|p| p.into_inner().0);
            } else {
                s = shared
                    .cv
                    .wait_timeout(s, since + timeout - now)
                    .map(|(g, _)| g)
                    .unwrap_or_else(|p| p.into_inner().0);
            }
        }
    }

    /// The camera warning: in the log, on the status and the diagnostics,
    /// naming the topic and the QoS the node subscribes with.
    fn camera_silent(&mut self, silent: Duration) {
        let qos = match self.params.image_reliability {
            Reliability::Reliable => "reliable, keep last 1",
            Reliability::BestEffort => "best effort, keep last 1",
        };
        let hint = match self.params.image_reliability {
            Reliability::Reliable => {
                "; a camera publishing with SensorDataQoS (best effort) does not match: set image_reliability: best_effort"
            }
            Reliability::BestEffort => "",
        };
        let w = format!(
            "no camera frame for {:.1} s on {} (sensor_msgs/Image, subscribed {qos}){hint}",
            silent.as_secs_f64(),
            self.params.camera_topic
        );
        warn!("{w}");
        self.warning = Some(w);
        self.publish_status("waiting_for_camera");
        self.publish_diagnostics();
    }

    /// `/diagnostics`: the node's counters and latencies, WARN while the
    /// camera is silent.
    fn publish_diagnostics(&self) {
        let st = self.stats.snapshot();
        let kv = |k: &str, v: String| KeyValue {
            key: k.to_string(),
            value: v,
        };
        let l = self.latency;
        let status = DiagnosticStatus {
            level: if self.warning.is_some() {
                DiagnosticStatus::WARN
            } else {
                DiagnosticStatus::OK
            },
            name: "geosem: node".into(),
            message: self.warning.clone().unwrap_or_else(|| "ok".into()),
            hardware_id: self.params.camera_topic.clone(),
            values: vec![
                kv("frames_received", st.frames_received.to_string()),
                kv("frames_used", st.frames_used.to_string()),
                kv(
                    "frames_dropped",
                    (st.frames_dropped_busy + st.frames_superseded).to_string(),
                ),
                kv("frames_bad", st.bad_messages.to_string()),
                kv("decisions", st.decisions.to_string()),
                kv("decision_latency_ms", format!("{:.1}", l.decision * 1e3)),
                kv(
                    "decision_latency_max_ms",
                    format!("{:.1}", l.decision_max * 1e3),
                ),
                kv("detector_latency_ms", format!("{:.1}", l.detector * 1e3)),
                kv(
                    "detector_latency_max_ms",
                    format!("{:.1}", l.detector_max * 1e3),
                ),
                kv("steps_on_odometry", st.steps_on_odometry.to_string()),
                kv("steps_timed", st.steps_timed.to_string()),
                kv("steps_no_progress", st.steps_no_progress.to_string()),
            ],
        };
        if let Err(e) = self.pubs.diagnostics.publish(DiagnosticArray {
            header: msg::Header::now(""),
            status: vec![status],
        }) {
            warn!("cannot publish diagnostics: {e:?}");
        }
    }

    /// The robot's pose in `map_frame`: measured (odometry from the goal's
    /// origin) when there is odometry, else the brain's own.
    fn robot_pose(&self, goal: &Goal) -> msg::Pose {
        let odom = self.shared.lock().odom;
        let p = match (goal.origin, odom) {
            (Some(o), Some(at)) => {
                let r = o.relative(&at);
                Some((r.x, r.y, r.yaw))
            }
            _ => goal.brain.pose(),
        };
        p.map(|(x, y, yaw)| msg::Pose::planar(x, y, yaw))
            .unwrap_or_default()
    }

    /// The target's estimated pose in `map_frame`, if the brain has one.
    fn object_pose(goal: &Goal) -> Option<msg::Pose> {
        goal.brain
            .target_estimate()
            .map(|(x, y)| msg::Pose::planar(x, y, 0.0))
    }

    /// Sleep `d` unless a command comes (true: interrupted).
    fn sleep(&self, d: Duration) -> bool {
        let deadline = Instant::now() + d;
        let mut s = self.shared.lock();
        loop {
            if s.shutdown || s.cancel.is_some() || s.start.is_some() {
                return true;
            }
            let now = Instant::now();
            if now >= deadline {
                return false;
            }
            s = self
                .shared
                .cv
                .wait_timeout(s, deadline - now)
                .map(|(g, _)| g)
                .unwrap_or_else(|p| p.into_inner().0);
        }
    }

    fn begin(&mut self, seq: u64, target: String) {
        match (self.brains)(&target) {
            Ok(brain) => {
                if let Some(v) = &mut self.observer {
                    v.begin(&target, self.params.max_steps);
                }
                self.goal = Some(Goal {
                    seq,
                    target,
                    brain,
                    started: Instant::now(),
                    steps: 0,
                    last: None,
                    outcome: Outcome::Start,
                    origin: self.shared.lock().odom,
                });
                self.publish_tf();
                self.publish_status("navigating");
            }
            Err(e) => {
                error!("goal {seq}: cannot start: {e}");
                let _ = self.events.send_blocking(GoalEvent::Done {
                    seq,
                    status: GoalEndStatus::Aborted,
                    result: FindObjectResult {
                        found: false,
                        steps: 0,
                        time_s: 0.0,
                        reason: e.to_string(),
                        ..Default::default()
                    },
                });
                self.shared.lock().active = false;
            }
        }
    }

    fn step(&mut self, image: &RgbImage, arrived: Instant) {
        NodeStats::inc(&self.stats.frames_used);
        let Some(goal) = self.goal.as_mut() else {
            return;
        };
        let time = arrived
            .saturating_duration_since(goal.started)
            .as_secs_f64();
        let t0 = Instant::now();
        // The GeoSem map takes the measured pose when there is odometry.
        let odom = self.shared.lock().odom;
        let decided = match (goal.origin, odom) {
            (Some(o), Some(at)) => {
                let r = o.relative(&at);
                goal.brain
                    .on_frame_measured(image, time, goal.outcome, (r.x, r.y, r.yaw))
            }
            _ => goal.brain.on_frame(image, time, goal.outcome),
        };
        let took = t0.elapsed().as_secs_f64();
        let decision = match decided {
            Ok(d) => d,
            Err(e) => {
                error!("goal {}: {e}", goal.seq);
                self.stop_base();
                self.finish(GoalEndStatus::Aborted, false, e.to_string());
                return;
            }
        };
        NodeStats::inc(&self.stats.decisions);
        debug!("decision: {}", decision.explanation);
        let map = goal.brain.map();
        if let Some(v) = &mut self.observer {
            v.step(goal.steps + 1, &decision, goal.brain.as_ref(), image, time);
        }
        goal.last = Some(decision.clone());
        let l = &mut self.latency;
        l.decision = took;
        l.decision_max = l.decision_max.max(took);
        l.detector = decision.perception_s;
        l.detector_max = l.detector_max.max(decision.perception_s);
        let Some(goal) = self.goal.as_ref() else {
            return;
        };
        let object = Self::object_pose(goal);
        let feedback = FindObjectFeedback {
            action: decision.action.name().to_string(),
            rule: decision.rule.clone(),
            best_candidate: decision.best_candidate.clone(),
            steps: goal.steps,
            robot_pose: self.robot_pose(goal),
            object_pose: object.unwrap_or_default(),
            object_known: object.is_some(),
        };
        let seq = goal.seq;
        self.publish_diagnostics();
        let _ = self
            .events
            .send_blocking(GoalEvent::Feedback { seq, feedback });
        self.publish_tf();
        if let Some(map) = map {
            if let Err(e) = self
                .pubs
                .map
                .publish(map_markers(&map, &self.params.map_frame))
            {
                warn!("cannot publish the map: {e:?}");
            }
        }
        match self.profile.motion(decision.action) {
            None => {
                self.stop_base();
                let found = decision.action == Action::Stop(StopReason::Found);
                let status = if found {
                    GoalEndStatus::Succeeded
                } else {
                    GoalEndStatus::Aborted
                };
                self.finish(status, found, decision.explanation);
            }
            Some(motion) => {
                self.publish_status("navigating");
                let odom = {
                    let mut s = self.shared.lock();
                    s.outcome = None;
                    s.odom
                };
                let closed = match (odom, self.goal.as_mut()) {
                    (Some(at), Some(g)) => {
                        let origin = *g.origin.get_or_insert(at);
                        Some((at, origin))
                    }
                    _ => None,
                };
                let (measured, interrupted) = match closed {
                    Some((at, origin)) => {
                        let yaw = origin.relative(&at).yaw;
                        self.drive_on_odometry(decision.action, motion, at, yaw)
                    }
                    None => {
                        NodeStats::inc(&self.stats.steps_timed);
                        self.publish_twist(motion.twist);
                        (None, self.sleep(motion.duration))
                    }
                };
                self.stop_base();
                if let Some(g) = self.goal.as_mut() {
                    g.steps += 1;
                }
                if interrupted {
                    return;
                }
                let (reported, interrupted) = match measured {
                    // The odometry said how the step went; a report on the
                    // outcome topic is not awaited.
                    Some(o) => (Some(o), false),
                    None => self.await_outcome(),
                };
                let interrupted =
                    interrupted || self.sleep(Duration::from_secs_f64(self.params.settle_s));
                let reported = reported.or_else(|| self.shared.lock().outcome.take());
                let max = self.params.max_steps;
                if let Some(g) = self.goal.as_mut() {
                    g.outcome = reported.unwrap_or(Outcome::Moved);
                    if g.steps >= max && !interrupted {
                        let reason = format!("step limit {max} reached");
                        self.finish(GoalEndStatus::Aborted, false, reason);
                    }
                }
            }
        }
    }

    /// Drive `motion` until the odometry measures the step (moved), or no
    /// progress for `odom_timeout_s` or a `blocked` report (blocked). The
    /// twist is sent again every 100 ms, for bases that stop when
    /// `cmd_vel` goes quiet. Returns the outcome (`None` when interrupted)
    /// and whether a command interrupted it.
    fn drive_on_odometry(
        &self,
        action: Action,
        motion: crate::motion::Motion,
        start: Planar,
        yaw_from_origin: f64,
    ) -> (Option<Outcome>, bool) {
        let Some(target) = self.profile.target(action, yaw_from_origin) else {
            return (None, false);
        };
        // Close enough: a step within 2 % is the step.
        let done = target * 0.98;
        let min_progress = target * 0.02;
        let no_progress = Duration::from_secs_f64(self.params.odom_timeout_s);
        // However it goes, never more than this.
        let cap = motion.duration * 4 + no_progress;
        let t0 = Instant::now();
        let mut best = 0.0f64;
        let mut progressed_at = t0;
        let mut sent_at = t0;
        self.publish_twist(motion.twist);
        let mut s = self.shared.lock();
        loop {
            if s.shutdown || s.cancel.is_some() || s.start.is_some() {
                return (None, true);
            }
            if s.outcome == Some(Outcome::Blocked) {
                s.outcome = None;
                NodeStats::inc(&self.stats.steps_on_odometry);
                return (Some(Outcome::Blocked), false);
            }
            let now = Instant::now();
            let p = s
                .odom
                .and_then(|at| self.profile.progress(action, &start, &at))
                .unwrap_or(0.0);
            if p >= done {
                NodeStats::inc(&self.stats.steps_on_odometry);
                return (Some(Outcome::Moved), false);
            }
            if p > best + min_progress {
                best = p;
                progressed_at = now;
            }
            if now - progressed_at >= no_progress || now - t0 >= cap {
                NodeStats::inc(&self.stats.steps_on_odometry);
                NodeStats::inc(&self.stats.steps_no_progress);
                warn!(
                    "{action}: odometry shows {best:.3} of {target:.3} after {:.1} s: blocked",
                    (now - t0).as_secs_f64()
                );
                return (Some(Outcome::Blocked), false);
            }
            if now - sent_at >= Duration::from_millis(100) {
                drop(s);
                self.publish_twist(motion.twist);
                sent_at = now;
                s = self.shared.lock();
                continue;
            }
            s = self
                .shared
                .cv
                .wait_timeout(s, Duration::from_millis(10))
                .map(|(g, _)| g)
                .unwrap_or_else(|p| p.into_inner().0);
        }
    }

    /// `map_frame -> odom_frame` on `tf_topic`: the map's origin is the
    /// odometry pose at the goal's start (the identity before any odometry).
    fn publish_tf(&self) {
        let origin = self
            .goal
            .as_ref()
            .and_then(|g| g.origin)
            .unwrap_or_default();
        let inv = origin.inverse();
        let t = TransformStamped::planar(
            &self.params.map_frame,
            &self.params.odom_frame,
            inv.x,
            inv.y,
            inv.yaw,
        );
        if let Err(e) = self.pubs.tf.publish(TFMessage {
            transforms: vec![t],
        }) {
            warn!("cannot publish tf: {e:?}");
        }
    }

    /// With `outcome_timeout_s > 0`, wait for the base's report of the
    /// action just commanded (at most that long; a missing report counts as
    /// moved, with a warning). Returns the report and whether a command
    /// interrupted the wait.
    fn await_outcome(&self) -> (Option<Outcome>, bool) {
        let timeout = self.params.outcome_timeout_s;
        if timeout <= 0.0 {
            return (None, false);
        }
        let deadline = Instant::now() + Duration::from_secs_f64(timeout);
        let mut s = self.shared.lock();
        loop {
            if let Some(o) = s.outcome.take() {
                return (Some(o), false);
            }
            if s.shutdown || s.cancel.is_some() || s.start.is_some() {
                return (None, true);
            }
            let now = Instant::now();
            if now >= deadline {
                NodeStats::inc(&self.stats.outcomes_missed);
                warn!("no moved/blocked report from the base within {timeout} s; counting the action as moved");
                return (None, false);
            }
            s = self
                .shared
                .cv
                .wait_timeout(s, deadline - now)
                .map(|(g, _)| g)
                .unwrap_or_else(|p| p.into_inner().0);
        }
    }

    fn publish_twist(&self, t: Twist) {
        match self.pubs.cmd_vel.publish(t) {
            Ok(()) => NodeStats::inc(&self.stats.twists_published),
            Err(e) => warn!("cannot publish cmd_vel: {e:?}"),
        }
    }

    fn stop_base(&self) {
        self.publish_twist(Twist::ZERO);
    }

    fn finish(&mut self, status: GoalEndStatus, found: bool, reason: String) {
        let Some(goal) = self.goal.as_ref() else {
            return;
        };
        let object = Self::object_pose(goal);
        let robot_pose = self.robot_pose(goal);
        let Some(goal) = self.goal.take() else { return };
        let result = FindObjectResult {
            found,
            steps: goal.steps,
            time_s: goal.started.elapsed().as_secs_f64(),
            reason,
            robot_pose,
            object_pose: object.unwrap_or_default(),
            object_known: object.is_some(),
        };
        self.warning = None;
        info!(
            "goal {} ({}): {:?} after {} steps: {}",
            goal.seq, goal.target, status, goal.steps, result.reason
        );
        let state = match status {
            GoalEndStatus::Succeeded => "succeeded",
            GoalEndStatus::Aborted => "aborted",
            GoalEndStatus::Canceled => "canceled",
        };
        self.publish_status_of(state, Some(&goal), Some(&result));
        if let Some(v) = &mut self.observer {
            v.finish(found, result.steps, result.time_s, &result.reason);
        }
        let _ = self.events.send_blocking(GoalEvent::Done {
            seq: goal.seq,
            status,
            result,
        });
        let mut s = self.shared.lock();
        if s.start.is_none() {
            s.active = false;
        }
        s.frames.clear();
    }

    fn publish_status(&self, state: &str) {
        self.publish_status_of(state, self.goal.as_ref(), None);
    }

    fn publish_status_of(
        &self,
        state: &str,
        goal: Option<&Goal>,
        result: Option<&FindObjectResult>,
    ) {
        let last = goal.and_then(|g| g.last.as_ref());
        let v = serde_json::json!({
            "node": "geosem",
            "state": state,
            "target": goal.map(|g| g.target.as_str()).unwrap_or(""),
            "steps": goal.map(|g| g.steps).unwrap_or(0),
            "action": last.map(|d| d.action.name()).unwrap_or(""),
            "rule": last.map(|d| d.rule.as_str()).unwrap_or(""),
            "best_candidate": last.map(|d| d.best_candidate.as_str()).unwrap_or(""),
            "detections": last.map(|d| d.detections.as_slice()).unwrap_or(&[]),
            "explanation": last.map(|d| d.explanation.as_str()).unwrap_or(""),
            "warning": self.warning.as_deref(),
            "result": result.map(|r| serde_json::json!({"found": r.found, "steps": r.steps, "time_s": r.time_s, "reason": r.reason})),
            "stats": self.stats.snapshot(),
        });
        if let Err(e) = self.pubs.status.publish(StringMsg {
            data: v.to_string(),
        }) {
            warn!("cannot publish status: {e:?}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::goal_refusal;

    #[test]
    fn a_goal_for_an_unknown_class_is_rejected_with_the_nearest_names() {
        let known = geosem_engine::Knowledge::embedded()
            .and_then(|k| k.object_classes())
            .unwrap();
        assert_eq!(goal_refusal("Cup", false, &known), None);
        assert_eq!(goal_refusal(" Cup ", false, &known), None);
        let why = goal_refusal("cup", false, &known).unwrap();
        assert!(why.contains("did you mean Cup?"), "{why}");
        let why = goal_refusal("Xyzzy", false, &known).unwrap();
        assert!(why.contains("\"Xyzzy\" is not an object class"), "{why}");
        assert!(goal_refusal("", false, &known).is_some());
        let why = goal_refusal("Cup", true, &known).unwrap();
        assert!(why.contains("a goal is running"), "{why}");
    }
}
