//! Degraded mode (issue 18, item 3): a knowledge server that stops answering
//! does not hold a robot up. A query waits at most one request timeout, once;
//! after that the knowledge answers from the rows it last read, the learning
//! goes to the journal, and the next run sends the journal. No real server:
//! a stalled loopback listener, and the loopback server behind a proxy that
//! can be told to stop answering.

use geosem_knowledge::{Journal, Knowledge, KnowledgeError, QueryFile, Relation, SparqlEndpoint};
use std::net::TcpListener;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

mod support {
    pub(crate) mod flaky_proxy;
    pub(crate) mod loopback_server;
}
use support::flaky_proxy::{mode, proxy};
use support::loopback_server::serve;

/// A server that accepts every connection and never answers: its URL.
fn stalled_listener() -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    std::thread::spawn(move || {
        let mut held = Vec::new();
        for conn in listener.incoming() {
            // Kept open, never read or written.
            held.extend(conn.ok());
        }
    });
    url
}

fn scene(objects: &[(&str, f32)]) -> Vec<(String, f32)> {
    objects.iter().map(|(c, p)| (c.to_string(), *p)).collect()
}

fn target_zone_query() -> QueryFile {
    QueryFile::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../rules/queries/target_zone.rq"))
        .unwrap()
}

/// What a request may take beyond its timeout on a loaded machine.
const SLACK: Duration = Duration::from_secs(3);

#[test]
fn a_decision_never_waits_on_a_stalled_server_longer_than_the_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let timeout = Duration::from_millis(800);
    let endpoint = SparqlEndpoint::new(&stalled_listener())
        .unwrap()
        .with_timeout(timeout);
    let mut k = Knowledge::remote(endpoint)
        .unwrap()
        .with_journal(Journal::new(dir.path().join("j.jsonl")));

    // The first request waits for its timeout, no longer.
    let started = Instant::now();
    let e = k
        .blended(Relation::LocatedAt, "Cup", "Kitchen")
        .unwrap_err();
    let first = started.elapsed();
    assert!(
        first >= timeout,
        "answered before the timeout? {first:?}: {e}"
    );
    assert!(first < timeout + SLACK, "waited {first:?}");
    assert!(e.is_unreachable(), "{e:?}");
    assert!(
        e.to_string().contains("no earlier answer to this query"),
        "{e}"
    );
    let d = k.degraded().expect("degraded after the timeout");
    assert!(d.cause.contains("no answer within 0.8 s"), "{}", d.cause);

    // From now on nothing waits on the server: queries and learning.
    let started = Instant::now();
    for _ in 0..5 {
        let e = k
            .blended(Relation::LocatedAt, "Cup", "Kitchen")
            .unwrap_err();
        assert!(e.is_unreachable(), "{e:?}");
        match k.update_relations(&scene(&[("Cup", 0.9)]), Some("Kitchen")) {
            Err(KnowledgeError::Journaled { scenes: 1, .. }) => {}
            other => panic!("{other:?}"),
        }
    }
    assert!(
        started.elapsed() < timeout,
        "a degraded decision waited on the server: {:?}",
        started.elapsed()
    );
    assert_eq!(k.degraded().unwrap().journaled, 5);
}

const SWITCH_TIMEOUT: Duration = Duration::from_millis(800);

/// An embedded store served on loopback behind a proxy that can be made to
/// hang (`switch`), the endpoint through it (`SWITCH_TIMEOUT`) and a
/// directory for the journal.
fn server_behind_a_switch() -> (
    tempfile::TempDir,
    Knowledge,
    std::sync::Arc<support::flaky_proxy::Proxy>,
    SparqlEndpoint,
) {
    let dir = tempfile::tempdir().unwrap();
    let server = Knowledge::embedded().unwrap();
    let (url, switch) = proxy(&serve(server.store()));
    let endpoint = SparqlEndpoint::new(&url)
        .unwrap()
        .with_timeout(SWITCH_TIMEOUT);
    (dir, server, switch, endpoint)
}

#[test]
fn a_server_that_stops_answering_mid_run_is_read_from_the_kept_rows_and_the_next_run_replays() {
    let (dir, _server, switch, endpoint) = server_behind_a_switch();
    let journal_path = dir.path().join("j.jsonl");
    let timeout = SWITCH_TIMEOUT;
    let query = target_zone_query();
    // Not asked again within the run: the next run replays.
    let mut run = Knowledge::remote(endpoint.clone())
        .unwrap()
        .with_journal(Journal::new(&journal_path).retrying_every(None));

    // While the server answers, what it says is kept.
    let rows = query.run(&run, &[("target", "Cup")]).unwrap();
    assert!(!rows.is_empty());
    let blend = run.blended(Relation::LocatedAt, "Cup", "Kitchen").unwrap();
    run.update_relations(&scene(&[("Cup", 0.9), ("Bottle", 0.7)]), Some("Kitchen"))
        .unwrap();
    assert!(run.degraded().is_none());
    run.flush_kept_rows().unwrap();
    assert!(Journal::new(&journal_path).rows_path().exists());

    // The server stalls: the same questions get the same answers, in time.
    switch.mode.store(mode::ALL_HANG, Ordering::SeqCst);
    let started = Instant::now();
    assert_eq!(query.run(&run, &[("target", "Cup")]).unwrap(), rows);
    assert!(
        started.elapsed() < timeout + SLACK,
        "{:?}",
        started.elapsed()
    );
    let started = Instant::now();
    assert_eq!(
        run.blended(Relation::LocatedAt, "Cup", "Kitchen").unwrap(),
        blend,
        "the last rows, not the evidence learned since"
    );
    for _ in 0..2 {
        match run.update_relations(&scene(&[("Cup", 0.6)]), Some("Kitchen")) {
            Err(KnowledgeError::Journaled { .. }) => {}
            other => panic!("{other:?}"),
        }
    }
    assert!(started.elapsed() < timeout, "{:?}", started.elapsed());
    let d = run.degraded().unwrap();
    assert_eq!((d.cached_reads, d.journaled, d.lost), (2, 2, 0), "{d:?}");
    assert_eq!(d.journal, journal_path);

    // The next run, with the server back: the journal is sent, nothing lost.
    switch.mode.store(mode::FORWARD, Ordering::SeqCst);
    let journal = Journal::new(&journal_path);
    assert_eq!(journal.replay(&endpoint).unwrap(), 2);
    let next = Knowledge::remote(endpoint).unwrap();
    let cup_kitchen = next.blended(Relation::LocatedAt, "Cup", "Kitchen").unwrap();
    assert!(
        (cup_kitchen.count - (0.9 + 0.6 + 0.6)).abs() < 1e-6,
        "{cup_kitchen:?}"
    );
    assert_eq!(next.explain("Bottle", "Cup").unwrap().scenes, 3.0);
}

