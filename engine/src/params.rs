//! The policy's parameters as data: rules/params.yaml gives every threshold
//! and weight the rules read by name (`param(name, value)`) and the engine
//! reads itself, with its unit, its range and what it does. The file is
//! read at run time, so a changed value needs no build; the copy built in
//! is the default and names the parameters that exist.

use serde::Deserialize;
use serde_saphyr::Spanned;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The parameters file this binary was built with.
const EMBEDDED_PATH: &str = "rules/params.yaml";
const EMBEDDED: &str = include_str!("../../rules/params.yaml");

/// A parameters file could not be used: where, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParamsError {
    #[error("{path}: cannot read: {message}")]
    Io { path: String, message: String },
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        path: String,
        line: u32,
        column: u32,
        message: String,
    },
    #[error("{path}:{line}: unknown parameter `{name}` (the parameters are those of {EMBEDDED_PATH}: {known})")]
    Unknown {
        path: String,
        line: u32,
        name: String,
        known: String,
    },
    #[error("{path}:{line}: {name}: {message}")]
    Invalid {
        path: String,
        line: u32,
        name: String,
        message: String,
    },
    #[error(
        "{path}: parameter `{name}` is missing (every parameter of {EMBEDDED_PATH} needs a value)"
    )]
    Missing { path: String, name: String },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EntryFile {
    value: f64,
    unit: String,
    range: [f64; 2],
    doc: String,
}

/// One parameter: its value and what it means.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    pub value: f64,
    pub unit: String,
    /// The lowest and the highest value it may take.
    pub range: [f64; 2],
    pub doc: String,
    /// Where the file sets it (1-based).
    pub line: u32,
}

/// A parameters file: every parameter by name.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamFile {
    pub path: String,
    pub params: BTreeMap<String, ParamSpec>,
}

impl ParamFile {
    /// The file built into this binary: every parameter that exists.
    pub fn embedded() -> Result<&'static ParamFile, ParamsError> {
        static FILE: OnceLock<Result<ParamFile, ParamsError>> = OnceLock::new();
        FILE.get_or_init(|| ParamFile::parse_file(EMBEDDED_PATH, EMBEDDED))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Parse a parameters file: it sets every parameter of the embedded
    /// one, and no other, each within its range.
    pub fn parse(path: &str, text: &str) -> Result<ParamFile, ParamsError> {
        let file = ParamFile::parse_file(path, text)?;
        let known = ParamFile::embedded()?;
        for (name, spec) in &file.params {
            if !known.params.contains_key(name) {
                return Err(ParamsError::Unknown {
                    path: path.to_string(),
                    line: spec.line,
                    name: name.clone(),
                    known: known.params.keys().cloned().collect::<Vec<_>>().join(", "),
                });
            }
        }
        if let Some(name) = known.params.keys().find(|n| !file.params.contains_key(*n)) {
            return Err(ParamsError::Missing {
                path: path.to_string(),
                name: name.clone(),
            });
        }
        Ok(file)
    }

