//! Issue 18 through the `geosem` binary, on real SPARQL servers started on
//! 127.0.0.1 with a throwaway database (knowledge/tests/support/servers.rs):
//! `geosem knowledge push` loads the ontology, and `geosem run --world
//! paper-cup --knowledge URL` then takes the embedded store's actions; a
//! server that holds no ontology is refused, naming the push.

use std::path::Path;
use std::process::{Command, Output};

#[path = "../knowledge/tests/support/servers.rs"]
mod servers;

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
            let t = l.trim_start();
            t.split_whitespace()
                .next()
                .is_some_and(|n| n.parse::<u32>().is_ok())
        })
        .map(str::to_string)
        .collect()
}

fn run_paper_cup(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", "--world", "paper-cup", "--out", "out"];
    args.extend_from_slice(extra);
    geosem(dir).args(&args).output().unwrap()
}

/// The tests here start their own Virtuoso and oxigraph servers; two
/// Virtuoso starts at once on a loaded 2-core machine can take longer than
/// the start limit, so they take turns.
static SERVERS: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    SERVERS.lock().unwrap_or_else(|e| e.into_inner())
}

#[test]
fn paper_cup_on_each_real_server_takes_the_embedded_actions_after_knowledge_push() {
    let _turn = one_at_a_time();
    let dir = tempfile::tempdir().unwrap();
    let embedded = run_paper_cup(dir.path(), &[]);
    assert!(embedded.status.success(), "{}", text(&embedded));
    let expected = steps(&embedded);
    assert!(expected.len() > 3, "{}", text(&embedded));
    for server in servers::all() {
        // Started empty: refused before the episode, naming the fix.
        let empty = run_paper_cup(dir.path(), &["--knowledge", &server.url]);
        let err = String::from_utf8_lossy(&empty.stderr);
        assert_eq!(
            empty.status.code(),
            Some(1),
            "{}: {}",
            server.name,
            text(&empty)
        );
        assert!(
            err.contains("geosem knowledge push"),
            "{}: {}",
            server.name,
            text(&empty)
        );
        assert!(
            steps(&empty).is_empty(),
            "{}: {}",
            server.name,
            text(&empty)
        );
        let push = geosem(dir.path())
            .args(["knowledge", "push", "--knowledge", &server.url])
            .output()
            .unwrap();
        assert!(push.status.success(), "{}: {}", server.name, text(&push));
        let journal = dir
            .path()
            .join(format!("{}.jsonl", server.name.replace(' ', "-")));
        let remote = run_paper_cup(
            dir.path(),
            &[
                "--knowledge",
                &server.url,
                "--journal",
                journal.to_str().unwrap(),
            ],
        );
        assert!(
            remote.status.success(),
            "{}: {}",
            server.name,
            text(&remote)
        );
        assert_eq!(steps(&remote), expected, "{}", server.name);
        // The episode's learning went to the server.
        let scenes = geosem(dir.path())
            .args([
                "knowledge",
                "query",
                "--knowledge",
                &server.url,
                "SELECT ?n WHERE { GRAPH ?g { <https://geosem.dev/learned/scenes> <https://geosem.dev/ontology#count> ?n } }",
            ])
            .output()
            .unwrap();
        let table = String::from_utf8_lossy(&scenes.stdout);
        assert!(
            table.contains("(1 rows)") && !journal.exists(),
            "{}: {}",
            server.name,
            text(&scenes)
        );
    }
}

/// The scene count a learned file holds.
fn scenes_in_file(file: &Path) -> f64 {
    let mut k = geosem_knowledge::Knowledge::embedded().unwrap();
    assert!(
        k.load_learned(file).unwrap(),
        "{} not written",
        file.display()
    );
    k.explain("Cup", "Bottle").unwrap().scenes
}

/// The scenes robot `robot` has on the server (its own graph).
fn server_scenes(url: &str, robot: &str) -> f64 {
    let e = geosem_knowledge::SparqlEndpoint::new(url).unwrap();
    let t = e
        .select(&format!(
            "SELECT (STR(?n) AS ?t) WHERE {{ GRAPH <https://geosem.dev/graph/learned/{robot}> {{ <https://geosem.dev/learned/scenes> <https://geosem.dev/ontology#count> ?n }} }}"
        ))
        .unwrap();
    t.get(0, "t")
        .and_then(|v| v.as_str())
        .map_or(0.0, |s| s.parse().unwrap())
}

