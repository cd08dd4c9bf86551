//! The results file of `geosem play`: one JSON object per line, one line
//! per finished game, appended and synced to disk when the game ends. A
//! line torn by a crash is closed before the next game is appended, so it
//! can never swallow a later record; loading names the file and line of
//! anything it cannot read.

use geosem_sim::StartPose;
use serde::{Deserialize, Serialize};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ResultsError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}: {source}")]
    Parse {
        path: PathBuf,
        line: usize,
        #[source]
        source: serde_json::Error,
    },
    #[error("{path}:{line}: field `{field}`: {problem}")]
    Invalid {
        path: PathBuf,
        line: usize,
        field: &'static str,
        problem: String,
    },
}

/// How a game ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Ending {
    /// Stopped declaring found, and the simulator agreed.
    Found,
    /// Stopped declaring found, but the target was not in view within the
    /// success distance.
    WrongStop,
    /// Gave up (the robot's `stop_not_found`).
    GaveUp,
    /// Reached the step limit.
    StepLimit,
}

/// One finished game.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GameRecord {
    pub world: String,
    /// The world as given to `geosem play --world` (an embedded name or a
    /// file path): where the report finds it again.
    pub world_source: String,
    pub target: String,
    /// The start pose (metres, yaw in degrees) as in world files.
    pub start: StartPose,
    pub seed: u64,
    pub player: String,
    /// Every action, by the engine's names (`forward`, `rotate_left`, ...).
    pub actions: Vec<String>,
    pub steps: u32,
    /// Comparable with the robot's simulated time: motion time plus the
    /// time the player took to decide (the robot's is its decision time).
    pub sim_time: f64,
    pub motion_time: f64,
    pub think_time: f64,
    pub path_length: f64,
    /// Geodesic shortest path to a success pose (SPL's denominator).
    pub shortest: Option<f64>,
    pub ending: Ending,
    /// Success: declared found while the simulator's success check held.
    pub found: bool,
    pub spl: f64,
    /// When the game ended, seconds since 1970.
    pub finished_unix: u64,
}

/// Appends one record and syncs it to disk.
pub(crate) fn append(path: &Path, record: &GameRecord) -> Result<(), ResultsError> {
    let io = |source| ResultsError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .append(true)
        .create(true)
        .open(path)
        .map_err(io)?;
    let len = f.metadata().map_err(io)?.len();
    let mut line = String::new();
    if len > 0 {
        // A torn last line (a crash mid-write) gets its own end, so this
        // record starts a line of its own.
        let mut last = [0u8; 1];
        f.seek(SeekFrom::Start(len - 1)).map_err(io)?;
        f.read_exact(&mut last).map_err(io)?;
        if last[0] != b'\n' {
            line.push('\n');
        }
    }
    line.push_str(&serde_json::to_string(record).map_err(|e| io(std::io::Error::other(e)))?);
    line.push('\n');
    f.write_all(line.as_bytes()).map_err(io)?;
    f.sync_data().map_err(io)
}

/// Reads every record; blank lines are skipped.
pub fn load(path: &Path) -> Result<Vec<GameRecord>, ResultsError> {
    let text = std::fs::read_to_string(path).map_err(|source| ResultsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Reads records from text; `path` is for messages.
pub(crate) fn parse(text: &str, path: &Path) -> Result<Vec<GameRecord>, ResultsError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r: GameRecord = serde_json::from_str(line).map_err(|source| ResultsError::Parse {
            path: path.to_path_buf(),
            line: i + 1,
            source,
        })?;
        let invalid = |field, problem: &str| ResultsError::Invalid {
            path: path.to_path_buf(),
            line: i + 1,
            field,
            problem: problem.to_string(),
        };
        for (field, v) in [
            ("sim_time", r.sim_time),
            ("path_length", r.path_length),
            ("spl", r.spl),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(invalid(field, "must be a finite number >= 0"));
            }
        }
        if r.spl > 1.0 {
            return Err(invalid("spl", "must be at most 1"));
        }
        if let Some(a) = r
            .actions
            .iter()
            .find(|a| geosem_engine::Action::from_name(a).is_none())
        {
            return Err(invalid("actions", &format!("unknown action `{a}`")));
        }
        out.push(r);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn record(player: &str, time: f64, found: bool) -> GameRecord {
        GameRecord {
            world: "paper-cup".into(),
            world_source: "paper-cup".into(),
            target: "Cup".into(),
            start: StartPose {
                x: 1.0,
                y: 2.5,
                yaw: 0.0,
            },
            seed: 0,
            player: player.into(),
            actions: vec!["forward".into(), "stop_found".into()],
            steps: 2,
            sim_time: time,
            motion_time: 0.5,
            think_time: time - 0.5,
            path_length: 0.25,
            shortest: Some(0.25),
            ending: if found { Ending::Found } else { Ending::GaveUp },
            found,
            spl: if found { 1.0 } else { 0.0 },
            finished_unix: 1,
        }
    }

    #[test]
    fn appended_games_load_back_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/results.jsonl");
        append(&path, &record("ann", 10.0, true)).unwrap();
        append(&path, &record("bob", 20.0, false)).unwrap();
        let back = load(&path).unwrap();
        assert_eq!(
            back,
            vec![record("ann", 10.0, true), record("bob", 20.0, false)]
        );
    }

    #[test]
    fn a_torn_last_line_does_not_swallow_the_next_game() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.jsonl");
        append(&path, &record("ann", 10.0, true)).unwrap();
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"{\"world\": \"paper-c").unwrap();
        drop(f);
        append(&path, &record("bob", 20.0, false)).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(
            serde_json::from_str::<GameRecord>(lines[2]).unwrap().player,
            "bob"
        );
        // The torn line is an error naming its line, not a silent skip.
        let e = load(&path).unwrap_err().to_string();
        assert!(e.contains("results.jsonl:2:"), "{e}");
    }

    #[test]
    fn bad_fields_are_errors_naming_line_and_field() {
        let good = serde_json::to_string(&record("ann", 1.0, true)).unwrap();
        let bad = good.replace("\"stop_found\"", "\"jump\"");
        let e = parse(&format!("{good}\n\n{bad}\n"), Path::new("r.jsonl"))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "r.jsonl:3: field `actions`: unknown action `jump`");
        let neg = good.replace("\"sim_time\":1.0", "\"sim_time\":-1.0");
        let e = parse(&neg, Path::new("r.jsonl")).unwrap_err().to_string();
        assert!(e.contains("r.jsonl:1: field `sim_time`"), "{e}");
        let e = parse("[1,2]", Path::new("r.jsonl"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("r.jsonl:1: "), "{e}");
    }
}
