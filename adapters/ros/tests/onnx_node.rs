//! The node with the ONNX detector (`detector: onnx`, Cargo feature `onnx`):
//! configured from a ROS 2 parameter file with YOLOX-nano (and a fallback
//! model, the paper's detector chain), under a ROS namespace (`/robot1`),
//! it is sent the shared photo `coffee.png` as a `sensor_msgs/Image` `rgb8`
//! and a `find_object` goal `Cup`; its status must report the cup and the
//! engine's decision for that frame must be to approach it or stop, found.
//!
//! Needs the shared data folder (`$GEOSEM_SHARED`, else `../shared` beside
//! the repository; the test is skipped with a note without it) and ONNX
//! Runtime (`scripts/fetch-onnxruntime` or `ORT_DYLIB_PATH`). Runs inside
//! its own loopback-only network namespace.
#![cfg(feature = "onnx")]

use geosem_ros::find_object;
use geosem_ros::msg::{self, Image, StringMsg};
use geosem_ros::netns::{isolate, Isolation};
use geosem_ros::{brain, dds, parse_params, GeosemNode, Network, NodeParams};
use ros2_client::{NodeName, NodeOptions};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

const NET: Network = Network {
    domain_id: 0,
    loopback_only: true,
};

/// The shared data folder, when it has what this test needs.
fn shared() -> Option<PathBuf> {
    let dir = std::env::var_os("GEOSEM_SHARED")
        .filter(|d| !d.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let ok = dir.join("models/yolox-nano/yolox_nano.onnx").is_file()
        && dir.join("images/coffee.png").is_file();
    if !ok {
        eprintln!(
            "note: {} has no models/yolox-nano/yolox_nano.onnx and images/coffee.png; \
             skipping the ONNX node test (set GEOSEM_SHARED)",
            dir.display()
        );
    }
    ok.then_some(dir)
}

#[test]
fn onnx_node_sees_the_cup_in_coffee_png() {
    if isolate("onnx_node_sees_the_cup_in_coffee_png") == Isolation::RanInChild {
        return;
    }
    let Some(shared) = shared() else { return };
    geosem_ros::process::init_logging();
    let model = shared.join("models/yolox-nano/yolox_nano.onnx");
    let fallback =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../onnx/tests/fixtures/yolox_tiny.onnx");
    let yaml = format!(
        "geosem:\n  ros__parameters:\n    detector: onnx\n    onnx_model: {}\n    onnx_score_threshold: 0.3\n    \
         onnx_fallback_model: {}\n    camera_topic: /robot1/camera/image_raw\n    cmd_vel_topic: /robot1/cmd_vel\n    \
         status_topic: /robot1/geosem/status\n    map_topic: /robot1/geosem/map\n    outcome_topic: /robot1/geosem/outcome\n    \
         action_name: /robot1/find_object\n    max_steps: 1\n    settle_s: 0.0\n",
        model.display(),
        fallback.display()
    );
    let p: NodeParams = parse_params(&yaml, "geosem").unwrap();
    let brains =
        brain::factory(&p).unwrap_or_else(|e| panic!("cannot load the ONNX detector: {e}"));
    let node = GeosemNode::with_network(p, NET, brains).unwrap();
    let (stop_node, rx) = smol::channel::bounded::<()>(1);
    let node = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
        .unwrap()
    });

    // The camera: coffee.png at 5 Hz; and a status listener.
    let photo = image::open(shared.join("images/coffee.png"))
        .unwrap()
        .into_rgb8();
    let stop = Arc::new(AtomicBool::new(false));
    let statuses = Arc::new(Mutex::new(Vec::<serde_json::Value>::new()));
    let camera = {
        let (stop, statuses) = (Arc::clone(&stop), Arc::clone(&statuses));
        std::thread::spawn(move || {
            let context = NET.context().unwrap();
            let mut node = context
                .new_node(
                    NodeName::new("/robot1", "camera").unwrap(),
                    NodeOptions::new().enable_rosout(false),
                )
                .unwrap();
            let it = node
                .create_topic(
                    &dds::name("/robot1/camera/image_raw").unwrap(),
                    msg::types::image(),
                    &dds::reliable(1),
                )
                .unwrap();
            let images = node.create_publisher::<Image>(&it, None).unwrap();
            let st = node
                .create_topic(
                    &dds::name("/robot1/geosem/status").unwrap(),
                    msg::types::string(),
                    &dds::latched(),
                )
                .unwrap();
            let status = node.create_subscription::<StringMsg>(&st, None).unwrap();
            let frame = geosem_ros::image::from_rgb(&photo, msg::Header::now("camera"));
            assert_eq!(frame.encoding, "rgb8");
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

    let mut feedback = Vec::new();
    let out = find_object(
        NET,
        "/robot1/find_object",
        "Cup",
        Duration::from_secs(120),
        |f| {
            feedback.push(f.clone());
            ControlFlow::Continue(())
        },
    )
    .unwrap_or_else(|e| panic!("the goal failed: {e}"));
    // The final (latched) status.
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

    let statuses = statuses.lock().unwrap();
    let decided = statuses
        .iter()
        .rev()
        .find(|s| s["action"].as_str().is_some_and(|a| !a.is_empty()))
        .unwrap_or_else(|| {
            panic!("no status with a decision: {statuses:?} (goal {out:?}, {stats:?})")
        });
    eprintln!("decision on coffee.png: {decided}");
    assert_eq!(decided["target"], "Cup", "{decided}");
    let dets: Vec<&str> = decided["detections"]
        .as_array()
        .unwrap_or_else(|| panic!("no detections in {decided}"))
        .iter()
        .filter_map(|d| d.as_str())
        .collect();
    let cup = dets
        .iter()
        .find(|d| d.starts_with("Cup "))
        .unwrap_or_else(|| panic!("no Cup among {dets:?}: {decided}"));
    let conf: f64 = cup[4..].split('@').next().unwrap().parse().unwrap();
    assert!(conf >= 0.5, "{cup}");
    let rule = decided["rule"].as_str().unwrap();
    assert!(
        ["approach_target", "target_found"].contains(&rule),
        "want approach_target or target_found for a cup in view, got {rule}: {decided}"
    );
    assert!(
        decided["best_candidate"]
            .as_str()
            .is_some_and(|b| b.starts_with("Cup ")),
        "{decided}"
    );
    // The goal ended after that one decision: found, or the step limit.
    assert!(
        out.result.found || out.result.reason.contains("step limit"),
        "{out:?}"
    );
    if let Some(f) = feedback.first() {
        assert_eq!(f.rule, rule);
    }
    assert_eq!(stats.bad_messages, 0, "{stats:?}");
}
