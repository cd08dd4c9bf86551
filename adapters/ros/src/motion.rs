//! Discrete actions <-> velocity commands.
//!
//! The node turns each [`Action`] into a timed `Twist` ([`MotionProfile::motion`]):
//! forward 0.25 m at 0.5 m/s is 0.5 s of `linear.x = 0.5`, then zero; a stop
//! is zero at once. The sim bridge does the reverse ([`TwistIntegrator`]): it
//! integrates the commanded velocity over time and executes a discrete
//! action each time the distance or angle reaches a step.

use crate::msg::Twist;
use geosem_engine::Action;
use std::time::Duration;

/// Speeds and step sizes of a base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MotionProfile {
    /// m/s, > 0.
    pub linear_speed: f64,
    /// rad/s, > 0.
    pub angular_speed: f64,
    /// m, > 0.
    pub step_m: f64,
    /// rad, > 0.
    pub rotation_step: f64,
}

/// A velocity held for a duration, then zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    pub twist: Twist,
    pub duration: Duration,
}

/// Why a profile is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    #[error("{name} must be a positive, finite number (got {value})")]
    NotPositive { name: &'static str, value: f64 },
}

impl MotionProfile {
    pub(crate) fn new(
        linear_speed: f64,
        angular_speed: f64,
        step_m: f64,
        rotation_step: f64,
    ) -> Result<Self, MotionError> {
        for (name, value) in [
            ("linear_speed", linear_speed),
            ("angular_speed", angular_speed),
            ("step_m", step_m),
            ("rotation_step", rotation_step),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(MotionError::NotPositive { name, value });
            }
        }
        Ok(MotionProfile {
            linear_speed,
            angular_speed,
            step_m,
            rotation_step,
        })
    }

    /// The timed command of an action; `None` for a stop (zero at once).
    pub(crate) fn motion(&self, action: Action) -> Option<Motion> {
        let lin = Duration::from_secs_f64(self.step_m / self.linear_speed);
        let ang = Duration::from_secs_f64(self.rotation_step / self.angular_speed);
        let (twist, duration) = match action {
            Action::Forward => (Twist::planar(self.linear_speed, 0.0), lin),
            Action::Backward => (Twist::planar(-self.linear_speed, 0.0), lin),
            Action::RotateLeft => (Twist::planar(0.0, self.angular_speed), ang),
            Action::RotateRight => (Twist::planar(0.0, -self.angular_speed), ang),
            Action::Stop(_) => return None,
        };
        Some(Motion { twist, duration })
    }

    /// Headings of the lattice (8 for 45 degree turns, 4 for 90).
    pub(crate) fn headings(&self) -> u32 {
        (std::f64::consts::TAU / self.rotation_step)
            .round()
            .max(1.0) as u32
    }

    /// The lattice's step at a heading measured from the goal's start:
    /// a diagonal heading of an 8-heading lattice steps `step_m * sqrt 2`
    /// (one cell across), as the engine's map counts it.
    pub(crate) fn step_at(&self, yaw_from_start: f64) -> f64 {
        let n = self.headings();
        let k = (wrap_angle(yaw_from_start) / self.rotation_step).round() as i64;
        if n == 8 && k.rem_euclid(2) == 1 {
            self.step_m * std::f64::consts::SQRT_2
        } else {
            self.step_m
        }
    }

    /// How far `action` has got from `start` to `now`, in metres (moves,
    /// along the start heading) or radians (turns), positive in the
    /// action's direction; `None` for a stop.
    pub(crate) fn progress(&self, action: Action, start: &Planar, now: &Planar) -> Option<f64> {
        let r = start.relative(now);
        Some(match action {
            Action::Forward => r.x,
            Action::Backward => -r.x,
            Action::RotateLeft => r.yaw,
            Action::RotateRight => -r.yaw,
            Action::Stop(_) => return None,
        })
    }

    /// What a step of `action` must measure: the lattice's step at the
    /// heading (`yaw_from_start`) or the rotation step.
    pub(crate) fn target(&self, action: Action, yaw_from_start: f64) -> Option<f64> {
        match action {
            Action::Forward | Action::Backward => Some(self.step_at(yaw_from_start)),
            Action::RotateLeft | Action::RotateRight => Some(self.rotation_step),
            Action::Stop(_) => None,
        }
    }
}

/// A planar pose from odometry: metres and radians in the odometry frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Planar {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

/// An angle in `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r - t
    } else {
        r
    }
}

impl Planar {
    /// `other` in this pose's frame.
    pub fn relative(&self, other: &Planar) -> Planar {
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (other.x - self.x, other.y - self.y);
        Planar {
            x: c * dx + s * dy,
            y: -s * dx + c * dy,
            yaw: wrap_angle(other.yaw - self.yaw),
        }
    }
    /// The inverse transform: where the frame's origin is, seen from here.
    pub fn inverse(&self) -> Planar {
        let (s, c) = self.yaw.sin_cos();
        Planar {
            x: -(c * self.x + s * self.y),
            y: s * self.x - c * self.y,
            yaw: -self.yaw,
        }
    }
}

