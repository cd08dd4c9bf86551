//! Actuation noise of the simulated base, as a user sets it: in a world file
//! (`actuation: { slip: 0.05, stall: 0.01 }`), and on the command line
//! (`--slip 0.05`, `--actuation slip=0.05,angle=2`, `--open-loop`).
//!
//! | key | meaning |
//! |---|---|
//! | `slip` | mean fraction of a step (distance or angle) lost to wheel slip; each step draws `U[0, 2 slip]` |
//! | `distance` | standard deviation of a forward step's length, as a fraction of the step |
//! | `angle` | standard deviation of the heading error a step adds, degrees |
//! | `stall` | probability that a step does not move the robot at all |
//! | `odometry` | standard deviation of the odometry's error per step, as a fraction of the step |
//! | `open_loop` | (world file only; `--open-loop`) drive each step by time, not by odometry |
//!
//! Two ways to drive a step. **Closed loop** (the default, what a base with
//! `/odom` does): the step ends when the odometry measures the commanded
//! distance or angle, so slip costs time, not position; only the odometry's
//! own error moves the robot off its lattice; a step with no progress
//! within twice its nominal time (a stall) ends as blocked. **Open loop**
//! (`open_loop`): each step is a timed command; slip, distance and angle
//! errors move the real pose away from the commanded one and a stalled step
//! still counts as moved, so the robot's dead reckoning drifts.
//!
//! The default is no noise, and a noise-free simulator draws no random
//! number and moves exactly as before actuation noise existed.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The numeric keys of an actuation spec, in the order they are documented.
pub(crate) const ACTUATION_KEYS: [&str; 5] = ["slip", "distance", "angle", "stall", "odometry"];

/// Actuation noise of the base. `Default` is exact actuation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuation {
    #[serde(default, skip_serializing_if = "is_zero")]
    pub slip: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub distance: f32,
    /// Degrees.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub angle: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub stall: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub odometry: f32,
    /// Timed steps instead of steps closed on odometry.
    #[serde(default, skip_serializing_if = "is_false")]
    pub open_loop: bool,
}

fn is_zero(v: &f32) -> bool {
    *v == 0.0
}
fn is_false(v: &bool) -> bool {
    !*v
}

/// What is wrong with an actuation spec. `item` is the 1-based position of
/// the `key=value` item in a command-line spec.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ActuationError {
    #[error("item {item} (`{text}`): unknown key `{key}` (known: {})", ACTUATION_KEYS.join(", "))]
    UnknownKey {
        item: usize,
        text: String,
        key: String,
    },
    #[error("item {item} (`{text}`): needs `key=value` (keys: {})", ACTUATION_KEYS.join(", "))]
    NotKeyValue { item: usize, text: String },
    #[error("item {item} (`{text}`): `{key}` is not a number")]
    NotANumber {
        item: usize,
        text: String,
        key: String,
    },
    #[error("`{key}` = {value}: must be in {range}")]
    OutOfRange {
        key: &'static str,
        value: f32,
        range: &'static str,
    },
}

impl Actuation {
    /// Any noise at all (open loop without noise is exact, too).
    pub fn is_noisy(&self) -> bool {
        self.slip > 0.0
            || self.distance > 0.0
            || self.angle > 0.0
            || self.stall > 0.0
            || self.odometry > 0.0
    }

    /// Each key in its range (all finite).
    pub fn validate(&self) -> Result<(), ActuationError> {
        for (key, value, hi, range) in [
            ("slip", self.slip, 0.5, "[0, 0.5]"),
            ("distance", self.distance, 1.0, "[0, 1]"),
            ("angle", self.angle, 90.0, "[0, 90] degrees"),
            ("stall", self.stall, 1.0, "[0, 1]"),
            ("odometry", self.odometry, 1.0, "[0, 1]"),
        ] {
            if !(0.0..=hi).contains(&value) {
                return Err(ActuationError::OutOfRange { key, value, range });
            }
        }
        Ok(())
    }

    /// The spec back as `key=value,...` (only what differs from none).
    pub fn spec(&self) -> String {
        let mut out = Vec::new();
        for (k, v) in [
            ("slip", self.slip),
            ("distance", self.distance),
            ("angle", self.angle),
            ("stall", self.stall),
            ("odometry", self.odometry),
        ] {
            if v > 0.0 {
                out.push(format!("{k}={v}"));
            }
        }
        let s = if out.is_empty() {
            "none".to_string()
        } else {
            out.join(",")
        };
        if self.open_loop {
            format!("{s} (open loop)")
        } else {
            s
        }
    }
}

