//! The simulated detector's noise, as a user sets it: in a world file
//! (`noise: { miss: 0.2 }`), in a suite file (the same map, for every
//! episode) and on the command line (`--noise miss=0.2,confusion=0.1`).
//!
//! | key | meaning |
//! |---|---|
//! | `miss` | fraction of frames in which a visible object is not reported |
//! | `miss_frames` | mean length of one miss, frames (geometric; 1: every frame drawn anew) |
//! | `confusion` | probability per frame that a reported object gets another class |
//! | `false_positive` | probability per frame of one spurious detection |
//!
//! A miss persists: once an object is missed it stays missed for a drawn
//! number of frames (what a real detector does with a hard viewpoint or bad
//! light), so `miss: 0.2` hides an object for runs of frames, not for
//! scattered single ones. Rates are in `[0, 1]`; the default is no noise,
//! and a rate of 0 draws no random number at all, so a noise-free run is the
//! same as before noise existed.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The keys of a noise spec, in the order they are documented.
pub(crate) const NOISE_KEYS: [&str; 4] = ["miss", "miss_frames", "confusion", "false_positive"];

/// Mean length of a miss when the spec does not say, frames.
pub(crate) const DEFAULT_MISS_FRAMES: f32 = 5.0;

/// Detector noise rates. `Default` is noise-free.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    #[serde(default, skip_serializing_if = "is_zero")]
    pub miss: f32,
    #[serde(
        default = "default_miss_frames",
        skip_serializing_if = "is_default_miss_frames"
    )]
    pub miss_frames: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub confusion: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub false_positive: f32,
}

fn is_zero(v: &f32) -> bool {
    *v == 0.0
}
fn default_miss_frames() -> f32 {
    DEFAULT_MISS_FRAMES
}
fn is_default_miss_frames(v: &f32) -> bool {
    *v == DEFAULT_MISS_FRAMES
}

impl Default for Noise {
    fn default() -> Self {
        Noise {
            miss: 0.0,
            miss_frames: DEFAULT_MISS_FRAMES,
            confusion: 0.0,
            false_positive: 0.0,
        }
    }
}

/// What is wrong with a noise spec. `item` is the 1-based position of the
/// `key=value` item in a command-line spec (0 in a YAML map).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoiseError {
    #[error("item {item} (`{text}`): unknown key `{key}` (known: {}){}", NOISE_KEYS.join(", "), suggestion(.key))]
    UnknownKey {
        item: usize,
        text: String,
        key: String,
    },
    #[error("item {item} (`{text}`): needs `key=value` (keys: {})", NOISE_KEYS.join(", "))]
    NotKeyValue { item: usize, text: String },
    #[error("item {item} (`{text}`): `{key}` is not a number")]
    NotANumber {
        item: usize,
        text: String,
        key: String,
    },
    #[error("`{key}` = {value}: {range}")]
    OutOfRange {
        key: &'static str,
        value: f32,
        range: &'static str,
    },
    #[error("item {item} (`{text}`): `{key}` is given twice")]
    Duplicate {
        item: usize,
        text: String,
        key: String,
    },
}

/// ", did you mean `miss`?" for a key close to a known one.
fn suggestion(key: &str) -> String {
    let best = NOISE_KEYS
        .iter()
        .map(|k| (edit_distance(key, k), *k))
        .min()
        .filter(|(d, k)| *d <= 2.max(k.len() / 3) || k.starts_with(key) || key.starts_with(k));
    match best {
        Some((_, k)) => format!(", did you mean `{k}`?"),
        None => String::new(),
    }
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = if ca == *cb {
                prev
            } else {
                1 + prev.min(row[j]).min(cur)
            };
            prev = cur;
        }
    }
    row[b.len()]
}

impl Noise {
    /// No noise at all.
    pub fn none() -> Noise {
        Noise::default()
    }

    /// Any rate above 0.
    pub fn is_noisy(&self) -> bool {
        self.miss > 0.0 || self.confusion > 0.0 || self.false_positive > 0.0
    }

    /// Rates in `[0, 1]`, `miss_frames` at least 1 (all finite).
    pub fn validate(&self) -> Result<(), NoiseError> {
        for (key, value) in [
            ("miss", self.miss),
            ("confusion", self.confusion),
            ("false_positive", self.false_positive),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(NoiseError::OutOfRange {
                    key,
                    value,
                    range: "must be in [0, 1]",
                });
            }
        }
        if !(self.miss_frames >= 1.0 && self.miss_frames <= 1.0e6) {
            return Err(NoiseError::OutOfRange {
                key: "miss_frames",
                value: self.miss_frames,
                range: "must be in [1, 1e6] frames",
            });
        }
        Ok(())
    }

    /// The spec back as `key=value,...` (only what differs from no noise).
    pub fn spec(&self) -> String {
        let mut out = Vec::new();
        if self.miss > 0.0 {
            out.push(format!("miss={}", self.miss));
            if self.miss_frames != DEFAULT_MISS_FRAMES {
                out.push(format!("miss_frames={}", self.miss_frames));
            }
        }
        if self.confusion > 0.0 {
            out.push(format!("confusion={}", self.confusion));
        }
        if self.false_positive > 0.0 {
            out.push(format!("false_positive={}", self.false_positive));
        }
        if out.is_empty() {
            "none".into()
        } else {
            out.join(",")
        }
    }
}