    pub fn load(path: &Path) -> Result<ParamFile, ParamsError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ParamsError::Io {
            path: shown.clone(),
            message: e.to_string(),
        })?;
        ParamFile::parse(&shown, &text)
    }

    /// The file's entries, each checked on its own (no names compared).
    fn parse_file(path: &str, text: &str) -> Result<ParamFile, ParamsError> {
        let raw: BTreeMap<String, Spanned<EntryFile>> =
            serde_saphyr::from_str(text).map_err(|e| {
                let (line, column) = e
                    .location()
                    .map(|l| (l.line() as u32, l.column() as u32))
                    .unwrap_or((0, 0));
                let message = e.without_snippet().to_string();
                let message = message.lines().next().unwrap_or("").to_string();
                ParamsError::Parse {
                    path: path.to_string(),
                    line,
                    column,
                    message,
                }
            })?;
        let mut params = BTreeMap::new();
        for (name, entry) in raw {
            // The span starts at the entry's first field, a line below its name.
            let line = (entry.referenced.line() as u32).saturating_sub(1).max(1);
            let e = entry.value;
            let bad = |message: String| ParamsError::Invalid {
                path: path.to_string(),
                line,
                name: name.clone(),
                message,
            };
            let [lo, hi] = e.range;
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(bad(format!("range [{lo}, {hi}] is not [lowest, highest]")));
            }
            if !e.value.is_finite() || e.value < lo || e.value > hi {
                return Err(bad(format!(
                    "value {} is outside its range [{lo}, {hi}] {}",
                    e.value, e.unit
                )));
            }
            params.insert(
                name,
                ParamSpec {
                    value: e.value,
                    unit: e.unit,
                    range: e.range,
                    doc: e.doc,
                    line,
                },
            );
        }
        Ok(ParamFile {
            path: path.to_string(),
            params,
        })
    }

    /// Name and value of every parameter, as the rules read them.
    pub fn values(&self) -> BTreeMap<String, f64> {
        self.params
            .iter()
            .map(|(k, s)| (k.clone(), s.value))
            .collect()
    }

    /// `name value (built in: was)` for each value that differs from the
    /// one `built` sets: what a run says it took from a file.
    pub fn differences(&self, built: &ParamFile) -> Vec<String> {
        self.params
            .iter()
            .filter_map(|(name, s)| {
                let was = built.params.get(name)?.value;
                (was != s.value).then(|| format!("{name} {} (built in: {was})", s.value))
            })
            .collect()
    }

    /// Check a value set elsewhere (a configuration file, a fixture case)
    /// against this file: a known name, within its range.
    pub fn check(&self, name: &str, value: f64) -> Result<(), String> {
        let Some(spec) = self.params.get(name) else {
            return Err(format!(
                "unknown parameter `{name}` (the parameters are those of {}: {})",
                self.path,
                self.params.keys().cloned().collect::<Vec<_>>().join(", ")
            ));
        };
        let [lo, hi] = spec.range;
        if !value.is_finite() || value < lo || value > hi {
            return Err(format!(
                "{name}: value {value} is outside its range [{lo}, {hi}] {}",
                spec.unit
            ));
        }
        Ok(())
    }
}

/// The parameters the engine reads itself (the rules read every parameter
/// as a `param` fact), taken once from a checked configuration: no part of
/// the engine looks one up by name or writes a value of its own for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EngineParams {
    /// Free floor that makes a visited heading worth coming back to (m).
    pub clearance: f64,
    /// Seconds of driving a frontier next to a thing worth 1 is worth.
    pub frontier_worth_s: f64,
    /// How near a target counts as found when blocked or hidden (m).
    pub found_blocked: f64,
    /// How near a target's estimated distance counts as found (m).
    pub found_estimate: f64,
}

impl EngineParams {
    /// The values of `values` (a configuration's `params`, checked by
    /// [`crate::EngineConfig::validate`]); a missing one is an error.
    pub(crate) fn from_values(
        path: &str,
        values: &BTreeMap<String, f64>,
    ) -> Result<Self, ParamsError> {
        let get = |name: &str| {
            values
                .get(name)
                .copied()
                .ok_or_else(|| ParamsError::Missing {
                    path: path.to_string(),
                    name: name.to_string(),
                })
        };
        Ok(EngineParams {
            clearance: get("clearance")?,
            frontier_worth_s: get("frontier_worth_s")?,
            found_blocked: get("found_blocked")?,
            found_estimate: get("found_estimate")?,
        })
    }
}

/// The parameters file of the checkout this binary was built in
/// (rules/params.yaml beside the rules file it was built from), when it is
/// there: inside the checkout it is read instead of the copy built in.
pub(crate) fn checkout_params() -> Option<PathBuf> {
    let path = crate::policy::rules_built_from()
        .parent()?
        .join("params.yaml");
    path.is_file().then_some(path)
}