impl fmt::Display for Actuation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.spec())
    }
}

impl FromStr for Actuation {
    type Err = ActuationError;

    /// `slip=0.05,angle=2,stall=0.01` (spaces allowed, `none` for none);
    /// closed loop (`--open-loop` sets the other).
    fn from_str(s: &str) -> Result<Actuation, ActuationError> {
        let mut a = Actuation::default();
        if s.trim() == "none" {
            return Ok(a);
        }
        for it in crate::noise::spec_items(s) {
            let crate::noise::SpecItem {
                item,
                text,
                key,
                value,
            } = it.map_err(|(item, text)| ActuationError::NotKeyValue {
                item,
                text: text.into(),
            })?;
            let v: f32 = value.parse().map_err(|_| ActuationError::NotANumber {
                item,
                text: text.into(),
                key: key.into(),
            })?;
            match key {
                "slip" => a.slip = v,
                "distance" => a.distance = v,
                "angle" => a.angle = v,
                "stall" => a.stall = v,
                "odometry" => a.odometry = v,
                _ => {
                    return Err(ActuationError::UnknownKey {
                        item,
                        text: text.into(),
                        key: key.into(),
                    })
                }
            }
        }
        a.validate()?;
        Ok(a)
    }
}

/// One step's draws: how much of the commanded motion happens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepDraw {
    /// Fraction lost to slip, `U[0, 2 slip]`.
    pub slip: f32,
    /// Fractional length error, normal.
    pub distance: f32,
    /// Heading error, radians, normal.
    pub angle: f32,
    pub stalled: bool,
    /// Fractional odometry error, normal.
    pub odometry: f32,
}

impl StepDraw {
    /// Draws in a fixed order (every key every step), so one seed and one
    /// sequence of actions give one trajectory, replays included.
    pub(crate) fn draw(a: &Actuation, rng: &mut impl rand::Rng) -> StepDraw {
        let slip = rng.random::<f32>() * 2.0 * a.slip;
        let distance = normal(rng) * a.distance;
        let angle = normal(rng) * a.angle.to_radians();
        let stalled = rng.random::<f32>() < a.stall;
        let odometry = normal(rng) * a.odometry;
        StepDraw {
            slip,
            distance,
            angle,
            stalled,
            odometry,
        }
    }
}

/// A standard normal draw (Box-Muller), clamped to 4 sigma.
fn normal(rng: &mut impl rand::Rng) -> f32 {
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
    z.clamp(-4.0, 4.0) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spec_sets_every_key_and_reads_back() {
        let a: Actuation = "slip=0.05, angle=2,stall=0.01,distance=0.1,odometry=0.02"
            .parse()
            .unwrap();
        assert_eq!(a.slip, 0.05);
        assert_eq!(a.angle, 2.0);
        assert!(!a.open_loop);
        assert_eq!(a.spec().parse::<Actuation>().unwrap(), a);
        assert_eq!("none".parse::<Actuation>().unwrap(), Actuation::default());
        assert!(!Actuation::default().is_noisy());
        assert!(!Actuation {
            open_loop: true,
            ..Default::default()
        }
        .is_noisy());
    }

    #[test]
    fn a_bad_actuation_spec_names_the_item_and_key() {
        let msg = "slip=0.05,slop=1"
            .parse::<Actuation>()
            .unwrap_err()
            .to_string();
        assert!(msg.contains("item 2") && msg.contains("`slop`"), "{msg}");
        let msg = "slip=0.9".parse::<Actuation>().unwrap_err().to_string();
        assert!(msg.contains("`slip`") && msg.contains("[0, 0.5]"), "{msg}");
        let msg = "angle=NaN".parse::<Actuation>().unwrap_err().to_string();
        assert!(msg.contains("`angle`"), "{msg}");
        let msg = "slip".parse::<Actuation>().unwrap_err().to_string();
        assert!(msg.contains("key=value"), "{msg}");
        let msg = "stall=often".parse::<Actuation>().unwrap_err().to_string();
        assert!(msg.contains("not a number"), "{msg}");
    }
}
