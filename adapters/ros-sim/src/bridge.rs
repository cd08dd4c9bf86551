//! [`SimBridge`]: the simulator as a ROS 2 robot. It publishes the ego view
//! (`Sim::render`) as `sensor_msgs/Image` `rgb8` on the camera topic, turns
//! `cmd_vel` into discrete simulator actions ([`TwistIntegrator`]: each time
//! the commanded distance or angle reaches a step, `Sim::execute`; a timed
//! command of one step is one action), reports
//! each action's outcome (`moved` / `blocked`) on the outcome topic and a
//! JSON status (pose, steps, whether the target is reached and how far it
//! is: [`geosem_sim::Standing`], the episode metrics' ground truth) on
//! `sim_status_topic`. It publishes the odometry (`nav_msgs/Odometry` on
//! `odom_topic`, and `odom_frame -> base_frame` on `tf_topic`) every tick:
//! the simulator's odometry pose from the start, plus the part of a running
//! command not yet executed as an action.
//!
//! Actuation noise is the simulator's ([`geosem_sim::Actuation`], the spec
//! of `geosem run --actuation`, in the `actuation` parameter; `slip` sets
//! its slip): with slip, the base moves that fraction slower than commanded
//! and the simulator's steps are closed-loop with that slip (they take
//! longer). A stall is drawn by the simulator for each step when its
//! command starts ([`geosem_sim::Sim::next_step_stalls`]): the base then
//! does not move at all while the command lasts, its odometry shows no
//! progress, and when the command ends (the node gave up on the step) the
//! step is executed as the simulator's stalled step, blocked. A command
//! held for several steps draws a stall for its first step only. The
//! `odometry` error is the simulator's closed-loop one: it moves the real
//! pose (and the rendered view) off the lattice while the odometry reads
//! the commanded step; `distance` and `angle` act in open loop only, and
//! the bridge's steps are closed on its odometry.
//!
//! Commands are integrated on the publisher's clock (the DDS source
//! timestamp), so how long a command lasted does not depend on how late it
//! was delivered or read; a source clock more than [`MAX_CLOCK_SKEW_S`] away
//! from ours (another host, not synchronised) falls back to the reception
//! time.

use futures::{FutureExt, StreamExt};
use geosem_engine::{Action, Outcome};
use geosem_ros::dds::{self, dds_err, Network, RosError};
use geosem_ros::image::from_rgb;
use geosem_ros::msg::{
    self, Header, Image, Odometry, StringMsg, TFMessage, TransformStamped, Twist,
};
use geosem_ros::BridgeParams;
use geosem_ros::{Planar, TwistIntegrator};
use geosem_sim::{Actuation, Sim, Standing, World};
use log::{info, warn};
use ros2_client::{Context, Node, NodeName, NodeOptions, Publisher, Subscription};
use std::future::Future;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// How far a command's source timestamp may be from our clock before the
/// reception time is used instead, seconds.
pub(crate) const MAX_CLOCK_SKEW_S: f64 = 1.0;

/// Seconds since the Unix epoch on this host's clock.
fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// The time of a command: its source timestamp when it is plausible, else
/// `now` (both seconds since the Unix epoch).
fn command_time(info: &ros2_client::MessageInfo, now: f64) -> f64 {
    match info.source_timestamp() {
        Some(t) => {
            let t = t.to_nanos() as f64 * 1e-9;
            if (t - now).abs() <= MAX_CLOCK_SKEW_S {
                t
            } else {
                now
            }
        }
        None => now,
    }
}

/// The sim bridge node. [`SimBridge::run`] it until shutdown.
pub struct SimBridge {
    core: Core,
    cmd_sub: Subscription<Twist>,
    node: Node,
    context: Context,
}

