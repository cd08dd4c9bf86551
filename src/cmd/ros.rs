//! `geosem ros`: the ROS 2 node, the simulator bridge and a goal client.
//!
//! ```text
//! geosem ros [--params FILE]                        the geosem node
//! geosem ros sim-bridge --world NAME [--params FILE]  the simulator as a ROS robot
//! geosem ros find TARGET [--params FILE]            send a find_object goal, print feedback
//! ```
//!
//! Parameters come from a ROS 2 parameter file (sections `geosem` and
//! `geosem_sim_bridge`); `ROS_DOMAIN_ID` is honoured. The node is
//! geosem-ros's; its brains (colour-key or ONNX), its browser viewer and the
//! sim bridge come from geosem-ros-sim.

use anyhow::{bail, Context as _, Result};
use clap::{Args as ClapArgs, Subcommand};
use geosem_ros::{BridgeParams, GeosemNode, Network, NodeParams};
use geosem_ros_sim::{brain, SimBridge, WebViewer};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Duration;

#[derive(ClapArgs)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct Args {
    #[command(subcommand)]
    cmd: Option<RosCmd>,
    /// ROS 2 parameter file (section `geosem: ros__parameters:`)
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// Start looking for this class at once, without a goal
    #[arg(long)]
    target: Option<String>,
}

#[derive(Subcommand)]
enum RosCmd {
    /// Run the simulator as a ROS robot: ego view out, cmd_vel in
    SimBridge {
        /// Embedded world name (paper-cup, paper-office, ...)
        #[arg(long)]
        world: String,
        /// ROS 2 parameter file (section `geosem_sim_bridge:`)
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Wheel slip: the base moves this fraction slower than commanded (replaces the file's `slip`)
        #[arg(long, value_name = "FRACTION")]
        slip: Option<f64>,
        /// Actuation noise as in `geosem run --actuation`, e.g. `stall=0.05,odometry=0.02` (replaces the file's `actuation`)
        #[arg(long, value_name = "SPEC")]
        actuation: Option<String>,
    },
    /// Send a find_object goal, print its feedback and result
    Find {
        /// The class to find (Cup, Laptop, ...)
        target: String,
        /// ROS 2 parameter file (the `geosem` section's action_name and loopback_only)
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Give up after this many seconds
        #[arg(long, default_value_t = 600)]
        timeout: u64,
        /// Cancel the goal after this many feedback messages
        #[arg(long)]
        cancel_after: Option<usize>,
    },
}

fn load<T: serde::de::DeserializeOwned + Default>(file: &Option<PathBuf>, node: &str) -> Result<T> {
    Ok(match file {
        Some(p) => geosem_ros::load_params(p, node)?,
        None => T::default(),
    })
}

pub(crate) fn run(args: Args) -> Result<()> {
    geosem_ros::process::init_logging();
    match args.cmd {
        None => {
            super::refuse_stale_rules()?;
            let mut p: NodeParams = load(&args.params, "geosem")?;
            if let Some(t) = args.target {
                p.target = t;
            }
            let brains = brain::factory(&p).context("cannot set up the detector")?;
            let mut node =
                GeosemNode::new(p.clone(), brains).context("cannot start the geosem node")?;
            // The browser viewer of the goals (`serve_port`).
            if let Some(v) = WebViewer::start(&p)? {
                node = node.with_observer(Box::new(v));
            }
            let stats = node.run(geosem_ros::process::shutdown_signal()?)?;
            eprintln!("geosem node stopped: {}", serde_json::to_string(&stats)?);
            Ok(())
        }
        Some(RosCmd::SimBridge {
            world,
            params: file,
            slip,
            actuation,
        }) => {
            let mut p: BridgeParams = load(&file, "geosem_sim_bridge")?;
            p.world = world;
            if let Some(s) = slip {
                p.slip = s;
            }
            if let Some(a) = actuation {
                p.actuation = a;
            }
            let network = Network::from_env(p.loopback_only)?;
            let bridge = SimBridge::new(p, network).context("cannot start the sim bridge")?;
            let status = bridge.run(geosem_ros::process::shutdown_signal()?)?;
            // The final state, for scripts and tests: one JSON line on stdout.
            say!("{status}");
            Ok(())
        }
        Some(RosCmd::Find {
            target,
            params: file,
            timeout,
            cancel_after,
        }) => {
            let p: NodeParams = load(&file, "geosem")?;
            // The node refuses an unknown class too, but only says so in
            // its log: say it here, with the nearest names.
            geosem_engine::Knowledge::embedded()?
                .check_class(&target)
                .context("TARGET")?;
            let network = Network::from_env(p.loopback_only)?;
            let mut n = 0usize;
            let out = geosem_ros::find_object(
                network,
                &p.action_name,
                &target,
                Duration::from_secs(timeout),
                |f| {
                    n += 1;
                    let best = if f.best_candidate.is_empty() {
                        String::new()
                    } else {
                        format!(" best {}", f.best_candidate)
                    };
                    say!("step {:>3}: {:<14} [{}]{best}", f.steps, f.action, f.rule);
                    if cancel_after.is_some_and(|k| n >= k) {
                        ControlFlow::Break(())
                    } else {
                        ControlFlow::Continue(())
                    }
                },
            )?;
            let r = &out.result;
            say!(
                "result: {} found={} steps={} time={:.1}s reason: {}",
                out.status,
                r.found,
                r.steps,
                r.time_s,
                r.reason
            );
            if !r.found {
                bail!("{target} not found ({}): {}", out.status, r.reason);
            }
            Ok(())
        }
    }
}
