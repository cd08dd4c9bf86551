//! Issue 7's check, end to end through the `geosem` binary: after three
//! episodes in one world, `geosem knowledge explain` shows learned evidence
//! changing a probability, in a fresh process (the learned graph was saved
//! and reloaded); a truncated learned file gives a located error and a
//! non-zero exit, and the same run with `--ignore-learned` works.

use std::path::Path;
use std::process::{Command, Output};

fn geosem(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(args)
        .current_dir(dir)
        // The default learned path must not leak in from the environment.
        .env_remove("GEOSEM_LEARNED")
        .output()
        .expect("run geosem")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn run_episode(dir: &Path, learned: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        "--world",
        "paper-cup",
        "--max-steps",
        "60",
        "--quiet",
        "--out",
        "out",
        "--learned",
        learned.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    geosem(&args, dir)
}

/// `geosem knowledge explain Table Cup --learned LEARNED [extra]`.
fn explain_table_cup(dir: &Path, learned: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "knowledge",
        "explain",
        "Table",
        "Cup",
        "--learned",
        learned.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    geosem(&args, dir)
}

/// The `CoLocatedWith(Cup, Table)` line of `explain Table Cup`: (k, n, p).
/// (The cup stands on a table in paper-cup: every episode sees them together.)
fn blend_line(explain: &str) -> (f64, f64, f64) {
    let line = explain
        .lines()
        .find(|l| {
            l.trim_start()
                .starts_with("CoLocatedWith(Cup, Table): prior")
        })
        .unwrap_or_else(|| panic!("no blended CoLocatedWith(Cup, Table) line in\n{explain}"));
    let field = |key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
        rest.split(|c: char| c == ',' || c.is_whitespace())
            .find(|s| !s.is_empty())
            .unwrap()
            .parse()
            .unwrap()
    };
    (field("k = "), field("n = "), field("-> p = "))
}

#[test]
fn three_episodes_change_a_probability_and_it_survives_a_restart() {
    let dir = tempfile::tempdir().unwrap();
    let learned = dir.path().join("state").join("learned.nt");

    // The prior alone (nothing learned yet: the file does not exist).
    let prior = explain_table_cup(dir.path(), &learned, &[]);
    assert!(prior.status.success(), "{}", text(&prior));
    let (k0, n0, p0) = blend_line(&String::from_utf8_lossy(&prior.stdout));
    assert_eq!((k0, n0), (0.0, 0.0));

    let mut scenes = Vec::new();
    for episode in 1..=3 {
        let o = run_episode(dir.path(), &learned, &[]);
        assert!(o.status.success(), "episode {episode}: {}", text(&o));
        assert!(
            learned.exists(),
            "episode {episode} saved nothing: {}",
            text(&o)
        );
        let e = explain_table_cup(dir.path(), &learned, &[]);
        assert!(e.status.success(), "{}", text(&e));
        let out = String::from_utf8_lossy(&e.stdout).into_owned();
        let processed: f64 = out
            .split("learned evidence (")
            .nth(1)
            .and_then(|r| r.split_whitespace().next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no scene count in\n{out}"));
        scenes.push(processed);
    }
    // Every episode adds scenes to what the earlier ones learned.
    assert!(
        scenes.windows(2).all(|w| w[1] > w[0]) && scenes[0] > 0.0,
        "scenes processed after each episode: {scenes:?}"
    );

    // A fresh process reads the saved graph: the evidence is there and
    // moves the probability away from the prior.
    let after = explain_table_cup(dir.path(), &learned, &[]);
    assert!(after.status.success(), "{}", text(&after));
    let (k, n, p) = blend_line(&String::from_utf8_lossy(&after.stdout));
    assert!(k > 0.0 && n > 0.0, "no learned evidence: k = {k}, n = {n}");
    assert!(
        (p - p0).abs() > 1e-3,
        "learned evidence left p at the prior {p0}"
    );
    let expected = (10.0 * p0 + k) / (10.0 + n);
    assert!(
        (p - expected).abs() < 2e-3,
        "p = {p}, the blend formula gives {expected}"
    );

    // --ignore-learned: the prior, and the file is left as it is.
    let before = std::fs::read(&learned).unwrap();
    let ignored = explain_table_cup(dir.path(), &learned, &["--ignore-learned"]);
    assert_eq!(blend_line(&String::from_utf8_lossy(&ignored.stdout)).2, p0);
    let o = run_episode(dir.path(), &learned, &["--ignore-learned"]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run_episode(dir.path(), &learned, &["--no-learn"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read(&learned).unwrap(),
        before,
        "--ignore-learned / --no-learn wrote the learned file"
    );
}

#[test]
fn a_truncated_learned_file_is_a_located_error_and_the_prior_still_runs() {
    let dir = tempfile::tempdir().unwrap();
    let learned = dir.path().join("learned.nt");
    let o = run_episode(dir.path(), &learned, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let full = std::fs::read(&learned).unwrap();
    assert!(full.len() > 100, "too little learned to truncate");
    std::fs::write(&learned, &full[..full.len() * 2 / 3]).unwrap();
    let damaged = std::fs::read(&learned).unwrap();

    let o = run_episode(dir.path(), &learned, &[]);
    assert!(
        !o.status.success(),
        "a truncated learned file was accepted: {}",
        text(&o)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    let located = format!("{}:", learned.display());
    assert!(
        err.contains(&located) && err.contains("--ignore-learned"),
        "the error names neither the file and line nor the way out:\n{err}"
    );
    let line: String = err[err.find(&located).unwrap() + located.len()..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    assert!(!line.is_empty(), "no line number in:\n{err}");
    let e = explain_table_cup(dir.path(), &learned, &[]);
    assert!(
        !e.status.success(),
        "explain accepted the truncated file: {}",
        text(&e)
    );

    let o = run_episode(dir.path(), &learned, &["--ignore-learned"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("result:"),
        "{}",
        text(&o)
    );
    // Nothing stored is lost: the damaged file is still there to recover.
    assert_eq!(std::fs::read(&learned).unwrap(), damaged);
}