/// The simulator and the publishers that report on it.
struct Core {
    params: BridgeParams,
    sim: Sim,
    target: String,
    step_m: f64,
    rotation_step: f64,
    image_pub: Publisher<Image>,
    outcome_pub: Publisher<StringMsg>,
    status_pub: Publisher<StringMsg>,
    odom_pub: Publisher<Odometry>,
    tf_pub: Publisher<TFMessage>,
    /// The fraction of each command the base loses to slip.
    slip: f64,
    /// The commanded velocity as the base executes it (after slip; zero
    /// while stalled).
    twist: Twist,
    /// The step whose command is running while the base is stalled.
    stalled: Option<Action>,
    /// Every action executed, in order.
    history: Vec<Action>,
}

impl SimBridge {
    /// Load the embedded world `params.world` and join the DDS domain.
    pub fn new(params: BridgeParams, network: Network) -> Result<SimBridge, RosError> {
        let setup = |e: Box<dyn std::error::Error + Send + Sync>| RosError::Setup {
            what: format!("world {}", params.world),
            source: e,
        };
        let mut world = World::embedded(&params.world).map_err(|e| setup(e.into()))?;
        world.actuation = actuation(&params, world.actuation)?;
        let slip = world.actuation.map_or(0.0, |a| a.slip as f64);
        let sim = Sim::new(&world, 0).map_err(|e| setup(e.into()))?;
        if !(params.camera_rate_hz.is_finite() && params.camera_rate_hz > 0.0) {
            return Err(RosError::Other(format!(
                "camera_rate_hz must be > 0 (got {})",
                params.camera_rate_hz
            )));
        }
        let context = network.context()?;
        let mut node = context
            .new_node(
                NodeName::new("/", "geosem_sim_bridge").map_err(dds_err)?,
                NodeOptions::new().enable_rosout(true),
            )
            .map_err(dds_err)?;
        let image_pub = dds::advertise::<Image>(
            &mut node,
            &params.camera_topic,
            msg::types::image(),
            &dds::reliable(1),
        )?;
        let outcome_pub = dds::advertise::<StringMsg>(
            &mut node,
            &params.outcome_topic,
            msg::types::string(),
            &dds::reliable(10),
        )?;
        let status_pub = dds::advertise::<StringMsg>(
            &mut node,
            &params.sim_status_topic,
            msg::types::string(),
            &dds::latched(),
        )?;
        let odom_pub = dds::advertise::<Odometry>(
            &mut node,
            &params.odom_topic,
            msg::types::odometry(),
            &dds::reliable(10),
        )?;
        let tf_pub = dds::advertise::<TFMessage>(
            &mut node,
            &params.tf_topic,
            msg::types::tf(),
            &dds::reliable(100),
        )?;
        let cmd_sub = dds::subscribe::<Twist>(
            &mut node,
            &params.cmd_vel_topic,
            msg::types::twist(),
            &dds::reliable(10),
        )?;
        let step_m = world.robot.step as f64;
        let rotation_step = (world.robot.rotation_step as f64).to_radians();
        info!(
            "sim bridge: world {}, target {}, step {step_m} m / {:.0} deg, camera {} at {} Hz{}",
            params.world,
            world.target,
            world.robot.rotation_step,
            params.camera_topic,
            params.camera_rate_hz,
            world
                .actuation
                .filter(Actuation::is_noisy)
                .map(|a| format!(", actuation {a}"))
                .unwrap_or_default()
        );
        Ok(SimBridge {
            core: Core {
                target: world.target.clone(),
                params,
                sim,
                step_m,
                rotation_step,
                image_pub,
                outcome_pub,
                status_pub,
                odom_pub,
                tf_pub,
                slip,
                twist: Twist::ZERO,
                stalled: None,
                history: Vec::new(),
            },
            cmd_sub,
            node,
            context,
        })
    }

    /// The world's target class.
    pub fn target(&self) -> &str {
        &self.core.target
    }

    /// The status JSON (also published on `sim_status_topic`).
    pub fn status(&self) -> serde_json::Value {
        self.core.status(None)
    }

