//! Closed loop through ROS 2 alone, in processes of their own: the sim bridge
//! (`geosem ros sim-bridge --world paper-cup`) publishes the ego view and
//! executes `cmd_vel`; the geosem node (`geosem ros`) is given a
//! `find_object` goal `Cup` by the goal client (`geosem ros find Cup`) and
//! must find it, taking the same decisions as the direct run
//! (`geosem run --world paper-cup`): the bridge executes exactly one
//! discrete action per step. The node ends each step on the bridge's
//! odometry (`/odom`); with 5 % wheel slip the base is slower, the steps
//! last longer, and the decisions are still the direct run's. With stalls
//! (`--actuation stall=0.1`) the bridge's base stands still for a stalled
//! step, the node ends it as blocked when the odometry shows no progress,
//! and the decisions are again the direct run's. All of them run inside
//! this test's own network namespace, which has only loopback.
#![cfg(feature = "ros")]

use geosem_ros::netns::{isolate, Isolation};
use std::io::Write;
use std::process::{Child, Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_geosem");

/// One closed loop at a time: two (six processes) on two loaded cores made
/// the node see the odometry late enough for the bridge to count a second
/// step (measured: both failed together, each passed alone).
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A child process stopped with SIGINT (then SIGKILL) when dropped.
struct Proc(Option<Child>);

impl Proc {
    fn spawn(args: &[&str], stdout: Stdio) -> Proc {
        Proc::spawn_with(args, stdout, Stdio::inherit())
    }
    fn spawn_with(args: &[&str], stdout: Stdio, stderr: Stdio) -> Proc {
        let child = Command::new(BIN)
            .args(args)
            .env("RUST_LOG", "warn,rustdds=error,geosem_ros=info")
            .stdout(stdout)
            .stderr(stderr)
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start geosem {args:?}: {e}"));
        Proc(Some(child))
    }
    /// SIGINT, wait; the output.
    fn stop(&mut self) -> Option<std::process::Output> {
        let child = self.0.take()?;
        let _ = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status();
        child.wait_with_output().ok()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// The actions of `geosem run --world paper-cup`, in order (the last one
/// is the stop).
fn direct_run(out: &std::path::Path, extra: &[&str]) -> Vec<String> {
    let run = Command::new(BIN)
        .args(["run", "--world", "paper-cup", "--out"])
        .arg(out.join("direct"))
        .args(extra)
        .output()
        .expect("cannot run geosem run");
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "geosem run failed: {text}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // Step lines: `   1  forward        [relational_objects] ...`
    text.lines()
        .filter_map(|l| {
            let mut words = l.split_whitespace();
            words.next()?.parse::<u32>().ok()?;
            words.next().map(str::to_string)
        })
        .collect()
}

/// The node's counters, from its last stderr line `geosem node stopped: {..}`.
fn node_stats(stderr: &[u8]) -> serde_json::Value {
    let text = String::from_utf8_lossy(stderr);
    let line = text
        .lines()
        .rev()
        .find_map(|l| l.split_once("geosem node stopped: ").map(|(_, j)| j))
        .unwrap_or_else(|| panic!("the node printed no final stats: {text}"));
    serde_json::from_str(line).unwrap_or_else(|e| panic!("bad node stats {line:?}: {e}"))
}

/// Bridge, node and `geosem ros find Cup` in paper-cup; asserts the goal
/// succeeds with the direct run's actions (`geosem run` with `direct_extra`)
/// and returns the node's final counters.
fn find_the_cup(bridge_extra: &[&str], direct_extra: &[&str]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("params.yaml");
    // The default base speeds (0.5 s per action: the bridge counts one
    // action for anything between half and one and a half steps, so the
    // node's timing has a 0.25 s margin either way); a short settle time,
    // since the node waits for the bridge's moved/blocked report anyway. The
    // lattice (0.25 m, 45 deg) is the world's.
    std::fs::File::create(&params)
        .unwrap()
        .write_all(
            b"geosem:\n  ros__parameters:\n    sim_world: paper-cup\n    settle_s: 0.05\n    outcome_timeout_s: 5.0\n    max_steps: 100\n\
              geosem_sim_bridge:\n  ros__parameters:\n    camera_rate_hz: 20.0\n",
        )
        .unwrap();
    let direct = direct_run(dir.path(), direct_extra);
    let p = params.to_str().unwrap();
    let mut args = vec!["ros", "sim-bridge", "--world", "paper-cup", "--params", p];
    args.extend_from_slice(bridge_extra);
    let mut bridge = Proc::spawn(&args, Stdio::piped());
    let mut node = Proc::spawn_with(&["ros", "--params", p], Stdio::null(), Stdio::piped());
    let find = Command::new(BIN)
        .args(["ros", "find", "Cup", "--params", p, "--timeout", "300"])
        .env("RUST_LOG", "warn,rustdds=error")
        .output()
        .expect("cannot run geosem ros find");
    let node_out = node.stop().expect("the node did not stop");
    let bridge_out = bridge.stop().expect("the sim bridge did not stop");
    let find_out = String::from_utf8_lossy(&find.stdout);
    let status = String::from_utf8_lossy(&bridge_out.stdout);
    let last = status.lines().last().unwrap_or("");
    let tail: Vec<&str> = find_out.lines().rev().take(15).collect();
    assert!(
        find.status.success(),
        "goal failed:\n{}\n{}\nsim: {last}",
        tail.join("\n"),
        String::from_utf8_lossy(&find.stderr)
    );
    assert!(
        find_out.contains("result: succeeded found=true"),
        "{find_out}"
    );
    let sim: serde_json::Value =
        serde_json::from_str(last).unwrap_or_else(|e| panic!("bad sim status {last:?}: {e}"));
    let executed: Vec<&str> = sim["actions"]
        .as_array()
        .unwrap_or_else(|| panic!("no actions in the sim status: {sim}"))
        .iter()
        .map(|a| a.as_str().unwrap_or("?"))
        .collect();
    let (stop, moves) = direct.split_last().expect("the direct run took no step");
    assert_eq!(
        stop, "stop_found",
        "the direct run did not find the cup: {direct:?}"
    );
    assert_eq!(
        executed, moves,
        "the ROS loop drifted from the direct run (left: executed by the sim bridge, right: `geosem run`)"
    );
    assert!(
        find_out.contains(&format!("steps={}", moves.len())),
        "{find_out}"
    );
    assert_eq!(
        sim["target_reached"], true,
        "the node declared found, but the simulator disagrees: {sim}"
    );
    let stats = node_stats(&node_out.stderr);
    assert_eq!(
        stats["steps_on_odometry"].as_u64(),
        Some(moves.len() as u64),
        "every step should end on the odometry: {stats}"
    );
    assert_eq!(stats["steps_timed"], 0, "{stats}");
    stats
}

#[test]
fn find_object_goal_finds_the_cup_in_paper_cup_through_ros() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    if isolate("find_object_goal_finds_the_cup_in_paper_cup_through_ros") == Isolation::RanInChild {
        return;
    }
    find_the_cup(&[], &[]);
}

#[test]
fn with_five_percent_slip_steps_closed_on_odometry_still_find_the_cup() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    if isolate("with_five_percent_slip_steps_closed_on_odometry_still_find_the_cup")
        == Isolation::RanInChild
    {
        return;
    }
    let stats = find_the_cup(&["--slip", "0.05"], &["--slip", "0.05"]);
    assert_eq!(stats["steps_no_progress"], 0, "{stats}");
}

#[test]
fn with_stalls_the_odometry_shows_no_progress_and_the_cup_is_still_found() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    if isolate("with_stalls_the_odometry_shows_no_progress_and_the_cup_is_still_found")
        == Isolation::RanInChild
    {
        return;
    }
    // The bridge's simulator draws the stalls of `geosem run --actuation`
    // (same seed, one draw per step): the same steps stall in both runs.
    let spec = ["--actuation", "stall=0.1"];
    let stats = find_the_cup(&spec, &spec);
    // Each stall ended on the odometry's silence, not on a report.
    assert!(
        stats["steps_no_progress"].as_u64().is_some_and(|n| n >= 1),
        "{stats}"
    );
}
