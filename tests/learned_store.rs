//! Issue 12, item 2, through the `geosem` binary: two runs saving one
//! learned file at once keep both episodes' scenes; a knowledge endpoint that
//! fails or hangs mid-episode leaves the updates in the journal, the run says
//! so and fails, and the next run sends them.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::sync::atomic::Ordering;

#[path = "../knowledge/tests/support/flaky_proxy.rs"]
mod flaky_proxy;
#[path = "../knowledge/tests/support/loopback_server.rs"]
mod loopback_server;
use flaky_proxy::{mode, proxy};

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

fn episode_args<'a>(world: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "run",
        "--world",
        world,
        "--max-steps",
        "40",
        "--quiet",
        "--out",
        "out",
    ];
    a.extend_from_slice(extra);
    a
}

/// The scene count saved in a learned file.
fn scenes_in(file: &Path) -> f64 {
    let text = std::fs::read_to_string(file).unwrap();
    let line = text
        .lines()
        .find(|l| {
            l.starts_with(
                "<https://geosem.dev/learned/scenes> <https://geosem.dev/ontology#count> ",
            )
        })
        .unwrap_or_else(|| panic!("no scene count in {}:\n{text}", file.display()));
    let literal = line.split('"').nth(1).unwrap();
    literal.parse().unwrap()
}

#[test]
fn two_runs_at_once_on_one_learned_file_keep_both_episodes_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let worlds = ["paper-cup", "house-1"];
    // Each episode alone, on a file of its own.
    let mut alone = Vec::new();
    for w in worlds {
        let file = dir.path().join(format!("{w}.nt"));
        let o = geosem(dir.path())
            .args(episode_args(w, &["--learned", file.to_str().unwrap()]))
            .output()
            .unwrap();
        assert!(file.exists(), "{w}: {}", text(&o));
        alone.push(scenes_in(&file));
    }
    assert!(alone.iter().all(|&n| n > 0.0), "{alone:?}");
    // Both at once, on one file.
    let shared = dir.path().join("shared.nt");
    let children: Vec<_> = worlds
        .iter()
        .map(|w| {
            geosem(dir.path())
                .args(episode_args(w, &["--learned", shared.to_str().unwrap()]))
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("error:"), "{}", text(&o));
        assert!(
            String::from_utf8_lossy(&o.stdout).contains("learned:       saved"),
            "{}",
            text(&o)
        );
    }
    assert_eq!(
        scenes_in(&shared),
        alone[0] + alone[1],
        "the shared file lost an episode's scenes"
    );
}

#[test]
fn an_endpoint_failing_mid_episode_journals_the_updates_and_the_next_run_sends_them() {
    let dir = tempfile::tempdir().unwrap();
    let server = geosem_knowledge_store();
    let (url, switch) = proxy(&loopback_server::serve(server.clone()));
    let journal = dir.path().join("j.jsonl");
    let journal_arg = journal.to_str().unwrap();
    // Queries answer; every learning update gets 502.
    switch.mode.store(mode::UPDATES_502, Ordering::SeqCst);
    let o = geosem(dir.path())
        .args(episode_args(
            "paper-cup",
            &["--knowledge", &url, "--journal", journal_arg],
        ))
        .output()
        .unwrap();
    assert!(!o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    let kept: usize = err
        .split("learning: ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count of kept updates in:\n{}", text(&o)));
    assert!(kept > 0, "{}", text(&o));
    assert!(err.contains(journal_arg), "{}", text(&o));
    assert!(journal.exists());
    assert_eq!(
        switch.updates.load(Ordering::SeqCst),
        1,
        "retried after a 502"
    );

    // The endpoint is back: the next run sends the journal first.
    switch.mode.store(mode::FORWARD, Ordering::SeqCst);
    let o = geosem(dir.path())
        .args(episode_args(
            "paper-cup",
            &["--knowledge", &url, "--journal", journal_arg, "--no-learn"],
        ))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(&format!(
            "sent {kept} scene update(s) kept in {journal_arg}"
        )),
        "{}",
        text(&o)
    );
    assert!(
        !String::from_utf8_lossy(&o.stderr).contains("error:"),
        "{}",
        text(&o)
    );
    assert!(!journal.exists(), "the sent journal is still there");
    assert_eq!(server_scenes(&server), kept as f64);
}