    /// Run until `shutdown` resolves; returns the final status, with the
    /// list of executed actions under `actions`.
    pub fn run(self, shutdown: impl Future<Output = ()>) -> Result<serde_json::Value, RosError> {
        let SimBridge {
            mut core,
            cmd_sub,
            mut node,
            context,
        } = self;
        let spin_task = smol::spawn(node.spinner().map_err(dds_err)?.spin());
        // The node ends its steps on this bridge's odometry: a stalled
        // bridge must not travel on unseen (see `with_max_dt`).
        let mut integrator = TwistIntegrator::new(core.step_m, core.rotation_step).with_max_dt(0.1);
        let mut last = None;
        core.publish_status(None);
        smol::block_on(async {
            let cmds = cmd_sub.async_stream();
            let shutdown = shutdown.fuse();
            futures::pin_mut!(cmds, shutdown);
            let mut tick = StreamExt::fuse(smol::Timer::interval(Duration::from_millis(20)));
            let mut camera = StreamExt::fuse(smol::Timer::interval(Duration::from_secs_f64(
                1.0 / core.params.camera_rate_hz,
            )));
            loop {
                futures::select! {
                    _ = shutdown => break,
                    c = cmds.select_next_some() => match c {
                        Ok((twist, info)) => {
                            let time = command_time(&info, unix_now());
                            last = core.command(&mut integrator, twist, time).or(last);
                        }
                        Err(e) => warn!("dropped cmd_vel sample: {e:?}"),
                    },
                    _ = tick.select_next_some() => {
                        let fired = integrator.advance(unix_now());
                        last = core.execute(fired).or(last);
                        core.publish_odometry(integrator.pending());
                    }
                    _ = camera.select_next_some() => core.publish_frame(),
                }
            }
        });
        let mut status = core.status(last);
        status["actions"] = core.history.iter().map(|a| a.name()).collect();
        node.stop_spinner();
        drop(spin_task);
        drop(core);
        drop(cmd_sub);
        drop(node);
        drop(context);
        Ok(status)
    }
}

/// The parameters' actuation noise over the world file's: `actuation` (a
/// `geosem run --actuation` spec) replaces the world's when set, `slip`
/// replaces its slip when > 0.
fn actuation(
    params: &BridgeParams,
    world: Option<Actuation>,
) -> Result<Option<Actuation>, RosError> {
    if !(params.slip.is_finite() && (0.0..=0.5).contains(&params.slip)) {
        return Err(RosError::Other(format!(
            "slip must be in [0, 0.5] (got {})",
            params.slip
        )));
    }
    let mut a = if params.actuation.trim().is_empty() {
        world
    } else {
        let spec: Actuation = params.actuation.parse().map_err(|e| RosError::Setup {
            what: format!("actuation {:?}", params.actuation),
            source: Box::new(e),
        })?;
        Some(spec)
    };
    if params.slip > 0.0 {
        a = Some(Actuation {
            slip: params.slip as f32,
            ..a.unwrap_or_default()
        });
    }
    Ok(a)
}

/// The step a command drives: forward or backward on `linear.x`, else a
/// turn on `angular.z`; `None` for zero.
fn step_of(twist: &Twist) -> Option<Action> {
    let (v, w) = (twist.linear.x, twist.angular.z);
    if v.is_finite() && v != 0.0 {
        Some(if v > 0.0 {
            Action::Forward
        } else {
            Action::Backward
        })
    } else if w.is_finite() && w != 0.0 {
        Some(if w > 0.0 {
            Action::RotateLeft
        } else {
            Action::RotateRight
        })
    } else {
        None
    }
}

impl Core {
    fn status(&self, last_outcome: Option<Outcome>) -> serde_json::Value {
        let (x, y, yaw) = self.sim.pose();
        // Scored as an episode's end is (geosem_sim::metrics).
        let standing = Standing::of(&self.sim, &self.target);
        serde_json::json!({
            "world": self.params.world,
            "target": self.target,
            "steps": self.sim.steps(),
            "sim_time_s": self.sim.sim_time(),
            "pose": [x, y, yaw],
            "distance_to_target": standing.distance_to_target,
            "target_reached": standing.at_goal,
            "last_outcome": last_outcome.map(|o| o.name()),
        })
    }

