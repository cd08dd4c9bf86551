//! The sim bridge's stalls, through ROS: a node with a scripted brain drives
//! the bridge (paper-cup) on its odometry. With `actuation: stall=1` every
//! step stalls: the base does not move, the node sees no progress on the
//! odometry and ends each step as blocked, and the simulator executes each
//! as a stalled (blocked) step; without stalls the same steps move. Every
//! test runs inside its own loopback-only network namespace.

use geosem_engine::{Action, Outcome, RgbImage};
use geosem_ros::brain::{Brain, BrainDecision, BrainError};
use geosem_ros::find_object;
use geosem_ros::netns::{isolate, Isolation};
use geosem_ros::{
    BrainFactory, BridgeParams, GeosemNode, Network, NodeParams, ScriptedBrain, StatsSnapshot,
};
use geosem_ros_sim::SimBridge;
use std::ops::ControlFlow;
use std::sync::{Arc, Mutex};
use std::time::Duration;

const NET: Network = Network {
    domain_id: 0,
    loopback_only: true,
};

/// A scripted brain that records the outcome each decision is given.
struct Recording {
    inner: ScriptedBrain,
    outcomes: Arc<Mutex<Vec<Outcome>>>,
}

impl Brain for Recording {
    fn on_frame(
        &mut self,
        image: &RgbImage,
        time: f64,
        last_outcome: Outcome,
    ) -> Result<BrainDecision, BrainError> {
        self.outcomes.lock().unwrap().push(last_outcome);
        self.inner.on_frame(image, time, last_outcome)
    }
}

/// Bridge (with `actuation`) and node in-process; the goal `Cup` played by
/// forward, rotate left, then found. The outcomes the brain was given, the
/// node's counters and the bridge's final status.
fn drive(actuation: &str) -> (Vec<Outcome>, StatsSnapshot, serde_json::Value) {
    let bridge = SimBridge::new(
        BridgeParams {
            world: "paper-cup".into(),
            camera_rate_hz: 20.0,
            actuation: actuation.into(),
            ..BridgeParams::default()
        },
        NET,
    )
    .unwrap();
    let (stop_bridge, rx) = smol::channel::bounded::<()>(1);
    let bridge = std::thread::spawn(move || {
        bridge
            .run(async move {
                let _ = rx.recv().await;
            })
            .unwrap()
    });
    let outcomes = Arc::new(Mutex::new(Vec::new()));
    let recorded = Arc::clone(&outcomes);
    let brains: BrainFactory = Box::new(move |_t: &str| {
        Ok(Box::new(Recording {
            inner: ScriptedBrain::new(vec![Action::Forward, Action::RotateLeft], true),
            outcomes: Arc::clone(&recorded),
        }) as Box<dyn Brain>)
    });
    let params = NodeParams {
        settle_s: 0.05,
        odom_timeout_s: 0.6,
        ..NodeParams::default()
    };
    let node = GeosemNode::with_network(params, NET, brains).unwrap();
    let (stop_node, rx) = smol::channel::bounded::<()>(1);
    let node = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
        .unwrap()
    });
    let out = find_object(NET, "/find_object", "Cup", Duration::from_secs(60), |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    // Let the bridge read the node's last zero twist.
    std::thread::sleep(Duration::from_millis(300));
    stop_node.send_blocking(()).unwrap();
    let stats = node.join().unwrap();
    stop_bridge.send_blocking(()).unwrap();
    let status = bridge.join().unwrap();
    assert_eq!(out.status, "succeeded", "{out:?}");
    let outcomes = outcomes.lock().unwrap().clone();
    (outcomes, stats, status)
}

#[test]
fn a_stalled_base_shows_no_progress_and_each_step_ends_blocked() {
    if isolate("a_stalled_base_shows_no_progress_and_each_step_ends_blocked")
        == Isolation::RanInChild
    {
        return;
    }
    let start = geosem_sim::World::embedded("paper-cup")
        .unwrap()
        .start_pose();
    let (outcomes, stats, status) = drive("stall=1");
    assert_eq!(
        outcomes,
        [Outcome::Start, Outcome::Blocked, Outcome::Blocked],
        "{status}"
    );
    // Each step ended on the odometry's silence, not on a report.
    assert_eq!(stats.steps_on_odometry, 2, "{stats:?}");
    assert_eq!(stats.steps_no_progress, 2, "{stats:?}");
    assert_eq!(stats.steps_timed, 0, "{stats:?}");
    // The simulator executed each step once, as a stall: nothing moved.
    assert_eq!(
        status["actions"],
        serde_json::json!(["forward", "rotate_left"]),
        "{status}"
    );
    assert_eq!(status["last_outcome"], "blocked", "{status}");
    let pose: Vec<f64> = status["pose"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        (pose[0] - start.0 as f64).abs() < 1e-6 && (pose[1] - start.1 as f64).abs() < 1e-6,
        "the base moved: {status}"
    );
}

#[test]
fn without_stalls_the_same_steps_move() {
    if isolate("without_stalls_the_same_steps_move") == Isolation::RanInChild {
        return;
    }
    let (outcomes, stats, status) = drive("");
    assert_eq!(
        outcomes,
        [Outcome::Start, Outcome::Moved, Outcome::Moved],
        "{status}"
    );
    assert_eq!(stats.steps_no_progress, 0, "{stats:?}");
    assert_eq!(
        status["actions"],
        serde_json::json!(["forward", "rotate_left"]),
        "{status}"
    );
}

#[test]
fn a_bad_actuation_spec_is_refused_with_its_key() {
    if isolate("a_bad_actuation_spec_is_refused_with_its_key") == Isolation::RanInChild {
        return;
    }
    let e = SimBridge::new(
        BridgeParams {
            actuation: "stall=often".into(),
            ..BridgeParams::default()
        },
        NET,
    )
    .err()
    .expect("a bad spec was taken")
    .to_string();
    assert!(e.contains("stall") && e.contains("not a number"), "{e}");
}

#[test]
fn an_unknown_world_is_a_setup_error_that_keeps_its_cause() {
    let params = BridgeParams {
        world: "no-such-world".into(),
        ..BridgeParams::default()
    };
    // The world is loaded before the DDS domain is joined: no namespace needed.
    let Err(err) = SimBridge::new(params, NET) else {
        panic!("a bridge on a world that does not exist");
    };
    assert!(
        err.to_string().starts_with("world no-such-world: "),
        "{err}"
    );
    let cause = std::error::Error::source(&err).expect("the world's error is kept");
    assert!(cause.to_string().contains("no-such-world"), "{cause}");
}
