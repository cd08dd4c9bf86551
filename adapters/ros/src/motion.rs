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
pub struct MotionProfile {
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
pub struct Motion {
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
    pub fn new(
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
    pub fn motion(&self, action: Action) -> Option<Motion> {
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
        }
    }

    /// A new command, published (or received) at `time`.
    pub fn command(&mut self, twist: Twist, time: f64) -> Vec<Action> {
        let mut out = Vec::new();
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