#[test]
fn a_hanging_endpoint_ends_the_runs_learning_within_its_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let server = geosem_knowledge_store();
    let (url, switch) = proxy(&loopback_server::serve(server));
    switch.mode.store(mode::UPDATES_HANG, Ordering::SeqCst);
    let journal = dir.path().join("j.jsonl");
    let started = std::time::Instant::now();
    let o = geosem(dir.path())
        .args(episode_args(
            "paper-cup",
            &[
                "--knowledge",
                &url,
                "--journal",
                journal.to_str().unwrap(),
                "--knowledge-timeout",
                "3",
            ],
        ))
        .output()
        .unwrap();
    let took = started.elapsed();
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no answer within 3.0 s"),
        "{}",
        text(&o)
    );
    assert!(journal.exists(), "{}", text(&o));
    // The same episode takes seconds; a 60 s wait per request would show.
    assert!(took < std::time::Duration::from_secs(50), "{took:?}");
}

/// A store holding the embedded ontology, for the endpoint.
fn geosem_knowledge_store() -> oxigraph::store::Store {
    let store = oxigraph::store::Store::new().unwrap();
    for f in ["core", "office", "household", "procthor"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("ontology/{f}.ttl"));
        let ttl = std::fs::read(&path).unwrap();
        store
            .load_from_slice(oxigraph::io::RdfFormat::Turtle, &ttl)
            .unwrap();
    }
    store
}

fn server_scenes(store: &oxigraph::store::Store) -> f64 {
    // Every robot learns into a graph of its own (--robot-id): the sum over them.
    let q = "SELECT (SUM(?k) AS ?n) WHERE { GRAPH ?g { <https://geosem.dev/learned/scenes> <https://geosem.dev/ontology#count> ?k } FILTER(STRSTARTS(STR(?g), \"https://geosem.dev/graph/learned\")) }";
    match oxigraph::sparql::SparqlEvaluator::new()
        .parse_query(q)
        .unwrap()
        .on_store(store)
        .execute()
        .unwrap()
    {
        oxigraph::sparql::QueryResults::Solutions(mut s) => match s.next() {
            Some(Ok(row)) => match row.get("n") {
                Some(oxigraph::model::Term::Literal(l)) => l.value().parse().unwrap(),
                other => panic!("{other:?}"),
            },
            _ => 0.0,
        },
        _ => panic!("not a SELECT"),
    }
}

/// The repro of issue 12: a NaN count was accepted on one line (and
/// `explain` printed `p = NaN`) and failed on another with an error naming
/// no file. Now both are refused when read, naming the file and line.
#[test]
fn a_nan_count_in_the_learned_file_is_refused_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let learned = dir.path().join("learned.nt");
    let o = geosem(dir.path())
        .args(episode_args(
            "paper-cup",
            &["--learned", learned.to_str().unwrap()],
        ))
        .output()
        .unwrap();
    assert!(learned.exists(), "{}", text(&o));
    let saved = std::fs::read_to_string(&learned).unwrap();
    for node in ["CoLocatedWith/", "LocatedAt/"] {
        let mut line_no = 0;
        let damaged: String = saved
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let count = format!("<https://geosem.dev/learned/{node}");
                if line_no == 0 && l.starts_with(&count) && l.contains("#count> ") {
                    line_no = i + 1;
                    let head = &l[..l.find("#count> ").unwrap() + 8];
                    format!("{head}\"NaN\"^^<http://www.w3.org/2001/XMLSchema#double> .\n")
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        assert!(line_no > 0, "no {node} count in\n{saved}");
        std::fs::write(&learned, damaged).unwrap();
        let located = format!("{}:{line_no}:", learned.display());
        for args in [
            episode_args("paper-cup", &["--learned", learned.to_str().unwrap()]),
            vec![
                "knowledge",
                "explain",
                "Table",
                "Cup",
                "--learned",
                learned.to_str().unwrap(),
            ],
        ] {
            let o = geosem(dir.path()).args(&args).output().unwrap();
            assert!(!o.status.success(), "{args:?}: {}", text(&o));
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(
                err.contains(&located) && err.contains("NaN"),
                "{args:?}: {}",
                text(&o)
            );
        }
        std::fs::write(&learned, &saved).unwrap();
    }
}
