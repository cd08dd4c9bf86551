//! `serve_port`: the node serves its goals to the browser viewer (the page
//! of `geosem watch`), step by step with the rule and the frame. Runs in its
//! own loopback-only network namespace, like every DDS test.

use geosem_engine::Action;
use geosem_ros::find_object;
use geosem_ros::msg::{self, Image};
use geosem_ros::netns::{isolate, Isolation};
use geosem_ros::{dds, Brain, BrainFactory, GeosemNode, Network, NodeParams, ScriptedBrain};
use geosem_ros_sim::WebViewer;
use ros2_client::{NodeName, NodeOptions};
use std::io::{Read, Write};
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

const NET: Network = Network {
    domain_id: 0,
    loopback_only: true,
};

/// GET on loopback; the status line and the body.
fn get(port: u16, path: &str) -> (String, Vec<u8>) {
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(s, "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n").unwrap();
    let mut raw = Vec::new();
    let mut buf = [0u8; 8192];
    loop {
        let n = s.read(&mut buf).unwrap_or(0);
        if n == 0 {
            break;
        }
        raw.extend_from_slice(&buf[..n]);
        let text = String::from_utf8_lossy(&raw);
        if let Some((head, _)) = text.split_once("\r\n\r\n") {
            let len = head
                .to_ascii_lowercase()
                .lines()
                .find_map(|l| {
                    l.strip_prefix("content-length:")?
                        .trim()
                        .parse::<usize>()
                        .ok()
                })
                .unwrap_or(0);
            if raw.len() >= head.len() + 4 + len {
                break;
            }
        }
    }
    let at = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let status = String::from_utf8_lossy(&raw[..at])
        .lines()
        .next()
        .unwrap()
        .to_string();
    (status, raw[at + 4..].to_vec())
}

#[test]
fn the_node_serves_its_goal_to_the_browser_viewer() {
    if isolate("the_node_serves_its_goal_to_the_browser_viewer") == Isolation::RanInChild {
        return;
    }
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let params = NodeParams {
        settle_s: 0.05,
        serve_port: port,
        ..NodeParams::default()
    };
    let brains: BrainFactory = Box::new(|_t: &str| {
        Ok(Box::new(ScriptedBrain::new(
            vec![Action::Forward, Action::RotateLeft],
            true,
        )) as Box<dyn Brain>)
    });
    let viewer = WebViewer::start(&params)
        .unwrap()
        .expect("serve_port is set");
    let node = GeosemNode::with_network(params, NET, brains)
        .unwrap()
        .with_observer(Box::new(viewer));
    let (stop_node, rx) = smol::channel::bounded::<()>(1);
    let node = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
        .unwrap()
    });
    let stop = Arc::new(AtomicBool::new(false));
    let camera = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let context = NET.context().unwrap();
            let mut n = context
                .new_node(
                    NodeName::new("/", "camera").unwrap(),
                    NodeOptions::new().enable_rosout(false),
                )
                .unwrap();
            let t = n
                .create_topic(
                    &dds::name("/camera/image_raw").unwrap(),
                    msg::types::image(),
                    &dds::reliable(1),
                )
                .unwrap();
            let images = n.create_publisher::<Image>(&t, None).unwrap();
            while !stop.load(Ordering::Relaxed) {
                let _ = images.publish(Image {
                    header: msg::Header::now("camera"),
                    height: 48,
                    width: 64,
                    encoding: "rgb8".into(),
                    is_bigendian: 0,
                    step: 192,
                    data: vec![100; 64 * 48 * 3],
                });
                std::thread::sleep(Duration::from_millis(30));
            }
        })
    };
    let out = find_object(NET, "/find_object", "Cup", Duration::from_secs(60), |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(out.status, "succeeded", "{out:?}");
    let (status, body) = get(port, "/api/episode");
    assert!(status.contains("200"), "{status}");
    let ep: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(ep["header"]["source"], "ros");
    assert_eq!(ep["header"]["target"], "Cup");
    let actions: Vec<&str> = ep["steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["action"].as_str().unwrap())
        .collect();
    assert_eq!(actions, ["forward", "rotate_left", "stop_found"], "{ep}");
    assert_eq!(ep["steps"][0]["rule"], "scripted");
    assert_eq!(ep["end"]["verdict"], "FOUND");
    let (status, png) = get(port, "/api/frame/1.png");
    assert!(
        status.contains("200") && png.starts_with(b"\x89PNG"),
        "{status}"
    );
    stop.store(true, Ordering::Relaxed);
    camera.join().unwrap();
    stop_node.send_blocking(()).unwrap();
    node.join().unwrap();
}
