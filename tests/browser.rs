//! The page in a real browser (headless Chromium through chromedriver):
//! a person's game of paper-cup played with key presses until FOUND and
//! saved, and the viewer's step slider on a finished run. With
//! `GEOSEM_SCREENSHOTS=DIR` the tests also save their screenshots there
//! (the README's pictures come from this).

#[path = "support/webdriver.rs"]
mod webdriver;

use serde_json::{json, Value};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;
use webdriver::{key, Browser};

/// A running `geosem` whose stdout lines arrive on a channel; killed on drop.
struct Geosem {
    child: Child,
    lines: mpsc::Receiver<String>,
}

impl Geosem {
    fn start(args: &[&str]) -> Geosem {
        let mut child = Command::new(env!("CARGO_BIN_EXE_geosem"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("geosem starts");
        let out = child.stdout.take().expect("stdout");
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Geosem { child, lines }
    }

    /// The first line starting with `prefix`, within `timeout`.
    fn line(&self, prefix: &str, timeout: Duration) -> String {
        let t0 = std::time::Instant::now();
        loop {
            let left = timeout.saturating_sub(t0.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(l) if l.starts_with(prefix) => return l,
                Ok(_) => {}
                Err(e) => panic!("no `{prefix}` line from geosem: {e}"),
            }
        }
    }

    /// The URL on a `prefix  http://...` line.
    fn url(&self, prefix: &str) -> String {
        let l = self.line(prefix, Duration::from_secs(120));
        l.split_whitespace()
            .find(|w| w.starts_with("http://"))
            .unwrap_or_else(|| panic!("no URL in `{l}`"))
            .to_string()
    }
}

impl Drop for Geosem {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The robot's own episode on paper-cup as `geosem run` prints it: the
/// action and rule of every step.
fn robot_steps() -> Vec<(String, String)> {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(["run", "--world", "paper-cup", "--out"])
        .arg(dir.path())
        .output()
        .expect("geosem run");
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            w.next()?.parse::<u32>().ok()?;
            let action = w.next()?.to_string();
            let rule = w.next()?.trim_matches(['[', ']']).to_string();
            Some((action, rule))
        })
        .collect()
}

fn save_screenshot(b: &Browser, name: &str) {
    if let Some(dir) = std::env::var_os("GEOSEM_SCREENSHOTS") {
        let path = std::path::Path::new(&dir).join(name);
        std::fs::write(&path, b.screenshot()).expect("screenshot written");
    }
}

#[test]
fn a_person_plays_paper_cup_with_the_keyboard_to_found_and_the_game_is_saved() {
    let Some(browser) = Browser::start() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results.jsonl");
    let geosem = Geosem::start(&[
        "play",
        "--world",
        "paper-cup",
        "--port",
        "0",
        "--results",
        results.to_str().unwrap(),
    ]);
    let url = geosem.url("open:");
    assert!(
        url.starts_with("http://127.0.0.1:"),
        "loopback by default: {url}"
    );
    browser.goto(&format!("{url}?player=webdriver"));
    browser.wait_for(
        "return document.body.dataset.state === 'playing'",
        Duration::from_secs(20),
    );
    assert_eq!(
        browser.exec(
            "return document.getElementById('target').textContent",
            vec![]
        ),
        json!("Cup")
    );
    // The ego view is at the robot's resolution.
    let size = browser.wait_for(
        "const i = document.getElementById('ego'); return i.complete && i.naturalWidth ? [i.naturalWidth, i.naturalHeight] : null",
        Duration::from_secs(10),
    );
    assert_eq!(size, json!([320, 240]));
    // Drive the robot's own way to the cup, one key press per action.
    let steps = robot_steps();
    assert_eq!(steps.last().map(|s| s.0.as_str()), Some("stop_found"));
    for (action, _) in &steps {
        let k = match action.as_str() {
            "forward" => key::UP,
            "backward" => key::DOWN,
            "rotate_left" => key::LEFT,
            "rotate_right" => key::RIGHT,
            "stop_found" => key::SPACE,
            other => panic!("unexpected action {other}"),
        };
        browser.press(k);
    }
    browser.wait_for(
        "return document.body.dataset.state === 'over'",
        Duration::from_secs(30),
    );
    assert_eq!(
        browser.exec(
            "return document.getElementById('verdict').textContent",
            vec![]
        ),
        json!("FOUND")
    );
    assert_eq!(
        browser.exec("return document.getElementById('step').textContent", vec![]),
        json!(steps.len().to_string())
    );
    // The player's map and the robot's from the same start, side by side.
    browser.wait_for(
        "return ['map-player', 'map-robot'].every(id => { const i = document.getElementById(id); return i.complete && i.naturalWidth > 100 })",
        Duration::from_secs(60),
    );
    save_screenshot(&browser, "play.png");
    let text = std::fs::read_to_string(&results).expect("results file");
    let games: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(games.len(), 1, "{text}");
    let g = &games[0];
    assert_eq!(g["world"], "paper-cup");
    assert_eq!(g["target"], "Cup");
    assert_eq!(g["player"], "webdriver");
    assert_eq!(g["found"], true);
    assert_eq!(g["ending"], "found");
    assert_eq!(g["start"], json!({"x": 1.0, "y": 2.5, "yaw": 0.0}));
    let actions: Vec<&str> = steps.iter().map(|s| s.0.as_str()).collect();
    assert_eq!(g["actions"], json!(actions));
    assert!(g["spl"].as_f64().unwrap() > 0.99, "the robot's path: {g}");
    assert!(g["sim_time"].as_f64().unwrap() >= g["motion_time"].as_f64().unwrap());
    drop(geosem);
}

#[test]
fn the_viewer_slider_shows_the_rule_of_the_chosen_step_of_a_finished_run() {
    let Some(browser) = Browser::start() else {
        return;
    };
    let steps = robot_steps();
    let dir = tempfile::tempdir().unwrap();
    let geosem = Geosem::start(&[
        "watch",
        "--world",
        "paper-cup",
        "--port",
        "0",
        "--step-ms",
        "0",
        "--quiet",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let url = geosem.url("watch:");
    geosem.line("replay:", Duration::from_secs(120));
    browser.goto(&url);
    browser.wait_for(
        "return document.body.dataset.state === 'replay'",
        Duration::from_secs(20),
    );
    assert_eq!(
        browser.exec(
            "return document.getElementById('w-steps').textContent",
            vec![]
        ),
        json!(steps.len().to_string())
    );
    // Steps whose rules differ, so the slider must really move the panel.
    let k = steps
        .iter()
        .position(|s| s.1 != steps[0].1)
        .expect("two rules in the episode")
        + 1;
    for step in [k, 1, steps.len()] {
        browser.exec(
            "const s = document.getElementById('slider'); s.value = arguments[0]; s.dispatchEvent(new Event('input'));",
            vec![json!(step)],
        );
        let shown = browser.exec(
            "return [document.getElementById('w-step').textContent, document.getElementById('w-rule').textContent, document.getElementById('w-action').textContent]",
            vec![],
        );
        assert_eq!(
            shown,
            json!([step.to_string(), steps[step - 1].1, steps[step - 1].0]),
            "step {step}"
        );
    }
    // The last step sees the cup: its box, and the facts table lists it.
    let facts = browser.exec(
        "return document.getElementById('w-facts').innerText",
        vec![],
    );
    assert!(facts.as_str().unwrap().contains("Cup"), "{facts}");
    browser.exec(
        "const s = document.getElementById('slider'); s.value = arguments[0]; s.dispatchEvent(new Event('input'));",
        vec![json!(k)],
    );
    // The ego view drawn is that step's frame, at twice the robot's size.
    browser.wait_for(
        &format!("const c = document.getElementById('w-ego'); return c.dataset.step === '{k}' && c.width === 640"),
        Duration::from_secs(10),
    );
    save_screenshot(&browser, "watch.png");
    drop(geosem);
}
