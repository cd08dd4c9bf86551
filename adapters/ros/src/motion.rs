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
/// While moving, an action fires when the accumulated distance (angle)
/// reaches 90 % of a step, and one step is taken off the accumulator; a zero
/// command rounds what is left (at least half a step fires one more action)
/// and clears it, so a timed command of exactly one step is one action
/// whatever the message latency.
#[derive(Debug, Clone)]
pub struct TwistIntegrator {
    step_m: f64,
    rotation_step: f64,
    current: Twist,
    last_time: Option<f64>,
    dist: f64,
    angle: f64,
}

const FIRE: f64 = 0.9;
const ROUND: f64 = 0.5;

impl TwistIntegrator {
    pub fn new(step_m: f64, rotation_step: f64) -> Self {
        TwistIntegrator {
            step_m,
            rotation_step,
            current: Twist::ZERO,
            last_time: None,
            dist: 0.0,
            angle: 0.0,
        }
    }

    /// A new command received at `time` (seconds, any monotonic origin).
    pub fn command(&mut self, twist: Twist, time: f64) -> Vec<Action> {
        let mut out = self.advance(time);
        let linear = twist.linear.x.is_finite() && twist.linear.x != 0.0;
        let angular = twist.angular.z.is_finite() && twist.angular.z != 0.0;
        if !linear {
            if self.dist.abs() >= ROUND * self.step_m {
                out.push(if self.dist > 0.0 {
                    Action::Forward
                } else {
                    Action::Backward
                });
            }
            self.dist = 0.0;
        }
        if !angular {
            if self.angle.abs() >= ROUND * self.rotation_step {
                out.push(if self.angle > 0.0 {
                    Action::RotateLeft
                } else {
                    Action::RotateRight
                });
            }
            self.angle = 0.0;
        }
        self.current = Twist::planar(
            if linear { twist.linear.x } else { 0.0 },
            if angular { twist.angular.z } else { 0.0 },
        );
        out
    }

    /// Integrate the current command up to `time`; the actions that fired.
    pub fn advance(&mut self, time: f64) -> Vec<Action> {
        let dt = match self.last_time {
            Some(t) => (time - t).max(0.0),
            None => 0.0,
        };
        self.last_time = Some(time);
        self.dist += self.current.linear.x * dt;
        self.angle += self.current.angular.z * dt;
        let mut out = Vec::new();
        while self.dist >= FIRE * self.step_m {
            out.push(Action::Forward);
            self.dist -= self.step_m;
        }
        while self.dist <= -FIRE * self.step_m {
            out.push(Action::Backward);
            self.dist += self.step_m;
        }
        while self.angle >= FIRE * self.rotation_step {
            out.push(Action::RotateLeft);
            self.angle -= self.rotation_step;
        }
        while self.angle <= -FIRE * self.rotation_step {
            out.push(Action::RotateRight);
            self.angle += self.rotation_step;
        }
        out
    }

    pub fn is_moving(&self) -> bool {
        !self.current.is_zero()
    }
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
        // a short twitch is nothing
        let mut i = TwistIntegrator::new(0.25, FRAC_PI_4);
        let mut fired = i.command(Twist::planar(0.5, 0.0), 0.0);
        fired.extend(i.command(Twist::ZERO, 0.1));
        assert!(fired.is_empty());
    }
}
