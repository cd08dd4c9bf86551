//! `loopback_only` (the default) keeps DDS on 127.0.0.1 (issue 12, item 1).
//!
//! The test's own network namespace (A) is joined to a second one (B) by a
//! veth pair, 10.99.0.1 <-> 10.99.0.2, as a robot's LAN would be, and B runs
//! a Cyclone DDS participant that announces itself by unicast to 10.99.0.1
//! (the setup: a node that accepted it sent 335 RTPS packets to
//! 10.99.0.2:7410). A goal is run through the node in A (node, fake camera
//! and action client: three participants); B counts what it receives. IPv6
//! is off, the neighbours are static and A sends no ICMP errors (no router
//! solicitations, no ARP, no port-unreachable answers to the peer), so every
//! packet B receives on its end of the pair was sent by DDS.
//!
//! With `loopback_only: true` B receives none and every UDP socket in A is
//! bound to 127.0.0.0/8 or the discovery group; with `loopback_only: false`
//! packets do arrive, so the counter works. Measured 2026-12-21: 0 packets
//! with loopback only, 73-176 with `loopback_only: false`, and 69-135 with
//! loopback only on unpatched RustDDS (vendor/rustdds/GEOSEM.md), whose
//! sockets on 0.0.0.0 took the peer's announcement. Nothing leaves the two
//! namespaces.