#[test]
fn a_kept_rows_file_that_is_damaged_is_an_error_naming_it_when_needed() {
    let dir = tempfile::tempdir().unwrap();
    let journal = Journal::new(dir.path().join("j.jsonl"));
    std::fs::write(journal.rows_path(), "{\"http://x\": [").unwrap();
    let endpoint = SparqlEndpoint::new(&stalled_listener())
        .unwrap()
        .with_timeout(Duration::from_millis(300));
    let k = Knowledge::remote(endpoint)
        .unwrap()
        .with_journal(journal.clone());
    let e = target_zone_query()
        .run(&k, &[("target", "Cup")])
        .unwrap_err()
        .to_string();
    assert!(e.contains("j.rows.json"), "{e}");
}

/// Poll `done` for up to `limit`.
fn eventually(limit: Duration, mut done: impl FnMut() -> bool) -> bool {
    let started = Instant::now();
    while started.elapsed() < limit {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    done()
}

#[test]
fn a_server_that_answers_again_within_the_run_gets_the_journal_and_the_run_goes_back_to_it() {
    let (dir, _server, switch, endpoint) = server_behind_a_switch();
    let journal_path = dir.path().join("j.jsonl");
    let url = endpoint.url().to_string();
    let mut run = Knowledge::remote(endpoint.clone())
        .unwrap()
        .with_journal(Journal::new(&journal_path).retrying_every(Some(Duration::from_millis(200))));
    let before = run.blended(Relation::LocatedAt, "Cup", "Kitchen").unwrap();

    // The server stalls: the run goes on degraded and journals.
    switch.mode.store(mode::ALL_HANG, Ordering::SeqCst);
    assert_eq!(
        run.blended(Relation::LocatedAt, "Cup", "Kitchen").unwrap(),
        before
    );
    for _ in 0..3 {
        match run.update_relations(&scene(&[("Cup", 0.5)]), Some("Kitchen")) {
            Err(KnowledgeError::Journaled { .. }) => {}
            other => panic!("{other:?}"),
        }
    }
    let d = run.degraded().unwrap();
    assert!(!d.recovered, "{d:?}");
    assert_eq!(Journal::new(&journal_path).pending(&url).unwrap(), 3);

    // It answers again: within the run the journal is sent, and the run
    // reads from and learns into the server again.
    switch.mode.store(mode::FORWARD, Ordering::SeqCst);
    assert!(
        eventually(Duration::from_secs(20), || run
            .degraded()
            .is_some_and(|d| d.recovered)),
        "never recovered: {:?}",
        run.degraded()
    );
    let d = run.degraded().unwrap();
    assert_eq!((d.journaled, d.replayed, d.lost), (3, 3, 0), "{d:?}");
    assert!(run.journaled().is_none(), "{:?}", run.journaled());
    assert!(!journal_path.exists(), "the journal is empty once sent");
    run.update_relations(&scene(&[("Cup", 0.25)]), Some("Kitchen"))
        .expect("sent to the server again, not journaled");
    let after = run.blended(Relation::LocatedAt, "Cup", "Kitchen").unwrap();
    assert!(
        (after.count - before.count - (3.0 * 0.5 + 0.25)).abs() < 1e-6,
        "the server's count, read live: {before:?} -> {after:?}"
    );
    let other = Knowledge::remote(endpoint).unwrap();
    assert_eq!(
        other
            .blended(Relation::LocatedAt, "Cup", "Kitchen")
            .unwrap(),
        after
    );
}

#[test]
fn a_kept_rows_file_that_cannot_be_written_does_not_fail_a_decision() {
    let dir = tempfile::tempdir().unwrap();
    let journal = Journal::new(dir.path().join("j.jsonl"));
    // A directory where the file should be: every write of it fails.
    std::fs::create_dir(journal.rows_path()).unwrap();
    let server = Knowledge::embedded().unwrap();
    let url = serve(server.store());
    let k = Knowledge::remote(SparqlEndpoint::new(&url).unwrap())
        .unwrap()
        .with_journal(journal.clone());
    let rows = target_zone_query().run(&k, &[("target", "Cup")]).unwrap();
    assert!(!rows.is_empty());
    let e = k.flush_kept_rows().unwrap_err();
    let said = e.to_string();
    assert!(said.contains("j.rows.json"), "{said}");
    // The write's own error is kept, not only its text.
    let cause = std::error::Error::source(&e).map(|c| c.to_string());
    assert_eq!(
        cause.map(|c| format!("knowledge store: {c}")),
        Some(said.clone()),
        "{said}"
    );
}
