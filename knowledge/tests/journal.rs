//! A knowledge endpoint that fails mid-run loses nothing (issue 12, item 2):
//! the updates it does not take go to the journal, the next run sends them;
//! a hanging endpoint times out per request.

use geosem_knowledge::{Journal, Knowledge, KnowledgeError, Relation, SparqlEndpoint};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

mod support {
    pub(crate) mod flaky_proxy;
    pub(crate) mod loopback_server;
}
use support::flaky_proxy::{mode, proxy};
use support::loopback_server::serve;

fn scene(objects: &[(&str, f32)]) -> Vec<(String, f32)> {
    objects.iter().map(|(c, p)| (c.to_string(), *p)).collect()
}

const SCENES: [(&[(&str, f32)], &str); 3] = [
    (&[("Cup", 0.9), ("Bottle", 0.7)], "Kitchen"),
    (&[("Cup", 0.6), ("Laptop", 0.9)], "Office"),
    (&[("Bottle", 1.0), ("Cup", 0.5)], "Kitchen"),
];

#[test]
fn updates_an_endpoint_refuses_mid_run_are_journaled_and_sent_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let journal_path = dir.path().join("journal.jsonl");
    let server = Knowledge::embedded().unwrap();
    let (url, switch) = proxy(&serve(server.store()));
    let endpoint = SparqlEndpoint::new(&url).unwrap();
    let remote = Knowledge::remote(endpoint.clone())
        .unwrap()
        .with_journal(Journal::new(&journal_path));
    let mut run = remote.clone();
    let mut local = Knowledge::embedded().unwrap();

    run.update_relations(&scene(SCENES[0].0), Some(SCENES[0].1))
        .unwrap();
    // The endpoint starts answering 502.
    switch.mode.store(mode::UPDATES_502, Ordering::SeqCst);
    for (i, (objects, zone)) in SCENES[1..].iter().enumerate() {
        match run.update_relations(&scene(objects), Some(zone)) {
            Err(KnowledgeError::Journaled {
                scenes, journal, ..
            }) => {
                assert_eq!(scenes, 1);
                assert_eq!(journal, journal_path);
            }
            other => panic!("scene {}: {other:?}", i + 1),
        }
    }
    // After the first failure the run stops trying: one 502, not two.
    assert_eq!(switch.updates.load(Ordering::SeqCst), 2);
    let j = remote
        .journaled()
        .expect("the clone sees what was journaled");
    assert_eq!((j.path.as_path(), j.scenes), (journal_path.as_path(), 2));
    let journal = Journal::new(&journal_path);
    assert_eq!(journal.pending(&url).unwrap(), 2);

    // The next run: the endpoint is back, the journal is sent first.
    switch.mode.store(mode::FORWARD, Ordering::SeqCst);
    assert_eq!(journal.replay(&endpoint).unwrap(), 2);
    assert!(!journal_path.exists(), "a sent journal is removed");
    assert_eq!(journal.replay(&endpoint).unwrap(), 0);

    for (objects, zone) in SCENES {
        local.update_relations(&scene(objects), Some(zone)).unwrap();
    }
    // Read as the next run does: `remote` ran degraded after the 502.
    assert!(remote.degraded().is_some());
    let remote = Knowledge::remote(endpoint.clone()).unwrap();
    for (rel, s, o) in [
        (Relation::CoLocatedWith, "Cup", "Bottle"),
        (Relation::CoLocatedWith, "Cup", "Laptop"),
        (Relation::LocatedAt, "Cup", "Kitchen"),
        (Relation::LocatedAt, "Bottle", "Kitchen"),
    ] {
        let r = remote.blended(rel, s, o).unwrap();
        let l = local.blended(rel, s, o).unwrap();
        assert!((r.count - l.count).abs() < 1e-9, "{r:?} vs {l:?}");
    }
    assert_eq!(remote.explain("Bottle", "Cup").unwrap().scenes, 3.0);
}

#[test]
fn a_journal_that_cannot_be_sent_is_kept_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("journal.jsonl");
    let (url, switch) = proxy(&serve(Knowledge::embedded().unwrap().store()));
    switch.mode.store(mode::UPDATES_502, Ordering::SeqCst);
    let journal = Journal::new(&path);
    let scenes = vec![(scene(SCENES[0].0), Some("Kitchen".to_string()))];
    journal.append(&url, &scenes).unwrap();
    journal.append("http://127.0.0.1:9/", &scenes).unwrap();
    let before = std::fs::read_to_string(&path).unwrap();
    let e = journal
        .replay(&SparqlEndpoint::new(&url).unwrap())
        .unwrap_err();
    assert!(e.to_string().contains("502"), "{e}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), before);
    // Sent: only the other endpoint's entry is left.
    switch.mode.store(mode::FORWARD, Ordering::SeqCst);
    assert_eq!(
        journal.replay(&SparqlEndpoint::new(&url).unwrap()).unwrap(),
        1
    );
    assert_eq!(journal.pending(&url).unwrap(), 0);
    assert_eq!(journal.pending("http://127.0.0.1:9/").unwrap(), 1);
}

#[test]
fn a_damaged_journal_entry_is_an_error_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("journal.jsonl");
    let journal = Journal::new(&path);
    journal
        .append("http://127.0.0.1:9/", &[(scene(&[("Cup", 1.0)]), None)])
        .unwrap();
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str(
        "{\"endpoint\": \"http://127.0.0.1:9/\", \"scenes\": [[[[\"coffee cup\", 1.0]], null]]}\n",
    );
    text.push_str("{\"endpoint\": \"http://127.0.0.1:9/\", \"sce");
    std::fs::write(&path, &text).unwrap();
    let e = journal
        .pending("http://127.0.0.1:9/")
        .unwrap_err()
        .to_string();
    assert!(e.contains("journal.jsonl:2:"), "{e}");
    assert!(e.contains("coffee cup"), "{e}");
}

#[test]
fn a_hanging_endpoint_times_out_per_request() {
    let (url, switch) = proxy(&serve(Knowledge::embedded().unwrap().store()));
    switch.mode.store(mode::UPDATES_HANG, Ordering::SeqCst);
    assert!(SparqlEndpoint::new(&url).unwrap().timeout() <= Duration::from_secs(10));
    let endpoint = SparqlEndpoint::new(&url)
        .unwrap()
        .with_timeout(Duration::from_millis(300));
    let started = Instant::now();
    let e = endpoint
        .update("INSERT DATA { <urn:a> <urn:b> <urn:c> }")
        .unwrap_err();
    let took = started.elapsed();
    assert!(took < Duration::from_secs(5), "{took:?}");
    assert!(e.to_string().contains("no answer within 0.3 s"), "{e}");
    // Queries still answer: the timeout is per request, not per endpoint.
    endpoint
        .select("SELECT * WHERE { ?s ?p ?o } LIMIT 1")
        .unwrap();
}