    fn publish_status(&self, last: Option<Outcome>) {
        let s = self.status(last).to_string();
        if let Err(e) = self.status_pub.publish(StringMsg { data: s }) {
            warn!("cannot publish the status: {e:?}");
        }
    }

    /// What the base does with a command at `time`: nothing while a
    /// stalled step's command lasts, the stalled step when it ends, and
    /// otherwise the command, slower by the slip. The last outcome of the
    /// steps it executed.
    fn command(
        &mut self,
        integrator: &mut TwistIntegrator,
        twist: Twist,
        time: f64,
    ) -> Option<Outcome> {
        let wanted = step_of(&twist);
        let mut last = None;
        if let Some(a) = self.stalled {
            if wanted == Some(a) {
                // The node sends its command again: still stalled.
                return None;
            }
            self.stalled = None;
            // The simulator draws the stall again: a blocked step.
            last = self.execute(vec![a]);
        }
        if let Some(a) = wanted {
            if !integrator.is_moving() && self.sim.next_step_stalls() {
                info!("{a}: the base stalls");
                self.stalled = Some(a);
                self.twist = Twist::ZERO;
                return last;
            }
        }
        let k = 1.0 - self.slip;
        let t = Twist::planar(twist.linear.x * k, twist.angular.z * k);
        self.twist = t;
        self.execute(integrator.command(t, time)).or(last)
    }

    /// The odometry from the start pose: the simulator's odometry pose and
    /// `pending` (metres, radians) of a command not yet an action.
    fn odometry(&self, pending: (f64, f64)) -> Planar {
        let (sx, sy, syaw) = self.sim.world().start_pose();
        let (x, y, yaw) = self.sim.odometry_pose();
        let start = Planar {
            x: sx as f64,
            y: sy as f64,
            yaw: syaw as f64,
        };
        let mut p = start.relative(&Planar {
            x: x as f64,
            y: y as f64,
            yaw: yaw as f64,
        });
        p.x += pending.0 * p.yaw.cos();
        p.y += pending.0 * p.yaw.sin();
        p.yaw = geosem_ros::wrap_angle(p.yaw + pending.1);
        p
    }

    fn publish_odometry(&self, pending: (f64, f64)) {
        let p = &self.params;
        let o = self.odometry(pending);
        let odom = Odometry::planar(&p.odom_frame, &p.base_frame, o.x, o.y, o.yaw, self.twist);
        if let Err(e) = self.odom_pub.publish(odom) {
            warn!("cannot publish odometry: {e:?}");
        }
        let tf = TransformStamped::planar(&p.odom_frame, &p.base_frame, o.x, o.y, o.yaw);
        if let Err(e) = self.tf_pub.publish(TFMessage {
            transforms: vec![tf],
        }) {
            warn!("cannot publish tf: {e:?}");
        }
    }

    fn publish_frame(&self) {
        let img = from_rgb(&self.sim.render(), Header::now("camera"));
        if let Err(e) = self.image_pub.publish(img) {
            warn!("cannot publish a frame: {e:?}");
        }
    }

    fn execute(&mut self, actions: Vec<Action>) -> Option<Outcome> {
        let mut last = None;
        for a in actions {
            let o = self.sim.execute(a);
            self.history.push(a);
            info!("executed {a}: {} (step {})", o.name(), self.sim.steps());
            if let Err(e) = self.outcome_pub.publish(StringMsg {
                data: o.name().into(),
            }) {
                warn!("cannot publish the outcome: {e:?}");
            }
            last = Some(o);
        }
        if last.is_some() {
            self.publish_frame();
            self.publish_status(last);
        }
        last
    }
}