/// Integrates `cmd_vel` into discrete actions (the sim bridge's base).
///
/// A *segment* is the time from a non-zero command on an axis (linear x or
/// angular z) to the next zero (or reversal) on it. While the segment runs,
/// an action fires each time the distance (angle) reaches 90 % of a step
/// past the steps already taken, so a held command moves the robot step by
/// step. When the segment ends, its length is rounded to whole steps (at
/// least half a step is one) and the actions still missing fire: a timed
/// command of one step is exactly one action whether the robot's clock ran
/// a little fast or slow.
///
/// Times are seconds on any clock shared by all calls. Command times should
/// be the publisher's (the DDS source timestamp): the segment's length is
/// then what the node commanded, independent of delivery latency. A
/// command older than the last [`advance`](Self::advance) (a stalled
/// reader catching up) is integrated back to its own time, so a late zero
/// never adds a step.
#[derive(Debug, Clone)]
pub struct TwistIntegrator {
    linear: Axis,
    angular: Axis,
    last_time: Option<f64>,
    /// [`TwistIntegrator::with_max_dt`].
    max_dt: Option<f64>,
}

/// One axis of a [`TwistIntegrator`], in steps.
#[derive(Debug, Clone, Copy)]
struct Axis {
    step: f64,
    /// Commanded rate, steps per second (signed).
    rate: f64,
    /// Steps travelled in this segment (signed).
    travelled: f64,
    /// Actions fired in this segment.
    fired: u32,
}

const FIRE: f64 = 0.9;
const ROUND: f64 = 0.5;

impl Axis {
    fn new(step: f64) -> Axis {
        Axis {
            step,
            rate: 0.0,
            travelled: 0.0,
            fired: 0,
        }
    }

    /// Integrate `dt` seconds (negative: take back what was over-integrated).
    fn integrate(&mut self, dt: f64) {
        self.travelled += self.rate * dt;
    }

    /// Actions due while moving (`at_end`: the segment ends, round).
    fn due(&mut self, at_end: bool) -> u32 {
        let t = self.travelled.abs();
        let whole = if at_end {
            (t + 1.0 - ROUND).floor()
        } else {
            (t + 1.0 - FIRE).floor()
        };
        let whole = if whole.is_finite() && whole > 0.0 {
            whole.min(u32::MAX as f64) as u32
        } else {
            0
        };
        let n = whole.saturating_sub(self.fired);
        self.fired += n;
        n
    }

    /// A new rate; returns the actions that end the old segment.
    fn set_rate(&mut self, rate: f64) -> u32 {
        let ends = rate == 0.0 || rate.signum() != self.rate.signum();
        let n = if ends && self.rate != 0.0 {
            let n = self.due(true);
            self.travelled = 0.0;
            self.fired = 0;
            n
        } else {
            0
        };
        self.rate = rate;
        n
    }

    fn sign(&self) -> f64 {
        if self.travelled != 0.0 {
            self.travelled.signum()
        } else {
            self.rate.signum()
        }
    }
}

impl TwistIntegrator {
    pub fn new(step_m: f64, rotation_step: f64) -> Self {
        TwistIntegrator {
            linear: Axis::new(step_m),
            angular: Axis::new(rotation_step),
            last_time: None,
            max_dt: None,
        }
    }

    /// A base that only moves while it runs: one [`advance`](Self::advance)
    /// integrates at most `dt` seconds, and a late command is taken at the
    /// last advance's time (nothing is taken back). For a base whose steps
    /// are closed on its own odometry: when the process stalls, the robot
    /// does not travel on unseen (a stalled bridge would otherwise count
    /// two steps at once when it resumes).
    pub fn with_max_dt(mut self, dt: f64) -> Self {
        self.max_dt = (dt.is_finite() && dt > 0.0).then_some(dt);
        self
    }

    /// A new command, published (or received) at `time`.
    pub fn command(&mut self, twist: Twist, time: f64) -> Vec<Action> {
        let mut out = Vec::new();
        let time = match (self.max_dt, self.last_time) {
            (Some(_), Some(t)) => time.max(t),
            _ => time,
        };
        match self.last_time {
            Some(t) if time < t => {
                // Late command: undo the integration past its time.
                self.linear.integrate(time - t);
                self.angular.integrate(time - t);
                self.last_time = Some(time);
            }
            _ => out = self.advance(time),
        }
        let rate = |v: f64, step: f64| if v.is_finite() { v / step } else { 0.0 };
        let lin_sign = self.linear.sign();
        let n = self.linear.set_rate(rate(twist.linear.x, self.linear.step));
        push(&mut out, n, lin_sign, Action::Forward, Action::Backward);
        let ang_sign = self.angular.sign();
        let n = self
            .angular
            .set_rate(rate(twist.angular.z, self.angular.step));
        push(
            &mut out,
            n,
            ang_sign,
            Action::RotateLeft,
            Action::RotateRight,
        );
        out
    }

