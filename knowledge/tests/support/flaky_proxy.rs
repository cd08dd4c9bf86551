//! An HTTP proxy on loopback in front of a SPARQL server, that can be told to
//! fail: answer updates (or everything) with 502, or never answer. For the
//! tests of an endpoint that fails mid-episode.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// What the proxy does with a request.
#[allow(dead_code)]
pub(crate) mod mode {
    pub(crate) const FORWARD: usize = 0;
    /// `/update` gets 502, queries are forwarded.
    pub(crate) const UPDATES_502: usize = 1;
    /// `/update` gets no answer at all (the connection stays open).
    pub(crate) const UPDATES_HANG: usize = 2;
    /// Nothing gets an answer (a server that stalled): queries and updates.
    pub(crate) const ALL_HANG: usize = 3;
}

/// The proxy's switch and counters.
#[derive(Default)]
pub(crate) struct Proxy {
    pub mode: AtomicUsize,
    /// Update requests received (forwarded or not).
    pub updates: AtomicUsize,
}

/// Start a proxy on 127.0.0.1 in front of `upstream` (`http://127.0.0.1:PORT/`);
/// returns its URL and its switch.
#[allow(dead_code)]
pub(crate) fn proxy(upstream: &str) -> (String, Arc<Proxy>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    let upstream = upstream
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .to_string();
    let state = Arc::new(Proxy::default());
    let s = state.clone();
    std::thread::spawn(move || {
        for conn in listener.incoming() {
            let Ok(conn) = conn else { continue };
            let (s, upstream) = (s.clone(), upstream.clone());
            std::thread::spawn(move || handle(conn, &s, &upstream));
        }
    });
    (url, state)
}

fn handle(mut conn: TcpStream, state: &Proxy, upstream: &str) {
    let mut reader = BufReader::new(conn.try_clone().unwrap());
    let mut head = String::new();
    let mut length = 0usize;
    loop {
        let mut h = String::new();
        if reader.read_line(&mut h).unwrap_or(0) == 0 {
            return;
        }
        if let Some((k, v)) = h.split_once(':') {
            if k.eq_ignore_ascii_case("content-length") {
                length = v.trim().parse().unwrap_or(0);
            }
        }
        let end = h == "\r\n";
        head.push_str(&h);
        if end {
            break;
        }
    }
    let mut body = vec![0; length];
    if reader.read_exact(&mut body).is_err() {
        return;
    }
    let is_update = head
        .lines()
        .next()
        .is_some_and(|l| l.split_whitespace().nth(1) == Some("/update"));
    if state.mode.load(Ordering::SeqCst) == mode::ALL_HANG {
        if is_update {
            state.updates.fetch_add(1, Ordering::SeqCst);
        }
        std::thread::sleep(std::time::Duration::from_secs(600));
        return;
    }
    if is_update {
        state.updates.fetch_add(1, Ordering::SeqCst);
        match state.mode.load(Ordering::SeqCst) {
            mode::UPDATES_502 => {
                let _ = conn.write_all(
                    b"HTTP/1.1 502 Bad Gateway\r\nContent-Length: 11\r\nConnection: close\r\n\r\nbad gateway",
                );
                return;
            }
            mode::UPDATES_HANG => {
                // Hold the connection open, never answer.
                std::thread::sleep(std::time::Duration::from_secs(600));
                return;
            }
            _ => {}
        }
    }
    let Ok(mut up) = TcpStream::connect(upstream) else {
        return;
    };
    if up.write_all(head.as_bytes()).is_err() || up.write_all(&body).is_err() {
        return;
    }
    let mut answer = Vec::new();
    let _ = up.read_to_end(&mut answer);
    let _ = conn.write_all(&answer);
}
