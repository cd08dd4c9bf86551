//! `--knowledge` is loopback only (issue 12, item 1): the binary refuses a
//! URL on another host before any connection or name lookup, unless
//! `--allow-remote-knowledge` is given.
//!
//! Each test runs in a network namespace of its own whose `lo` also carries
//! 10.0.0.1 and 192.168.1.1, so a listener can sit exactly where the refused
//! URLs point and see a connect if one were made, while nothing leaves the
//! namespace. The opt-out test shows that the listener does see one.

use geosem_ros::netns::{isolate_with, Isolation};
use std::net::TcpListener;
use std::process::{Command, Output};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

const SETUP: &str = "ip addr add 10.0.0.1/32 dev lo && ip addr add 192.168.1.1/32 dev lo";

/// Counts the TCP connections made to an address, closing each at once.
struct Witness {
    count: Arc<AtomicUsize>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Witness {
    fn listen(addr: &str) -> Witness {
        let listener = TcpListener::bind(addr).unwrap_or_else(|e| panic!("bind {addr}: {e}"));
        listener.set_nonblocking(true).unwrap();
        let count = Arc::new(AtomicUsize::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let (c, s) = (count.clone(), stop.clone());
        let thread = std::thread::spawn(move || loop {
            // Drain what is queued before looking at `stop`, so a connect
            // made before the process exited is always counted.
            match listener.accept() {
                Ok(_) => {
                    c.fetch_add(1, Ordering::SeqCst);
                }
                Err(_) if s.load(Ordering::SeqCst) => return,
                Err(_) => std::thread::sleep(Duration::from_millis(5)),
            }
        });
        Witness {
            count,
            stop,
            thread: Some(thread),
        }
    }

    /// The connections seen, once every queued one has been accepted.
    fn connections(mut self) -> usize {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            t.join().unwrap();
        }
        self.count.load(Ordering::SeqCst)
    }
}

fn geosem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(args)
        .output()
        .unwrap()
}

fn assert_refused(out: &Output, url: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "exit 0: {stderr}");
    assert!(
        stderr.contains(url)
            && stderr.contains("not a loopback address")
            && stderr.contains("--allow-remote-knowledge"),
        "the error should name the URL and the opt-out: {stderr}"
    );
}

#[test]
fn geosem_run_refuses_a_non_loopback_knowledge_url_before_any_connect() {
    let name = "geosem_run_refuses_a_non_loopback_knowledge_url_before_any_connect";
    if isolate_with(name, SETUP) == Isolation::RanInChild {
        return;
    }
    let witness = Witness::listen("10.0.0.1:1");
    let out = tempfile::tempdir().unwrap();
    let url = "http://10.0.0.1:1/";
    let run = geosem(&[
        "run",
        "--knowledge",
        url,
        "--quiet",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert_eq!(witness.connections(), 0, "geosem run connected to {url}");
    assert_refused(&run, url);
}

#[test]
fn knowledge_query_refuses_a_private_address_before_any_connect() {
    let name = "knowledge_query_refuses_a_private_address_before_any_connect";
    if isolate_with(name, SETUP) == Isolation::RanInChild {
        return;
    }
    let witness = Witness::listen("192.168.1.1:9");
    let url = "http://192.168.1.1:9/";
    let outputs: Vec<Output> = [
        &["knowledge", "query", "ASK {}", "--knowledge", url][..],
        &["knowledge", "explain", "Bottle", "Cup", "--knowledge", url],
        &["knowledge", "reset", "--knowledge", url],
    ]
    .iter()
    .map(|cmd| geosem(cmd))
    .collect();
    let seen = witness.connections();
    assert_eq!(seen, 0, "geosem knowledge connected to {url}");
    for out in &outputs {
        assert_refused(out, url);
    }
}

/// The other half: with the opt-out the same kind of URL is connected to,
/// so the witness above would have seen a connect.
#[test]
fn with_allow_remote_knowledge_a_remote_endpoint_is_connected_to() {
    let name = "with_allow_remote_knowledge_a_remote_endpoint_is_connected_to";
    if isolate_with(name, SETUP) == Isolation::RanInChild {
        return;
    }
    let witness = Witness::listen("192.168.1.1:9");
    let q = geosem(&[
        "knowledge",
        "query",
        "ASK {}",
        "--knowledge",
        "http://192.168.1.1:9/",
        "--allow-remote-knowledge",
    ]);
    // The witness closes the connection: an error, but after a connect.
    assert!(!q.status.success());
    assert!(
        witness.connections() >= 1,
        "no connect with --allow-remote-knowledge"
    );
}

/// A host name is refused without a name lookup: under strace the refused
/// command opens no IPv4 or IPv6 socket at all (a DNS query would need one).
#[test]
fn a_knowledge_host_name_is_refused_without_a_dns_lookup() {
    let name = "a_knowledge_host_name_is_refused_without_a_dns_lookup";
    if isolate_with(name, SETUP) == Isolation::RanInChild {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("strace.txt");
    let url = "http://sparql.example.com:9/";
    let traced = |extra: &[&str]| {
        let mut c = Command::new("strace");
        c.args(["-f", "-qq", "-e", "trace=socket,connect", "-o"])
            .arg(&trace)
            .arg(env!("CARGO_BIN_EXE_geosem"))
            .args(["knowledge", "query", "ASK {}", "--knowledge", url])
            .args(extra);
        let out = c.output().unwrap_or_else(|e| {
            panic!("strace could not run ({e}); scripts/test installs it (apt-get install strace)")
        });
        (out, std::fs::read_to_string(&trace).unwrap())
    };
    let (out, calls) = traced(&[]);
    let inet: Vec<&str> = calls
        .lines()
        .filter(|l| l.contains("AF_INET") || l.contains("AF_UNIX"))
        .collect();
    assert!(
        inet.is_empty(),
        "sockets opened for a refused URL: {inet:?}"
    );
    assert_refused(&out, url);
    // The same trace does show the lookup when the name is allowed.
    let (_, calls) = traced(&["--allow-remote-knowledge"]);
    assert!(
        calls.lines().any(|l| l.contains("AF_INET")),
        "strace saw no lookup even with --allow-remote-knowledge:\n{calls}"
    );
}
