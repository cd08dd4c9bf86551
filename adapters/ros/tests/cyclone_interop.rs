//! Interop with Cyclone DDS, the DDS most ROS 2 installations run: a Python
//! peer (`cyclone_peer.py`, PyPI `cyclonedds==11.0.1`; install it with
//! `scripts/setup-ros-tests`) publishes `sensor_msgs/Image` under ROS 2 type
//! names, good and bad, and must receive the `geometry_msgs/Twist` the geosem
//! node sends. Runs inside its own loopback-only network namespace.

use geosem_engine::Action;
use geosem_ros::netns::{isolate, Isolation};
use geosem_ros::{Brain, BrainFactory, GeosemNode, Network, NodeParams, ScriptedBrain};
use std::path::Path;
use std::process::Command;

#[test]
fn cyclone_dds_peer_sends_images_and_receives_twists() {
    if isolate("cyclone_dds_peer_sends_images_and_receives_twists") == Isolation::RanInChild {
        return;
    }
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let have = Command::new(&python)
        .args(["-c", "import cyclonedds.domain"])
        .status();
    assert!(
        have.is_ok_and(|s| s.success()),
        "Cyclone DDS for Python is missing: run scripts/setup-ros-tests (pip install cyclonedds==11.0.1)"
    );
    let params = NodeParams {
        target: "Cup".into(),
        settle_s: 0.05,
        ..NodeParams::default()
    };
    let brains: BrainFactory =
        Box::new(
            |_t: &str| Ok(Box::new(ScriptedBrain::forever(Action::Forward)) as Box<dyn Brain>),
        );
    let node = GeosemNode::with_network(
        params,
        Network {
            domain_id: 0,
            loopback_only: true,
        },
        brains,
    )
    .unwrap();
    let stats = node.stats();
    let (tx, rx) = smol::channel::bounded::<()>(1);
    let handle = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
    });
    let peer = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cyclone_peer.py");
    // Cyclone on loopback only, multicast allowed (the namespace has nothing else).
    let config = "<CycloneDDS><Domain><General><Interfaces>\
                  <NetworkInterface name=\"lo\" multicast=\"true\"/>\
                  </Interfaces></General></Domain></CycloneDDS>";
    let out = Command::new(&python)
        .arg(&peer)
        .arg("60")
        .env("CYCLONEDDS_URI", config)
        .output()
        .expect("cannot run the Cyclone DDS peer");
    tx.send_blocking(()).unwrap();
    let snapshot = handle.join().unwrap().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "peer failed: {stdout}\n{stderr}\nnode: {snapshot:?}"
    );
    assert!(stdout.contains("got Twist linear.x=0.5"), "{stdout}");
    let s = stats.snapshot();
    assert!(s.frames_used >= 1, "{s:?}");
    assert!(
        s.bad_messages >= 1,
        "the peer's bad image was not counted: {s:?}"
    );
}
