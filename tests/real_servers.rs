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

#[test]
fn paper_cup_on_each_real_server_takes_the_embedded_actions_after_knowledge_push() {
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
