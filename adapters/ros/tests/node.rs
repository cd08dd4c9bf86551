//! The node over real DDS, in-process, with a scripted brain: goals, timed
//! twists, cancel, bad image messages, shutdown. Every test runs inside its
//! own loopback-only network namespace (`geosem_ros::netns::isolate`).

use geosem_engine::Action;
use geosem_ros::find_object;
use geosem_ros::msg::{self, Image, Twist};
use geosem_ros::netns::{isolate, Isolation};
use geosem_ros::{
    dds, Brain, BrainDecision, BrainFactory, GeosemNode, GoalObserver, Network, NodeParams,
    ScriptedBrain, StatsSnapshot,
};
use ros2_client::{NodeName, NodeOptions};
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

const NET: Network = Network {
    domain_id: 0,
    loopback_only: true,
};

fn image(encoding: &str, w: u32, h: u32, step: u32, len: usize) -> Image {
    Image {
        header: msg::Header::now("camera"),
        height: h,
        width: w,
        encoding: encoding.into(),
        is_bigendian: 0,
        step,
        data: vec![128; len],
    }
}

/// A fake robot: publishes camera frames (and some bad ones), records cmd_vel.
struct Robot {
    stop: Arc<AtomicBool>,
    twists: Arc<Mutex<Vec<Twist>>>,
    threads: Vec<JoinHandle<()>>,
}

impl Robot {
    fn start(bad_every: Option<u32>) -> Robot {
        let stop = Arc::new(AtomicBool::new(false));
        let twists = Arc::new(Mutex::new(Vec::new()));
        let (s, t) = (Arc::clone(&stop), Arc::clone(&twists));
        let thread = std::thread::spawn(move || {
            let context = NET.context().unwrap();
            let mut node = context
                .new_node(
                    NodeName::new("/", "fake_robot").unwrap(),
                    NodeOptions::new().enable_rosout(false),
                )
                .unwrap();
            let it = node
                .create_topic(
                    &dds::name("/camera/image_raw").unwrap(),
                    msg::types::image(),
                    &dds::reliable(1),
                )
                .unwrap();
            let images = node.create_publisher::<Image>(&it, None).unwrap();
            let tt = node
                .create_topic(
                    &dds::name("/cmd_vel").unwrap(),
                    msg::types::twist(),
                    &dds::reliable(10),
                )
                .unwrap();
            let cmd = node.create_subscription::<Twist>(&tt, None).unwrap();
            let mut n = 0u32;
            while !s.load(Ordering::Relaxed) {
                n += 1;
                let m = match bad_every {
                    Some(k) if n.is_multiple_of(k) => match (n / k) % 3 {
                        0 => image("rgb8", 64, 48, 100, 64 * 48 * 3), // step too short
                        1 => image("rgb8", 64, 48, 192, 100),         // data too short
                        _ => image("yuv422", 64, 48, 128, 64 * 48 * 2), // unknown encoding
                    },
                    _ => image(
                        if n.is_multiple_of(2) { "rgb8" } else { "bgr8" },
                        64,
                        48,
                        192,
                        64 * 48 * 3,
                    ),
                };
                let _ = images.publish(m);
                for _ in 0..5 {
                    while let Ok(Some((tw, _))) = cmd.take() {
                        t.lock().unwrap().push(tw);
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
            }
        });
        Robot {
            stop,
            twists,
            threads: vec![thread],
        }
    }
    fn stop(mut self) -> Vec<Twist> {
        // let the last commands arrive
        std::thread::sleep(Duration::from_millis(300));
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            t.join().unwrap();
        }
        let v = self.twists.lock().unwrap().clone();
        v
    }
}

fn params() -> NodeParams {
    NodeParams {
        settle_s: 0.05,
        ..NodeParams::default()
    }
}

/// Start a node on its own thread; returns a stopper and the join handle.
fn start_node(
    p: NodeParams,
    brains: BrainFactory,
) -> (smol::channel::Sender<()>, JoinHandle<StatsSnapshot>) {
    start_observed_node(p, brains, None)
}

/// [`start_node`], with `observer` told of the goals.
fn start_observed_node(
    p: NodeParams,
    brains: BrainFactory,
    observer: Option<Box<dyn GoalObserver>>,
) -> (smol::channel::Sender<()>, JoinHandle<StatsSnapshot>) {
    let mut node = GeosemNode::with_network(p, NET, brains).unwrap();
    if let Some(o) = observer {
        node = node.with_observer(o);
    }
    let (tx, rx) = smol::channel::bounded::<()>(1);
    let h = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
        .unwrap()
    });
    (tx, h)
}

fn scripted(actions: Vec<Action>) -> BrainFactory {
    Box::new(move |_target: &str| {
        Ok(Box::new(ScriptedBrain::new(actions.clone(), true)) as Box<dyn Brain>)
    })
}

