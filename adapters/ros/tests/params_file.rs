//! The node's `params_file`: the rules' parameters every goal's engine runs
//! with, read once at start-up by the brain factories (no DDS here: the
//! configuration builder and the brain it makes). A bad file is a start-up
//! error naming the file and line; an empty `params_file` is the rule of
//! `geosem run --params` without the flag.

use geosem_ros::brain::{self, EngineBrain, UnknownFreeSpace};
use geosem_ros::{load_params, DetectorKind, NodeParams};
use std::path::{Path, PathBuf};

const BUILT_IN: &str = include_str!("../../../rules/params.yaml");

/// rules/params.yaml with its first `from` replaced, in `dir`.
fn edited(dir: &tempfile::TempDir, from: &str, to: &str) -> PathBuf {
    assert!(BUILT_IN.contains(from), "{from}");
    let path = dir.path().join("params.yaml");
    std::fs::write(&path, BUILT_IN.replacen(from, to, 1)).unwrap();
    path
}

/// The node's parameters from a ROS 2 parameter file naming `file`.
fn node_params(dir: &tempfile::TempDir, file: &Path) -> NodeParams {
    let ros = dir.path().join("geosem.yaml");
    std::fs::write(
        &ros,
        format!(
            "geosem:\n  ros__parameters:\n    params_file: {}\n",
            file.display()
        ),
    )
    .unwrap();
    load_params(&ros, "geosem").unwrap()
}

/// A goal's brain on `config`, as the factories make one.
fn goal(config: geosem_engine::EngineConfig) -> EngineBrain {
    let detector = geosem_sim::ColourKeyDetector::new(
        geosem_sim::Palette::default(),
        geosem_sim::ColourKeyOptions::default(),
    );
    EngineBrain::with_config(
        config,
        "Cup",
        Box::new(detector),
        Box::new(UnknownFreeSpace),
    )
    .unwrap()
}

#[test]
fn the_values_of_params_file_reach_the_engine_of_every_goal() {
    let dir = tempfile::tempdir().unwrap();
    let file = edited(
        &dir,
        "value: 0.5\n  unit: confidence",
        "value: 0.75\n  unit: confidence",
    );
    let p = node_params(&dir, &file);
    assert_eq!(p.params_file, file.display().to_string());
    let config = brain::engine_config(&p).unwrap();
    assert_eq!(config.params["found_confidence"], 0.75);
    // The node's own motion still sets the lattice.
    assert_eq!((config.step_m, config.rotation_deg), (p.step_m, 45));
    for _ in 0..2 {
        let b = goal(config.clone());
        assert_eq!(b.engine().config().params["found_confidence"], 0.75);
    }
}

#[test]
fn an_empty_params_file_is_the_checkouts_or_the_built_in_one() {
    let p = NodeParams::default();
    assert!(p.params_file.is_empty());
    let config = brain::engine_config(&p).unwrap();
    let (file, _) = geosem_engine::resolve_params(None).unwrap();
    assert_eq!(config.params, file.values());
    assert_eq!(
        config.params["found_confidence"],
        geosem_engine::ParamFile::embedded().unwrap().values()["found_confidence"]
    );
}

#[test]
fn an_unknown_parameter_in_params_file_stops_the_start_up_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = edited(&dir, "found_blocked:", "found_blockd:");
    let line = BUILT_IN
        .lines()
        .position(|l| l == "found_blocked:")
        .unwrap()
        + 1;
    let mut p = node_params(&dir, &file);
    let e = brain::engine_config(&p).unwrap_err().to_string();
    let want = format!(
        "cannot set up the brain: params_file: {}:{line}: unknown parameter `found_blockd`",
        file.display()
    );
    assert!(e.starts_with(&want), "{e}");
    // The node's factory reads it before it loads a model: the start-up
    // error is the file's, not a missing model's.
    p.detector = DetectorKind::Onnx;
    let e = brain::factory(&p).err().expect("refused").to_string();
    assert!(e.starts_with(&want), "{e}");
}

#[test]
fn a_params_file_that_is_not_there_is_named() {
    let p = NodeParams {
        params_file: "/nonexistent/params.yaml".into(),
        ..NodeParams::default()
    };
    let e = brain::engine_config(&p).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "cannot set up the brain: params_file: /nonexistent/params.yaml: cannot read"
        ),
        "{e}"
    );
}