use geosem_engine::Action;
use geosem_ros::find_object;
use geosem_ros::msg::{self, Image};
use geosem_ros::netns::{isolate_with, Isolation};
use geosem_ros::{
    dds, parse_params, Brain, BrainFactory, GeosemNode, Network, NodeParams, ScriptedBrain,
};
use ros2_client::{NodeName, NodeOptions};
use std::net::Ipv4Addr;
use std::ops::ControlFlow;
use std::process::{Child, Command};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn sh(script: &str) {
    let out = Command::new("sh").arg("-c").arg(script).output().unwrap();
    assert!(
        out.status.success(),
        "{script}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Namespace B, held by a `sleep` of our own, with the far end `vb` of a
/// veth pair whose near end `va` is in this namespace, and a Cyclone DDS
/// participant on 10.99.0.2 that announces itself by unicast to 10.99.0.1
/// (`Peers`), as a robot's LAN peer configured to find this host would: a
/// participant that accepts the announcement answers it over the pair.
struct FarSide {
    holder: Child,
    peer: Option<Child>,
}

/// The far peer: Cyclone DDS on `vb` only, no multicast, SPDP to 10.99.0.1.
const CYCLONE_URI: &str = "<CycloneDDS><Domain id=\"any\"><General><Interfaces>\
    <NetworkInterface name=\"vb\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>\
    <Discovery><Peers><Peer address=\"10.99.0.1\"/></Peers><ParticipantIndex>auto</ParticipantIndex>\
    </Discovery></Domain></CycloneDDS>";
const CYCLONE_PEER: &str =
    "import time\nfrom cyclonedds.domain import DomainParticipant\np = DomainParticipant(0)\ntime.sleep(600)\n";

impl FarSide {
    fn new() -> FarSide {
        let holder = Command::new("unshare")
            .args(["--net", "--", "sleep", "600"])
            .spawn()
            .expect("unshare --net");
        let pid = holder.id();
        let ours = std::fs::read_link("/proc/self/ns/net").unwrap();
        let start = Instant::now();
        while std::fs::read_link(format!("/proc/{pid}/ns/net"))
            .ok()
            .as_ref()
            == Some(&ours)
        {
            assert!(
                start.elapsed() < Duration::from_secs(5),
                "unshare made no namespace"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        // IPv6 off (no router solicitations), static neighbours (no ARP),
        // and no ICMP errors from A (port unreachable for the peer's
        // announcements to a port nobody listens on there): what crosses the
        // pair towards B is what A's DDS sends.
        let off6 =
            "sysctl -qw net.ipv6.conf.all.disable_ipv6=1 net.ipv6.conf.default.disable_ipv6=1";
        let (mac_a, mac_b) = ("02:00:00:00:99:01", "02:00:00:00:99:02");
        sh(&format!(
            "{off6} && ip link add va address {mac_a} type veth peer name vb address {mac_b} \
             && sysctl -qw net.ipv6.conf.va.disable_ipv6=1 net.ipv4.icmp_ratelimit=86400000 \
             && ip link set vb netns {pid} \
             && ip addr add 10.99.0.1/24 dev va && ip link set va up \
             && ip neigh replace 10.99.0.2 lladdr {mac_b} dev va nud permanent"
        ));
        sh(&format!(
            "nsenter -t {pid} -n sh -c '{off6} && sysctl -qw net.ipv6.conf.vb.disable_ipv6=1 \
             && ip addr add 10.99.0.2/24 dev vb && ip link set vb up && ip link set lo up \
             && ip neigh replace 10.99.0.1 lladdr {mac_a} dev vb nud permanent'"
        ));
        FarSide { holder, peer: None }
    }

    /// Start the Cyclone DDS peer in B (scripts/setup-ros-tests installs it).
    fn start_peer(&mut self) {
        let peer = Command::new("nsenter")
            .args(["-t", &self.holder.id().to_string(), "-n", "--"])
            .args(["python3", "-c", CYCLONE_PEER])
            .env("CYCLONEDDS_URI", CYCLONE_URI)
            .spawn()
            .expect("nsenter python3");
        self.peer = Some(peer);
        // Fail clearly if the peer cannot run (no cyclonedds module).
        std::thread::sleep(Duration::from_millis(1500));
        if let Some(status) = self.peer.as_mut().unwrap().try_wait().unwrap() {
            panic!("the Cyclone DDS peer exited ({status}): run scripts/setup-ros-tests");
        }
    }

    /// Packets received by `vb` (B's view of its interfaces).
    fn rx_packets(&self) -> u64 {
        let dev = std::fs::read_to_string(format!("/proc/{}/net/dev", self.holder.id())).unwrap();
        let line = dev
            .lines()
            .find(|l| l.trim_start().starts_with("vb:"))
            .unwrap_or_else(|| panic!("no vb in B:\n{dev}"));
        let fields: Vec<&str> = line.split(':').nth(1).unwrap().split_whitespace().collect();
        fields[1].parse().unwrap()
    }
}

impl Drop for FarSide {
    fn drop(&mut self) {
        if let Some(mut p) = self.peer.take() {
            let _ = p.kill();
            let _ = p.wait();
        }
        let _ = self.holder.kill();
        let _ = self.holder.wait();
    }
}

/// The local IPv4 addresses of every UDP socket in this namespace.
fn udp_socket_addresses() -> Vec<Ipv4Addr> {
    let text = std::fs::read_to_string("/proc/net/udp").unwrap();
    text.lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().nth(1))
        .filter_map(|local| u32::from_str_radix(local.split(':').next()?, 16).ok())
        // The kernel prints the address as a number in host byte order.
        .map(|n| Ipv4Addr::from(n.to_ne_bytes()))
        .collect()
}

/// Publishes camera frames until stopped (the node needs images to decide).
fn camera(network: Network, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let context = network.context().unwrap();
        let mut node = context
            .new_node(
                NodeName::new("/", "fake_camera").unwrap(),
                NodeOptions::new().enable_rosout(false),
            )
            .unwrap();
        let topic = node
            .create_topic(
                &dds::name("/camera/image_raw").unwrap(),
                msg::types::image(),
                &dds::reliable(1),
            )
            .unwrap();
        let images = node.create_publisher::<Image>(&topic, None).unwrap();
        while !stop.load(Ordering::Relaxed) {
            let _ = images.publish(Image {
                header: msg::Header::now("camera"),
                height: 48,
                width: 64,
                encoding: "rgb8".into(),
                is_bigendian: 0,
                step: 192,
                data: vec![128; 64 * 48 * 3],
            });
            std::thread::sleep(Duration::from_millis(50));
        }
    })
}

/// What the far side saw while a goal ran through the node configured by
/// the parameter file `yaml`.
struct Observed {
    far_rx: u64,
    sockets: Vec<Ipv4Addr>,
    loopback_only: bool,
}

fn run_goal(yaml: &str) -> Observed {
    let mut far = FarSide::new();
    far.start_peer();
    let baseline = far.rx_packets();

    let p: NodeParams = parse_params(yaml, "geosem").unwrap();
    let network = Network {
        domain_id: 0,
        loopback_only: p.loopback_only,
    };
    let brains: BrainFactory = Box::new(|_t: &str| {
        Ok(Box::new(ScriptedBrain::new(vec![Action::Forward], true)) as Box<dyn Brain>)
    });
    let node = GeosemNode::with_network(p, network, brains).unwrap();
    let (tx, rx) = smol::channel::bounded::<()>(1);
    let node = std::thread::spawn(move || {
        node.run(async move {
            let _ = rx.recv().await;
        })
        .unwrap()
    });
    let stop = Arc::new(AtomicBool::new(false));
    let cam = camera(network, stop.clone());
    let out = find_object(
        network,
        "/find_object",
        "Cup",
        Duration::from_secs(60),
        |_| ControlFlow::Continue(()),
    )
    .unwrap();
    assert_eq!(out.status, "succeeded", "{out:?}");
    // Periodic discovery (SPDP) goes on: give it time to show up.
    std::thread::sleep(Duration::from_secs(2));
    let sockets = udp_socket_addresses();
    stop.store(true, Ordering::Relaxed);
    cam.join().unwrap();
    tx.send_blocking(()).unwrap();
    node.join().unwrap();
    let far_rx = far.rx_packets() - baseline;
    eprintln!(
        "loopback_only: {}: {far_rx} packets on the far side; UDP sockets here on {sockets:?}",
        network.loopback_only
    );
    Observed {
        far_rx,
        sockets,
        loopback_only: network.loopback_only,
    }
}

/// The checks of a run with loopback only.
fn assert_nothing_left_loopback(seen: &Observed) {
    assert!(seen.loopback_only, "loopback_only should default to true");
    assert_eq!(
        seen.far_rx, 0,
        "the far side of the veth pair received packets"
    );
    let group = Ipv4Addr::new(239, 255, 0, 1);
    assert!(!seen.sockets.is_empty());
    let off: Vec<&Ipv4Addr> = seen
        .sockets
        .iter()
        .filter(|a| !a.is_loopback() && **a != group)
        .collect();
    assert!(
        off.is_empty(),
        "UDP sockets bound off loopback (0.0.0.0 listens on every interface): {off:?} of {:?}",
        seen.sockets
    );
}

/// No `loopback_only` in the file: the default is loopback only.
const DEFAULTS: &str = "geosem:\n  ros__parameters:\n    settle_s: 0.05\n";

#[test]
fn a_loopback_only_node_sends_nothing_over_a_veth_pair() {
    let name = "a_loopback_only_node_sends_nothing_over_a_veth_pair";
    if isolate_with(name, "") == Isolation::RanInChild {
        return;
    }
    assert_nothing_left_loopback(&run_goal(DEFAULTS));
}

/// Without multicast on `lo` the participants find each other by unicast
/// to the well-known ports on 127.0.0.1, and RustDDS has no per-interface
/// socket to answer a peer from: the path the unicast sender takes alone.
#[test]
fn a_loopback_only_node_sends_nothing_over_a_veth_pair_without_multicast_on_lo() {
    let name = "a_loopback_only_node_sends_nothing_over_a_veth_pair_without_multicast_on_lo";
    if isolate_with(name, "ip link set lo multicast off") == Isolation::RanInChild {
        return;
    }
    assert_nothing_left_loopback(&run_goal(DEFAULTS));
}

#[test]
fn with_loopback_only_false_dds_packets_reach_the_far_side() {
    let name = "with_loopback_only_false_dds_packets_reach_the_far_side";
    if isolate_with(name, "") == Isolation::RanInChild {
        return;
    }
    let seen =
        run_goal("geosem:\n  ros__parameters:\n    settle_s: 0.05\n    loopback_only: false\n");
    assert!(!seen.loopback_only);
    assert!(
        seen.far_rx > 0,
        "no packet reached the far side: the counter sees nothing"
    );
}