#[test]
fn goal_runs_timed_twists_and_drops_bad_images() {
    if isolate("goal_runs_timed_twists_and_drops_bad_images") == Isolation::RanInChild {
        return;
    }
    let (stop, node) = start_node(
        params(),
        scripted(vec![Action::Forward, Action::RotateLeft]),
    );
    let robot = Robot::start(Some(4));
    let mut feedback = Vec::new();
    let out = find_object(NET, "/find_object", "Cup", Duration::from_secs(60), |f| {
        feedback.push(f.clone());
        ControlFlow::Continue(())
    })
    .unwrap();
    let twists = robot.stop();
    stop.send_blocking(()).unwrap();
    let stats = node.join().unwrap();
    assert_eq!(out.status, "succeeded", "{out:?}");
    assert!(out.result.found);
    assert_eq!(out.result.steps, 2);
    let actions: Vec<&str> = feedback.iter().map(|f| f.action.as_str()).collect();
    // The result may overtake the last feedback (they travel on different
    // topics), as in any ROS 2 action.
    assert_eq!(actions[..2], ["forward", "rotate_left"]);
    assert_eq!(feedback[0].rule, "scripted");
    let moving: Vec<Twist> = twists.iter().copied().filter(|t| !t.is_zero()).collect();
    assert_eq!(
        moving,
        [
            Twist::planar(0.5, 0.0),
            Twist::planar(0.0, std::f64::consts::FRAC_PI_2)
        ]
    );
    assert!(twists.last().unwrap().is_zero(), "{twists:?}");
    assert!(stats.bad_messages >= 3, "{stats:?}");
    assert!(stats.frames_dropped_busy >= 1, "{stats:?}");
    assert_eq!(stats.decisions, 3);
}

#[test]
fn cancel_stops_the_base() {
    if isolate("cancel_stops_the_base") == Isolation::RanInChild {
        return;
    }
    let brains: BrainFactory =
        Box::new(
            |_t: &str| Ok(Box::new(ScriptedBrain::forever(Action::Forward)) as Box<dyn Brain>),
        );
    let (stop, node) = start_node(params(), brains);
    let robot = Robot::start(None);
    let out = find_object(NET, "/find_object", "Cup", Duration::from_secs(60), |_| {
        ControlFlow::Break(())
    })
    .unwrap();
    let twists = robot.stop();
    stop.send_blocking(()).unwrap();
    node.join().unwrap();
    assert_eq!(out.status, "canceled", "{out:?}");
    assert!(!out.result.found);
    assert_eq!(out.result.reason, "canceled");
    assert!(twists.last().is_some_and(|t| t.is_zero()), "{twists:?}");
}