/// The parameters a run uses: `explicit` (`--params FILE`), else the
/// checkout's rules/params.yaml, else the copy built in; and the file read,
/// `None` for the built-in one.
pub fn resolve(explicit: Option<&Path>) -> Result<(ParamFile, Option<PathBuf>), ParamsError> {
    let path = explicit.map(Path::to_path_buf).or_else(checkout_params);
    match path {
        Some(p) => Ok((ParamFile::load(&p)?, Some(p))),
        None => Ok((ParamFile::embedded()?.clone(), None)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_file_parses_and_every_value_lies_in_its_range() {
        let file = ParamFile::embedded().unwrap();
        assert!(file.params.len() >= 20, "{:?}", file.params.keys());
        for (name, s) in &file.params {
            assert!(file.check(name, s.value).is_ok(), "{name}");
            assert!(!s.doc.is_empty() && !s.unit.is_empty(), "{name}");
        }
        // Lines point at the entry's name.
        let line = file.params["found_confidence"].line as usize;
        assert!(EMBEDDED
            .lines()
            .nth(line - 1)
            .unwrap()
            .starts_with("found_confidence:"));
    }

    #[test]
    fn an_unknown_name_is_an_error_at_its_line() {
        let text = format!(
            "{EMBEDDED}\nturn_treshold:\n  value: 0.3\n  unit: x\n  range: [0, 1]\n  doc: typo\n"
        );
        let err = ParamFile::parse("p.yaml", &text).unwrap_err();
        let line = text.lines().position(|l| l == "turn_treshold:").unwrap() + 1;
        match &err {
            ParamsError::Unknown { line: l, name, .. } => {
                assert_eq!((*l as usize, name.as_str()), (line, "turn_treshold"))
            }
            e => panic!("{e}"),
        }
        assert!(err
            .to_string()
            .starts_with(&format!("p.yaml:{line}: unknown parameter `turn_treshold`")));
    }

    #[test]
    fn a_value_outside_its_range_or_a_missing_one_is_an_error() {
        let out = EMBEDDED.replacen(
            "value: 0.5\n  unit: confidence",
            "value: 1.5\n  unit: confidence",
            1,
        );
        let err = ParamFile::parse("p.yaml", &out).unwrap_err().to_string();
        assert!(
            err.contains("found_confidence: value 1.5 is outside its range [0, 1]"),
            "{err}"
        );
        let start = EMBEDDED.find("alpha:").unwrap();
        let end = EMBEDDED[start..].find("beta:").unwrap() + start;
        let missing = format!("{}{}", &EMBEDDED[..start], &EMBEDDED[end..]);
        let err = ParamFile::parse("p.yaml", &missing).unwrap_err();
        assert_eq!(
            err,
            ParamsError::Missing {
                path: "p.yaml".into(),
                name: "alpha".into()
            }
        );
    }

    #[test]
    fn a_misspelled_field_or_broken_yaml_names_its_line() {
        let text = EMBEDDED.replacen("  unit: confidence", "  units: confidence", 1);
        match ParamFile::parse("p.yaml", &text).unwrap_err() {
            ParamsError::Parse { line, message, .. } => {
                assert!(line > 0 && message.contains("units"), "{line} {message}")
            }
            e => panic!("{e}"),
        }
        assert!(matches!(
            ParamFile::parse("p.yaml", "a: [").unwrap_err(),
            ParamsError::Parse { .. }
        ));
    }

    #[test]
    fn a_changed_value_is_read_from_the_file() {
        let text = EMBEDDED.replacen("value: 0.32", "value: 0.1", 1);
        let file = ParamFile::parse("p.yaml", &text).unwrap();
        assert_eq!(file.values()["turn_threshold"], 0.1);
        assert_eq!(
            ParamFile::embedded().unwrap().values()["turn_threshold"],
            0.32
        );
    }
}
