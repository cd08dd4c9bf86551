//! `geosem play --report`: people's games beside the robot's run from the
//! same start, as the paper's Table 1 (Markdown) and a plot (SVG).

use std::process::Command;

fn game(player: &str, time: f64, found: bool) -> String {
    serde_json::json!({
        "world": "paper-cup", "world_source": "paper-cup", "target": "Cup",
        "start": {"x": 1.0, "y": 2.5, "yaw": 0.0}, "seed": 0, "player": player,
        "actions": ["forward", if found { "stop_found" } else { "stop_not_found" }],
        "steps": 2, "sim_time": time, "motion_time": 0.5, "think_time": time - 0.5,
        "path_length": 0.25, "shortest": 2.7,
        "ending": if found { "found" } else { "gave_up" },
        "found": found, "spl": if found { 0.5 } else { 0.0 }, "finished_unix": 1
    })
    .to_string()
}

#[test]
fn the_report_sets_people_beside_the_robot_and_plots_each_player() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results.jsonl");
    let lines = [
        game("ann", 20.0, true),
        game("bob", 40.0, true),
        game("cy", 100.0, false),
    ];
    std::fs::write(&results, lines.join("\n") + "\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(["play", "--report"])
        .arg(&results)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("## paper-cup: find the Cup (3 games, 1 start)"),
        "{text}"
    );
    assert!(
        text.contains("| people | 3 | 2 | 20.0 | 40.0 | 30.0 | 30.0 | 0.67 | 0.333 |"),
        "{text}"
    );
    // The robot solves paper-cup from the world's start (README: 16 actions).
    let robot = text
        .lines()
        .find(|l| l.starts_with("| geosem robot, same starts | 1 | 1 |"))
        .unwrap_or_else(|| panic!("no robot row: {text}"));
    assert!(robot.ends_with("| 1.00 | 1.000 |"), "{robot}");
    let svg = std::fs::read_to_string(dir.path().join("report.svg")).unwrap();
    assert_eq!(svg.matches("<rect x=").count(), 3, "a bar per game");
    assert!(svg.contains(">cy<") && svg.contains("robot "), "{svg}");
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("| people | 3 | 2 |"));
}

#[test]
fn a_damaged_results_file_is_an_error_naming_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results.jsonl");
    std::fs::write(&results, game("ann", 20.0, true) + "\n{\"world\": 3}\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(["play", "--report"])
        .arg(&results)
        .arg("--out")
        .arg(dir.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("results.jsonl:2:"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