#[test]
fn autostart_target_and_clean_shutdown() {
    if isolate("autostart_target_and_clean_shutdown") == Isolation::RanInChild {
        return;
    }
    let p = NodeParams {
        target: "Cup".into(),
        ..params()
    };
    let brains: BrainFactory = Box::new(|_t: &str| {
        Ok(Box::new(ScriptedBrain::forever(Action::RotateRight)) as Box<dyn Brain>)
    });
    let (stop, node) = start_node(p, brains);
    let robot = Robot::start(None);
    // wait until it turns, then shut down mid-motion
    for _ in 0..600 {
        if robot
            .twists
            .lock()
            .unwrap()
            .iter()
            .any(|t| t.angular.z < 0.0)
        {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    stop.send_blocking(()).unwrap();
    let stats = node.join().unwrap();
    let twists = robot.stop();
    assert!(twists.iter().any(|t| t.angular.z < 0.0), "{twists:?}");
    assert!(twists.last().unwrap().is_zero(), "{twists:?}");
    assert!(stats.decisions >= 1);
}

/// Status messages of the node, read until `until` holds for one (or 30 s).
fn watch_status(until: impl Fn(&serde_json::Value) -> bool) -> Option<serde_json::Value> {
    let context = NET.context().unwrap();
    let mut node = context
        .new_node(
            NodeName::new("/", "status_watcher").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let t = node
        .create_topic(
            &dds::name("/geosem/status").unwrap(),
            msg::types::string(),
            &dds::latched(),
        )
        .unwrap();
    let sub = node
        .create_subscription::<msg::StringMsg>(&t, None)
        .unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    while std::time::Instant::now() < deadline {
        while let Ok(Some((m, _))) = sub.take() {
            let v: serde_json::Value = serde_json::from_str(&m.data).unwrap();
            if until(&v) {
                return Some(v);
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    None
}

#[test]
fn a_silent_camera_is_reported_on_the_status_within_camera_timeout() {
    if isolate("a_silent_camera_is_reported_on_the_status_within_camera_timeout")
        == Isolation::RanInChild
    {
        return;
    }
    let p = NodeParams {
        camera_timeout_s: 1.0,
        ..params()
    };
    let (stop, node) = start_node(p, scripted(vec![Action::Forward]));
    // No camera at all: the goal is accepted and then nothing comes.
    let client = std::thread::spawn(|| {
        find_object(NET, "/find_object", "Cup", Duration::from_secs(8), |_| {
            ControlFlow::Continue(())
        })
    });
    let started = std::time::Instant::now();
    let warned = watch_status(|v| v["state"] == "waiting_for_camera");
    let after = started.elapsed();
    let out = client.join().unwrap();
    stop.send_blocking(()).unwrap();
    let stats = node.join().unwrap();
    let v = warned.expect("no camera warning on /geosem/status");
    let w = v["warning"].as_str().unwrap_or("");
    assert!(w.contains("/camera/image_raw"), "{w}");
    assert!(w.contains("reliable"), "names the QoS: {w}");
    assert!(w.contains("best_effort"), "says what to change: {w}");
    assert!(after < Duration::from_secs(8), "{after:?}");
    assert_eq!(stats.frames_received, 0);
    // The client gave up, and said it canceled.
    let e = out.unwrap_err().to_string();
    assert!(e.contains("canceled"), "{e}");
}

#[test]
fn a_goal_for_an_unknown_class_is_rejected_by_the_node() {
    if isolate("a_goal_for_an_unknown_class_is_rejected_by_the_node") == Isolation::RanInChild {
        return;
    }
    let (stop, node) = start_node(params(), scripted(vec![Action::Forward]));
    let e = find_object(NET, "/find_object", "cup", Duration::from_secs(30), |_| {
        ControlFlow::Continue(())
    })
    .unwrap_err()
    .to_string();
    stop.send_blocking(()).unwrap();
    let stats = node.join().unwrap();
    assert!(e.contains("rejected"), "{e}");
    assert_eq!(stats.decisions, 0);
}

#[test]
fn a_timed_out_client_cancels_its_goal_and_the_next_goal_is_taken() {
    if isolate("a_timed_out_client_cancels_its_goal_and_the_next_goal_is_taken")
        == Isolation::RanInChild
    {
        return;
    }
    let brains: BrainFactory =
        Box::new(
            |_t: &str| Ok(Box::new(ScriptedBrain::forever(Action::Forward)) as Box<dyn Brain>),
        );
    let (stop, node) = start_node(params(), brains);
    let robot = Robot::start(None);
    let mut poses = Vec::new();
    let e = find_object(NET, "/find_object", "Cup", Duration::from_secs(4), |f| {
        poses.push(f.robot_pose);
        ControlFlow::Continue(())
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("no result within 4 s"), "{e}");
    assert!(e.contains("goal canceled"), "{e}");
    // One goal at a time: had the first one kept running, this one would
    // be rejected.
    let out = find_object(NET, "/find_object", "Cup", Duration::from_secs(30), |_| {
        ControlFlow::Break(())
    })
    .unwrap();
    robot.stop();
    stop.send_blocking(()).unwrap();
    node.join().unwrap();
    assert_eq!(out.status, "canceled", "{out:?}");
    assert!(!poses.is_empty());
}

/// Writes down what it is told, one line per call.
struct Told(Arc<Mutex<Vec<String>>>);

impl GoalObserver for Told {
    fn begin(&mut self, target: &str, max_steps: u32) {
        self.0
            .lock()
            .unwrap()
            .push(format!("begin {target} {max_steps}"));
    }
    fn step(
        &mut self,
        step: u32,
        decision: &BrainDecision,
        brain: &dyn Brain,
        image: &geosem_engine::RgbImage,
        _time: f64,
    ) {
        let cells = brain.map().map_or(0, |m| m.cells.len());
        self.0.lock().unwrap().push(format!(
            "step {step} {} {}x{} cells {cells}",
            decision.action.name(),
            image.width(),
            image.height()
        ));
    }
    fn finish(&mut self, found: bool, steps: u32, _time: f64, reason: &str) {
        self.0
            .lock()
            .unwrap()
            .push(format!("finish {found} {steps} {reason}"));
    }
}

#[test]
fn an_observer_is_told_each_goal_its_decisions_and_its_end() {
    if isolate("an_observer_is_told_each_goal_its_decisions_and_its_end") == Isolation::RanInChild {
        return;
    }
    let told = Arc::new(Mutex::new(Vec::new()));
    let (stop, node) = start_observed_node(
        params(),
        scripted(vec![Action::Forward, Action::RotateLeft]),
        Some(Box::new(Told(Arc::clone(&told)))),
    );
    let robot = Robot::start(None);
    let out = find_object(NET, "/find_object", "Cup", Duration::from_secs(60), |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    robot.stop();
    stop.send_blocking(()).unwrap();
    node.join().unwrap();
    assert_eq!(out.status, "succeeded", "{out:?}");
    let told = told.lock().unwrap().clone();
    assert_eq!(told.len(), 5, "{told:?}");
    assert_eq!(told[0], "begin Cup 500");
    assert_eq!(told[1], "step 1 forward 64x48 cells 2");
    assert_eq!(told[2], "step 2 rotate_left 64x48 cells 2");
    assert_eq!(told[3], "step 3 stop_found 64x48 cells 2");
    assert!(told[4].starts_with("finish true 2 "), "{told:?}");
}