    /// Integrate the current command up to `time`; the actions that fired.
    pub fn advance(&mut self, time: f64) -> Vec<Action> {
        let dt = match self.last_time {
            Some(t) => (time - t).max(0.0),
            None => 0.0,
        };
        let dt = self.max_dt.map_or(dt, |m| dt.min(m));
        self.last_time = Some(self.last_time.map_or(time, |t| t.max(time)));
        self.linear.integrate(dt);
        self.angular.integrate(dt);
        let mut out = Vec::new();
        let (s, n) = (self.linear.sign(), self.linear.due(false));
        push(&mut out, n, s, Action::Forward, Action::Backward);
        let (s, n) = (self.angular.sign(), self.angular.due(false));
        push(&mut out, n, s, Action::RotateLeft, Action::RotateRight);
        out
    }

    /// The motion of the running segments not yet fired as actions, in
    /// metres and radians (signed; 0 once the fired actions cover it): what
    /// a base's odometry shows between two discrete steps.
    pub fn pending(&self) -> (f64, f64) {
        let part = |a: &Axis| {
            let t = a.travelled.abs() - a.fired as f64;
            if t > 0.0 {
                t.min(1.0) * a.travelled.signum() * a.step
            } else {
                0.0
            }
        };
        (part(&self.linear), part(&self.angular))
    }

    pub fn is_moving(&self) -> bool {
        self.linear.rate != 0.0 || self.angular.rate != 0.0
    }
}

fn push(out: &mut Vec<Action>, n: u32, sign: f64, positive: Action, negative: Action) {
    let a = if sign < 0.0 { negative } else { positive };
    out.extend(std::iter::repeat_n(a, n as usize));
}

#[cfg(test)]
mod tests {
    use super::*;
    use geosem_engine::StopReason;
    use std::f64::consts::FRAC_PI_4;

    fn profile() -> MotionProfile {
        MotionProfile::new(0.5, std::f64::consts::FRAC_PI_2, 0.25, FRAC_PI_4).unwrap()
    }

    #[test]
    fn actions_become_timed_twists() {
        let p = profile();
        let m = p.motion(Action::Forward).unwrap();
        assert_eq!(m.twist, Twist::planar(0.5, 0.0));
        assert_eq!(m.duration, Duration::from_millis(500));
        let m = p.motion(Action::RotateRight).unwrap();
        assert_eq!(m.twist, Twist::planar(0.0, -std::f64::consts::FRAC_PI_2));
        assert!((m.duration.as_secs_f64() - 0.5).abs() < 1e-9);
        assert_eq!(p.motion(Action::Stop(StopReason::Found)), None);
        assert!(MotionProfile::new(0.0, 1.0, 1.0, 1.0).is_err());
        assert!(MotionProfile::new(f64::NAN, 1.0, 1.0, 1.0).is_err());
    }

    #[test]
    fn a_stalled_base_with_max_dt_counts_one_step_not_two() {
        let p = profile();
        let m = p.motion(Action::Forward).unwrap();
        let mut i = TwistIntegrator::new(p.step_m, p.rotation_step).with_max_dt(0.1);
        let mut fired = i.command(m.twist, 0.0);
        fired.extend(i.advance(0.2));
        // The process stalls for a second, then the zero comes.
        fired.extend(i.advance(1.2));
        fired.extend(i.command(Twist::ZERO, 1.0));
        assert_eq!(
            fired,
            Vec::<Action>::new(),
            "0.2 s of motion counted (each advance at most 0.1 s): not yet a step"
        );
        let mut i = TwistIntegrator::new(p.step_m, p.rotation_step).with_max_dt(0.1);
        let mut fired = i.command(m.twist, 0.0);
        let mut t = 0.0;
        while t < 1.0 {
            t += 0.02;
            fired.extend(i.advance(t));
        }
        fired.extend(i.advance(2.0));
        fired.extend(i.command(Twist::ZERO, 1.5));
        assert_eq!(fired, vec![Action::Forward, Action::Forward]);
    }

