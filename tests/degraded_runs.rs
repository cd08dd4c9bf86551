//! Issue 18, item 3, through the `geosem` binary and without a real server:
//! a run whose knowledge server is down (its port closed) runs degraded on
//! the rows an earlier run kept, says so once, keeps its learning in the
//! journal and exits 4; the next run with the server back sends the journal.
//! And `geosem knowledge push --learned` / `pull` move a learned file onto a
//! server and back without losing a count.

use geosem_knowledge::{Knowledge, Relation};
use std::path::Path;
use std::process::{Command, Output};

#[path = "../knowledge/tests/support/loopback_server.rs"]
mod loopback_server;

fn geosem(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_geosem"));
    c.current_dir(dir).env_remove("GEOSEM_LEARNED");
    c
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The step lines of a `geosem run` (action, rule, what it saw).
fn steps(o: &Output) -> Vec<String> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|n| n.parse::<u32>().is_ok())
        })
        .map(str::to_string)
        .collect()
}

fn paper_cup(dir: &Path, url: &str, journal: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        "--world",
        "paper-cup",
        "--out",
        "out",
        "--knowledge",
        url,
        "--journal",
        journal.to_str().unwrap(),
        "--robot-id",
        "r1",
    ];
    args.extend_from_slice(extra);
    geosem(dir).args(&args).output().unwrap()
}

/// Scenes counted in every learned graph of `store`.
fn scenes(store: &oxigraph::store::Store) -> f64 {
    let k = Knowledge::remote(
        geosem_knowledge::SparqlEndpoint::new(&loopback_server::serve(store.clone())).unwrap(),
    )
    .unwrap();
    k.explain("Cup", "Bottle").unwrap().scenes
}

#[test]
fn a_run_whose_server_is_down_runs_degraded_on_the_kept_rows_and_the_next_run_sends_its_learning() {
    let dir = tempfile::tempdir().unwrap();
    let store = Knowledge::embedded().unwrap().store();
    let mut server = loopback_server::Stoppable::start(store.clone());
    let url = server.url.clone();
    let journal = dir.path().join("j.jsonl");

    let first = paper_cup(dir.path(), &url, &journal, &[]);
    assert_eq!(first.status.code(), Some(0), "{}", text(&first));
    assert!(!text(&first).contains("degraded"), "{}", text(&first));
    let learned_first = scenes(&store);
    assert!(learned_first > 0.0);

    // The server is down: the run goes on, on what the first run read.
    server.stop();
    let down = paper_cup(dir.path(), &url, &journal, &[]);
    let err = String::from_utf8_lossy(&down.stderr);
    assert_eq!(down.status.code(), Some(4), "{}", text(&down));
    assert_eq!(
        err.matches("running degraded").count(),
        1,
        "{}",
        text(&down)
    );
    assert!(
        String::from_utf8_lossy(&down.stdout).contains("knowledge:     DEGRADED"),
        "{}",
        text(&down)
    );
    assert_eq!(
        steps(&down),
        steps(&first),
        "the same rows, the same actions"
    );
    let kept: usize = err
        .split("learning: ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count of kept updates in:\n{}", text(&down)));
    assert!(kept > 0 && journal.exists(), "{}", text(&down));

    // Back on the same port: the next run sends the journal first.
    server.restart();
    let back = paper_cup(dir.path(), &url, &journal, &["--no-learn"]);
    assert_eq!(back.status.code(), Some(0), "{}", text(&back));
    assert!(
        String::from_utf8_lossy(&back.stdout).contains(&format!("sent {kept} scene update(s)")),
        "{}",
        text(&back)
    );
    assert!(!journal.exists(), "{}", text(&back));
    assert_eq!(scenes(&store), learned_first + kept as f64);
}

#[test]
fn a_server_that_was_never_read_cannot_be_run_degraded() {
    let dir = tempfile::tempdir().unwrap();
    // A port nothing listens on.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("http://127.0.0.1:{port}/");
    let o = paper_cup(dir.path(), &url, &dir.path().join("j.jsonl"), &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no earlier answer to this query"),
        "{}",
        text(&o)
    );
    assert!(steps(&o).is_empty(), "{}", text(&o));
}

/// `geosem knowledge observe` into a learned file.
fn observe(dir: &Path, file: &str, objects: &[&str], zone: &str) {
    let mut args = vec!["knowledge", "observe"];
    args.extend_from_slice(objects);
    args.extend_from_slice(&["--zone", zone, "--learned", file]);
    let o = geosem(dir).args(&args).output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
}

fn learned(dir: &Path, file: &str) -> Knowledge {
    let mut k = Knowledge::embedded().unwrap();
    assert!(k.load_learned(&dir.join(file)).unwrap(), "{file} not found");
    k
}

#[test]
fn learned_files_pushed_to_a_server_and_pulled_back_keep_every_count() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    observe(d, "a.nt", &["Cup=0.9", "Bottle=0.7"], "Kitchen");
    observe(d, "a.nt", &["Cup", "Laptop"], "Office");
    observe(d, "b.nt", &["Cup=0.5", "Bottle"], "Kitchen");
    let store = Knowledge::embedded().unwrap().store();
    let url = loopback_server::serve(store.clone());
    for (file, robot) in [("a.nt", "a"), ("b.nt", "b"), ("a.nt", "a")] {
        let o = geosem(d)
            .args(["knowledge", "push", "--knowledge", &url])
            .args(["--learned", file, "--robot-id", robot])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", text(&o));
    }
    // Pushed twice, counted once: 2 + 1 scenes on the server.
    assert_eq!(scenes(&store), 3.0);

    let o = geosem(d)
        .args([
            "knowledge",
            "pull",
            "--knowledge",
            &url,
            "--learned",
            "fleet.nt",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let (a, b, fleet) = (
        learned(d, "a.nt"),
        learned(d, "b.nt"),
        learned(d, "fleet.nt"),
    );
    for (rel, s, o) in [
        (Relation::CoLocatedWith, "Cup", "Bottle"),
        (Relation::CoLocatedWith, "Cup", "Laptop"),
        (Relation::LocatedAt, "Cup", "Kitchen"),
        (Relation::LocatedAt, "Bottle", "Kitchen"),
        (Relation::LocatedAt, "Laptop", "Office"),
    ] {
        let sum = a.blended(rel, s, o).unwrap().count + b.blended(rel, s, o).unwrap().count;
        let pulled = fleet.blended(rel, s, o).unwrap();
        assert!(sum > 0.0);
        assert!(
            (pulled.count - sum).abs() < 1e-9,
            "{rel:?}({s}, {o}): {pulled:?} vs {sum}"
        );
    }
    assert_eq!(fleet.explain("Cup", "Bottle").unwrap().scenes, 3.0);

    // A file that exists is not replaced unless told.
    let again = geosem(d)
        .args([
            "knowledge",
            "pull",
            "--knowledge",
            &url,
            "--learned",
            "fleet.nt",
        ])
        .output()
        .unwrap();
    assert_eq!(again.status.code(), Some(1), "{}", text(&again));
    assert!(
        String::from_utf8_lossy(&again.stderr).contains("--force"),
        "{}",
        text(&again)
    );
}
