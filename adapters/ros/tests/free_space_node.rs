//! The node with free space from its camera (`free_space: appearance`, and
//! `free_space: onnx` with the tiny ADE20K-style segmentation model of
//! onnx/tests/fixtures), configured from a ROS 2 parameter file: it is sent
//! a synthetic room, a warm floor up to a wall a few metres ahead, as
//! `sensor_msgs/Image` `rgb8`, and a `find_object` goal. With the floor
//! measured, the engine's floor grid fills and its first decision explores
//! the grid's frontier (`explore_frontier`); the same node with
//! `free_space: unknown` has no grid and can only scan around.
//!
//! The detector is the tiny YOLOX model of onnx/tests/fixtures with a score
//! threshold above all its boxes, so the decision is the free space's alone.
//! Needs ONNX Runtime (`scripts/fetch-onnxruntime` or `ORT_DYLIB_PATH`), not
//! ../shared. Runs inside its own loopback-only network namespace.
#![cfg(feature = "onnx")]

use geosem_ros::find_object;
use geosem_ros::msg::{self, Image, StringMsg};
use geosem_ros::netns::{isolate, Isolation};
use geosem_ros::{brain, dds, parse_params, GeosemNode, Network, NodeParams};
use ros2_client::{NodeName, NodeOptions};
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

const NET: Network = Network {
    domain_id: 0,
    loopback_only: true,
};

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../onnx/tests/fixtures")
        .join(name)
        .display()
        .to_string()
}

/// A warm brown floor below row 150 (a wall foot about 2 m ahead for the
/// default camera), a cool grey wall above; a little texture so the
/// appearance estimator has some.
fn room() -> geosem_engine::RgbImage {
    geosem_engine::RgbImage::from_fn(320, 240, |u, v| {
        let n = ((u.wrapping_mul(73_856_093) ^ v.wrapping_mul(19_349_663)) % 7) as u8;
        if v >= 150 {
            image::Rgb([150 + n, 100 + n, 60 + n])
        } else {
            image::Rgb([120 + n, 125 + n, 140 + n])
        }
    })
}

/// Runs the node with `free_space` (extra parameter lines) on [`room`] for
/// one decision; the last status with a decision.
fn decide(free_space: &str) -> serde_json::Value {
    let yaml = format!(
        "geosem:\n  ros__parameters:\n    detector: onnx\n    onnx_model: {}\n    onnx_score_threshold: 0.99\n    \
         max_steps: 1\n    settle_s: 0.0\n{free_space}",
        fixture("yolox_tiny.onnx"),
    );
    let p: NodeParams = parse_params(&yaml, "geosem").unwrap();
    let brains = brain::factory(&p).unwrap_or_else(|e| panic!("cannot set up the brain: {e}"));
    let node = GeosemNode::with_network(p, NET, brains).unwrap();
    let (stop_node, rx) = smol::channel::bounded::<()>(1);
    let node = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
        .unwrap()
    });
    let stop = Arc::new(AtomicBool::new(false));
    let statuses = Arc::new(Mutex::new(Vec::<serde_json::Value>::new()));
    let camera = {
        let (stop, statuses) = (Arc::clone(&stop), Arc::clone(&statuses));
        std::thread::spawn(move || {
            let context = NET.context().unwrap();
            let mut node = context
                .new_node(
                    NodeName::new("/", "camera").unwrap(),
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
            let st = node
                .create_topic(
                    &dds::name("/geosem/status").unwrap(),
                    msg::types::string(),
                    &dds::latched(),
                )
                .unwrap();
            let status = node.create_subscription::<StringMsg>(&st, None).unwrap();
            let frame = geosem_ros::image::from_rgb(&room(), msg::Header::now("camera"));
            while !stop.load(Ordering::Relaxed) {
                let _ = images.publish(frame.clone());
                for _ in 0..10 {
                    while let Ok(Some((s, _))) = status.take() {
                        if let Ok(v) = serde_json::from_str(&s.data) {
                            statuses.lock().unwrap().push(v);
                        }
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            }
        })
    };
    let out = find_object(NET, "/find_object", "Cup", Duration::from_secs(60), |_| {
        ControlFlow::Continue(())
    })
    .unwrap_or_else(|e| panic!("the goal failed: {e}"));
    for _ in 0..100 {
        if statuses
            .lock()
            .unwrap()
            .iter()
            .any(|s| s["result"].is_object())
        {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    stop.store(true, Ordering::Relaxed);
    camera.join().unwrap();
    stop_node.send_blocking(()).unwrap();
    let stats = node.join().unwrap();
    assert_eq!(stats.bad_messages, 0, "{stats:?}");
    let statuses = statuses.lock().unwrap();
    let decided = statuses
        .iter()
        .rev()
        .find(|s| s["action"].as_str().is_some_and(|a| !a.is_empty()))
        .cloned()
        .unwrap_or_else(|| panic!("no status with a decision: {statuses:?} (goal {out:?})"));
    eprintln!("{free_space:?}: {}", decided["explanation"]);
    decided
}

#[test]
fn the_node_decides_on_the_floor_its_camera_measures() {
    if isolate("the_node_decides_on_the_floor_its_camera_measures") == Isolation::RanInChild {
        return;
    }
    geosem_ros::process::init_logging();
    let unknown = decide("    free_space: unknown\n");
    let appearance = decide("    free_space: appearance\n");
    let onnx = decide(&format!(
        "    free_space: onnx\n    free_space_model: {}\n",
        fixture("seg_logits_tiny.onnx")
    ));
    // Nothing measured: no floor grid, the engine can only scan around.
    assert_ne!(unknown["rule"], "explore_frontier", "{unknown}");
    // Measured: the floor grid fills, and its frontier is what to explore.
    for (kind, v) in [("appearance", &appearance), ("onnx", &onnx)] {
        assert_eq!(v["target"], "Cup", "{v}");
        assert_eq!(
            v["rule"], "explore_frontier",
            "{kind}: the measured floor gave the engine no floor grid: {v}"
        );
    }
}