impl fmt::Display for Noise {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.spec())
    }
}

/// One `key=value` item of a command-line spec (`--noise`, `--actuation`):
/// its 1-based position, its text, and its key and value, trimmed.
pub(crate) struct SpecItem<'a> {
    pub item: usize,
    pub text: &'a str,
    pub key: &'a str,
    pub value: &'a str,
}

/// The items of a comma-separated spec, empty ones skipped; an item without
/// `=` is `Err((item, text))`.
pub(crate) fn spec_items(s: &str) -> impl Iterator<Item = Result<SpecItem<'_>, (usize, &str)>> {
    s.split(',').enumerate().filter_map(|(k, raw)| {
        let text = raw.trim();
        if text.is_empty() {
            return None;
        }
        Some(match text.split_once('=') {
            Some((key, value)) => Ok(SpecItem {
                item: k + 1,
                text,
                key: key.trim(),
                value: value.trim(),
            }),
            None => Err((k + 1, text)),
        })
    })
}

impl FromStr for Noise {
    type Err = NoiseError;

    /// `miss=0.2,confusion=0.1,false_positive=0.05` (spaces allowed, keys
    /// in any order, `none` or an empty spec for no noise).
    fn from_str(s: &str) -> Result<Noise, NoiseError> {
        let mut noise = Noise::default();
        if s.trim() == "none" {
            return Ok(noise);
        }
        let mut seen: Vec<&str> = Vec::new();
        for it in spec_items(s) {
            let SpecItem {
                item,
                text,
                key,
                value,
            } = it.map_err(|(item, text)| NoiseError::NotKeyValue {
                item,
                text: text.into(),
            })?;
            let Some(&known) = NOISE_KEYS.iter().find(|k| **k == key) else {
                return Err(NoiseError::UnknownKey {
                    item,
                    text: text.into(),
                    key: key.into(),
                });
            };
            if seen.contains(&known) {
                return Err(NoiseError::Duplicate {
                    item,
                    text: text.into(),
                    key: key.into(),
                });
            }
            seen.push(known);
            let v: f32 = value.parse().map_err(|_| NoiseError::NotANumber {
                item,
                text: text.into(),
                key: key.into(),
            })?;
            match known {
                "miss" => noise.miss = v,
                "miss_frames" => noise.miss_frames = v,
                "confusion" => noise.confusion = v,
                _ => noise.false_positive = v,
            }
        }
        noise.validate()?;
        Ok(noise)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spec_sets_every_key_and_keeps_the_default_mean_miss_length() {
        let n: Noise = "miss=0.2, confusion=0.1,false_positive=0.05"
            .parse()
            .unwrap();
        assert_eq!(
            n,
            Noise {
                miss: 0.2,
                miss_frames: DEFAULT_MISS_FRAMES,
                confusion: 0.1,
                false_positive: 0.05
            }
        );
        assert_eq!(n.spec().parse::<Noise>().unwrap(), n);
        assert_eq!("none".parse::<Noise>().unwrap(), Noise::none());
        assert!(!Noise::none().is_noisy());
    }

    #[test]
    fn a_misspelt_key_is_named_with_its_position_and_the_nearest_known_key() {
        let e = "miss=0.2,confussion=0.1".parse::<Noise>().unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("item 2"), "{msg}");
        assert!(msg.contains("`confussion`"), "{msg}");
        assert!(msg.contains("did you mean `confusion`"), "{msg}");
        assert!(msg.contains("false_positive"), "{msg}");
    }

    #[test]
    fn a_rate_outside_zero_to_one_is_refused_naming_the_key() {
        for (spec, key) in [
            ("miss=1.5", "miss"),
            ("confusion=-0.1", "confusion"),
            ("false_positive=NaN", "false_positive"),
            ("miss=0.1,miss_frames=0.5", "miss_frames"),
        ] {
            let msg = spec.parse::<Noise>().unwrap_err().to_string();
            assert!(msg.contains(&format!("`{key}`")), "{spec}: {msg}");
        }
        let msg = "miss=a lot".parse::<Noise>().unwrap_err().to_string();
        assert!(msg.contains("not a number"), "{msg}");
        let msg = "miss".parse::<Noise>().unwrap_err().to_string();
        assert!(msg.contains("key=value"), "{msg}");
        let msg = "miss=0.1,miss=0.2"
            .parse::<Noise>()
            .unwrap_err()
            .to_string();
        assert!(msg.contains("twice"), "{msg}");
    }
}