    #[test]
    fn progress_is_measured_along_the_start_heading_and_a_diagonal_step_is_longer() {
        let p = profile();
        let start = Planar {
            x: 1.0,
            y: 1.0,
            yaw: std::f64::consts::FRAC_PI_2,
        };
        let ahead = Planar {
            x: 1.05,
            y: 1.2,
            yaw: std::f64::consts::FRAC_PI_2,
        };
        let f = p.progress(Action::Forward, &start, &ahead).unwrap();
        assert!((f - 0.2).abs() < 1e-9, "{f}");
        assert!((p.progress(Action::Backward, &start, &ahead).unwrap() + 0.2).abs() < 1e-9);
        let turned = Planar {
            yaw: std::f64::consts::FRAC_PI_2 + 0.7,
            ..start
        };
        assert!((p.progress(Action::RotateLeft, &start, &turned).unwrap() - 0.7).abs() < 1e-9);
        assert!((p.progress(Action::RotateRight, &start, &turned).unwrap() + 0.7).abs() < 1e-9);
        // Across +-pi: still the short way.
        let a = Planar { yaw: 3.0, ..start };
        let b = Planar { yaw: -3.0, ..start };
        assert!(
            (p.progress(Action::RotateLeft, &a, &b).unwrap() - (std::f64::consts::TAU - 6.0)).abs()
                < 1e-9
        );
        assert_eq!(p.target(Action::Forward, 0.0), Some(0.25));
        let diag = p.target(Action::Forward, FRAC_PI_4 + 0.05).unwrap();
        assert!((diag - 0.25 * std::f64::consts::SQRT_2).abs() < 1e-9);
        assert_eq!(p.target(Action::Stop(StopReason::Found), 0.0), None);
        let o = Planar {
            x: 2.0,
            y: -1.0,
            yaw: 0.4,
        };
        let back = o.inverse();
        let id = Planar {
            x: o.x + back.x * o.yaw.cos() - back.y * o.yaw.sin(),
            y: o.y + back.x * o.yaw.sin() + back.y * o.yaw.cos(),
            yaw: o.yaw + back.yaw,
        };
        assert!(
            id.x.abs() < 1e-9 && id.y.abs() < 1e-9 && id.yaw.abs() < 1e-9,
            "{id:?}"
        );
    }

    #[test]
    fn a_timed_command_is_one_action_whatever_the_jitter() {
        let p = profile();
        for (start, end) in [(0.0, 0.5), (0.0, 0.47), (0.01, 0.53), (0.0, 0.3)] {
            let mut i = TwistIntegrator::new(p.step_m, p.rotation_step);
            let m = p.motion(Action::Forward).unwrap();
            let mut fired = i.command(m.twist, start);
            let mut t = start;
            while t < end {
                t += 0.02;
                fired.extend(i.advance(t.min(end)));
            }
            fired.extend(i.command(Twist::ZERO, end));
            assert_eq!(fired, vec![Action::Forward], "{start}..{end}");
        }
        let mut i = TwistIntegrator::new(0.25, FRAC_PI_4);
        let m = p.motion(Action::RotateLeft).unwrap();
        let mut fired = i.command(m.twist, 0.0);
        fired.extend(i.command(Twist::ZERO, 0.5));
        assert_eq!(fired, vec![Action::RotateLeft]);
        // held for three steps: three actions
        let mut i = TwistIntegrator::new(0.25, FRAC_PI_4);
        let mut fired = i.command(Twist::planar(-0.5, 0.0), 0.0);
        fired.extend(i.advance(1.5));
        fired.extend(i.command(Twist::ZERO, 1.5));
        assert_eq!(fired, vec![Action::Backward; 3]);
        // a stalled reader: ticks ran past the zero's (source) time before
        // the zero was read; still one action
        let mut i = TwistIntegrator::new(0.25, FRAC_PI_4);
        let m = p.motion(Action::Forward).unwrap();
        let mut fired = i.command(m.twist, 0.0);
        fired.extend(i.advance(0.8));
        fired.extend(i.command(Twist::ZERO, 0.5));
        assert_eq!(fired, vec![Action::Forward]);
        // a late command start (the twist read late, the zero on time)
        let mut i = TwistIntegrator::new(0.25, FRAC_PI_4);
        let mut fired = i.advance(0.3);
        fired.extend(i.command(m.twist, 0.0));
        fired.extend(i.command(Twist::ZERO, 0.5));
        assert_eq!(fired, vec![Action::Forward]);
        // reversal without a zero ends the segment
        let mut i = TwistIntegrator::new(0.25, FRAC_PI_4);
        let mut fired = i.command(Twist::planar(0.5, 0.0), 0.0);
        fired.extend(i.command(Twist::planar(-0.5, 0.0), 0.4));
        fired.extend(i.command(Twist::ZERO, 0.9));
        assert_eq!(fired, vec![Action::Forward, Action::Backward]);
        // a short twitch is nothing
        let mut i = TwistIntegrator::new(0.25, FRAC_PI_4);
        let mut fired = i.command(Twist::planar(0.5, 0.0), 0.0);
        fired.extend(i.command(Twist::ZERO, 0.1));
        assert!(fired.is_empty());
    }
}
