//! Image-in to Twist-out latency of the geosem node over DDS: 640x480 rgb8
//! frames at 30 Hz from a separate participant, the time from `publish` of a
//! frame to the arrival of the Twist it causes. Two brains: scripted (the
//! node and transport alone) and the engine (colour-key detector, floor free
//! space, rules) on the simulator's view of paper-cup; with the `onnx`
//! feature and the shared data folder (`$GEOSEM_SHARED`, else `../shared`
//! beside the repository), also the engine with YOLOX-nano on `coffee.png`.
//! Runs inside its own loopback-only network namespace.
//!
//! `cargo bench -p geosem-ros --bench latency [--features onnx]`

use geosem_engine::Action;
use geosem_ros::brain::{Brain, BrainFactory, EngineBrain, ScriptedBrain};
use geosem_ros::msg::{self, Header, Image, Twist};
use geosem_ros::netns::{isolate, Isolation};
use geosem_ros::{dds, GeosemNode, Network, NodeParams};
use ros2_client::{NodeName, NodeOptions};
use std::time::{Duration, Instant};

const NET: Network = Network {
    domain_id: 0,
    loopback_only: true,
};
const FRAMES: usize = 300;

fn percentile(v: &[f64], p: f64) -> f64 {
    let i = ((v.len() as f64 - 1.0) * p).round() as usize;
    v[i.min(v.len() - 1)]
}

fn run(label: &str, brains: BrainFactory, frame: &Image) {
    // A tiny motion (0.1 ms) and no settle: the node is ready for the next
    // frame at once; each frame gives one moving Twist, then zero.
    let params = NodeParams {
        target: "Cup".into(),
        step_m: 0.00005,
        rotation_step: 0.0001,
        settle_s: 0.0,
        max_steps: u32::MAX,
        sim_world: "paper-cup".into(),
        ..NodeParams::default()
    };
    let node = GeosemNode::with_network(params, NET, brains).unwrap();
    let (tx, rx) = smol::channel::bounded::<()>(1);
    let h = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
    });
    let context = NET.context().unwrap();
    let mut n = context
        .new_node(
            NodeName::new("/", "bench_camera").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let it = n
        .create_topic(
            &dds::name("/camera/image_raw").unwrap(),
            msg::types::image(),
            &dds::reliable(1),
        )
        .unwrap();
    let images = n.create_publisher::<Image>(&it, None).unwrap();
    let tt = n
        .create_topic(
            &dds::name("/cmd_vel").unwrap(),
            msg::types::twist(),
            &dds::reliable(10),
        )
        .unwrap();
    let cmd = n.create_subscription::<Twist>(&tt, None).unwrap();
    let period = Duration::from_secs_f64(1.0 / 30.0);
    let mut lat = Vec::new();
    let mut missed = 0;
    // warm-up: until the node answers
    let start = Instant::now();
    let mut next = Instant::now();
    let mut i = 0usize;
    while lat.len() < FRAMES && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
        next += period;
        while let Ok(Some(_)) = cmd.take() {}
        let t0 = Instant::now();
        let _ = images.publish(frame.clone());
        let mut got = None;
        while t0.elapsed() < period.mul_f64(0.9) {
            match cmd.take() {
                Ok(Some((tw, _))) if !tw.is_zero() => {
                    got = Some(t0.elapsed());
                    break;
                }
                Ok(Some(_)) => {}
                _ => std::thread::sleep(Duration::from_micros(50)),
            }
        }
        i += 1;
        match got {
            Some(d) if i > 10 => lat.push(d.as_secs_f64() * 1e3),
            Some(_) => {}
            None if i > 10 => missed += 1,
            None => {}
        }
    }
    tx.send_blocking(()).unwrap();
    let _ = h.join();
    lat.sort_by(f64::total_cmp);
    if lat.is_empty() {
        println!("{label}: no answers ({missed} frames without a Twist within a frame period)");
        return;
    }
    println!(
        "{label}: {} frames, p50 {:.2} ms, p90 {:.2} ms, p99 {:.2} ms, max {:.2} ms; {missed} frames without a Twist within 30 ms",
        lat.len(),
        percentile(&lat, 0.5),
        percentile(&lat, 0.9),
        percentile(&lat, 0.99),
        lat[lat.len() - 1]
    );
}

fn main() {
    if isolate("latency") == Isolation::RanInChild {
        return;
    }
    let world = geosem_sim::World::embedded("paper-cup").unwrap();
    let sim = geosem_sim::Sim::new(&world, 0).unwrap();
    let view = image::imageops::resize(
        &sim.render(),
        640,
        480,
        image::imageops::FilterType::Nearest,
    );
    let frame = geosem_ros::image::from_rgb(&view, Header::now("camera"));
    println!(
        "frame: {}x{} {} ({} bytes), 30 Hz, reliable, loopback",
        frame.width,
        frame.height,
        frame.encoding,
        frame.data.len()
    );
    let scripted: BrainFactory =
        Box::new(
            |_t: &str| Ok(Box::new(ScriptedBrain::forever(Action::Forward)) as Box<dyn Brain>),
        );
    run("scripted brain (node + DDS)", scripted, &frame);
    run(
        "engine brain (colour-key + rules)",
        colour_key(world),
        &frame,
    );
    #[cfg(feature = "onnx")]
    onnx();
}

/// The node's colour-key brain for `world` (geosem-ros-sim's, for
/// `sim_world`): the simulator's detector and floor free space, the world's
/// lattice and camera.
fn colour_key(world: geosem_sim::World) -> BrainFactory {
    Box::new(move |target: &str| {
        let sim = geosem_sim::Sim::new(&world, 0).map_err(|e| geosem_ros::BrainError::Part {
            what: "the simulator".into(),
            source: Box::new(e),
        })?;
        Ok(Box::new(EngineBrain::with_config(
            geosem_sim::engine_config_for(&world),
            target,
            Box::new(sim.detector(geosem_sim::ColourKeyOptions::default())),
            Box::new(sim.free_space_estimator()),
        )?) as Box<dyn Brain>)
    })
}

/// The engine with YOLOX-nano (one ONNX Runtime thread) on the shared
/// photo coffee.png, scaled to 640x480.
#[cfg(feature = "onnx")]
fn onnx() {
    let shared = std::env::var_os("GEOSEM_SHARED")
        .filter(|d| !d.is_empty())
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared")
        });
    let model = shared.join("models/yolox-nano/yolox_nano.onnx");
    let photo = shared.join("images/coffee.png");
    if !(model.is_file() && photo.is_file()) {
        println!(
            "onnx: no {} / {}; skipped",
            model.display(),
            photo.display()
        );
        return;
    }
    let view = image::imageops::resize(
        &image::open(&photo).unwrap().into_rgb8(),
        640,
        480,
        image::imageops::FilterType::Triangle,
    );
    let frame = geosem_ros::image::from_rgb(&view, Header::now("camera"));
    let p = NodeParams {
        detector: geosem_ros::DetectorKind::Onnx,
        onnx_model: model.display().to_string(),
        ..NodeParams::default()
    };
    let engine = geosem_ros::brain::factory(&p).unwrap();
    run(
        "engine brain (YOLOX-nano + rules, coffee.png)",
        engine,
        &frame,
    );
}