/// Issue 18's check: killing the server mid-episode, the run finishes, says
/// it ran degraded and exits 4; the next run (the server restarted on the
/// same database) sends the journal, and the server then has every update:
/// as many scenes as the same episode learns in the embedded store.
#[test]
fn a_server_killed_mid_episode_degrades_the_run_and_the_next_run_sends_every_update() {
    let _turn = one_at_a_time();
    use std::io::{BufRead, BufReader, Read};
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("embedded.nt");
    let embedded = run_paper_cup(dir.path(), &["--learned", file.to_str().unwrap()]);
    assert!(embedded.status.success(), "{}", text(&embedded));
    let expected = steps(&embedded);
    let expected_scenes = scenes_in_file(&file);
    assert!(expected_scenes > 1.0, "{}", text(&embedded));
    for mut server in servers::all() {
        let push = geosem(dir.path())
            .args(["knowledge", "push", "--knowledge", &server.url])
            .output()
            .unwrap();
        assert!(push.status.success(), "{}: {}", server.name, text(&push));
        let robot = format!("killed-{}", server.name.replace(' ', "-"));
        let journal = dir.path().join(format!("{robot}.jsonl"));
        let args = [
            "run",
            "--world",
            "paper-cup",
            "--out",
            "out",
            "--knowledge",
            &server.url,
            "--journal",
            journal.to_str().unwrap(),
            "--robot-id",
            &robot,
            "--knowledge-timeout",
            "3",
        ];
        let mut child = geosem(dir.path())
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let pid = child.id().to_string();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut out = String::new();
        // Halfway through the episode the run is stopped (SIGSTOP, its own
        // child), the server killed, and the run let go on.
        let halfway = expected.len() / 2;
        let mut seen = 0;
        while seen < halfway {
            let mut line = String::new();
            if stdout.read_line(&mut line).unwrap() == 0 {
                break;
            }
            if line
                .split_whitespace()
                .next()
                .is_some_and(|n| n.parse::<u32>().is_ok())
            {
                seen += 1;
            }
            out.push_str(&line);
        }
        assert_eq!(
            seen, halfway,
            "{}: the run ended early:\n{out}",
            server.name
        );
        let signal = |s: &str| {
            let k = Command::new("kill").args([s, &pid]).status().unwrap();
            assert!(k.success(), "kill {s} {pid}");
        };
        signal("-STOP");
        server.kill();
        signal("-CONT");
        stdout.read_to_string(&mut out).unwrap();
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        let status = child.wait().unwrap();
        let all = format!(
            "{}: status {status:?}\n{out}\n--- stderr\n{err}",
            server.name
        );
        assert_eq!(status.code(), Some(4), "{all}");
        assert_eq!(err.matches("running degraded").count(), 1, "{all}");
        assert!(out.contains("knowledge:     DEGRADED"), "{all}");
        let ran: Vec<&str> = out
            .lines()
            .filter(|l| {
                l.split_whitespace()
                    .next()
                    .is_some_and(|n| n.parse::<u32>().is_ok())
            })
            .collect();
        assert_eq!(ran, expected, "{all}");
        assert!(journal.exists(), "{all}");

        // The server is back on its database: the next run sends the journal.
        server.restart();
        let next = run_paper_cup(
            dir.path(),
            &[
                "--knowledge",
                &server.url,
                "--journal",
                journal.to_str().unwrap(),
                "--robot-id",
                &robot,
                "--no-learn",
            ],
        );
        assert_eq!(
            next.status.code(),
            Some(0),
            "{}: {}",
            server.name,
            text(&next)
        );
        assert!(
            String::from_utf8_lossy(&next.stdout).contains("journal:       sent"),
            "{}: {}",
            server.name,
            text(&next)
        );
        assert!(!journal.exists(), "{}", server.name);
        assert_eq!(
            server_scenes(&server.url, &robot),
            expected_scenes,
            "{}: the server lost updates",
            server.name
        );
    }
}
