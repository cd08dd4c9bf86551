//! A minimal SPARQL 1.1 Protocol server over an in-memory oxigraph store,
//! for knowledge/tests/endpoint.rs and the sparql_server example (which
//! includes this file). oxigraph's own server, oxigraph-cli, needs RocksDB:
//! about 25 minutes to build on 2 cores, too slow for CI. Loopback only.

use oxigraph::model::Term;
use oxigraph::sparql::{QueryResults, SparqlEvaluator};
use oxigraph::store::Store;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;

/// Serve SPARQL on 127.0.0.1 (a random port) from `store` on a thread of
/// its own; returns the endpoint's URL.
#[allow(dead_code)]
pub(crate) fn serve(store: Store) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    std::thread::spawn(move || serve_on(store, listener));
    url
}

/// Answer SPARQL 1.1 Protocol requests from `store` on `listener`, one at
/// a time, until the listener fails: POST /query and POST /update.
pub(crate) fn serve_on(store: Store, listener: TcpListener) {
    for conn in listener.incoming() {
        let Ok(conn) = conn else { continue };
        answer_connection(&store, conn);
    }
}

/// A server that can be stopped: its port then refuses connections, as a
/// server that went down; [`Stoppable::restart`] serves the same store on
/// the same port again.
#[allow(dead_code)]
pub(crate) struct Stoppable {
    pub url: String,
    store: Store,
    port: u16,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

#[allow(dead_code)]
impl Stoppable {
    /// Serve `store` on a free port of 127.0.0.1.
    pub(crate) fn start(store: Store) -> Stoppable {
        Stoppable::on(store, 0)
    }

    fn on(store: Store, port: u16) -> Stoppable {
        use std::sync::atomic::{AtomicBool, Ordering};
        let listener = TcpListener::bind(("127.0.0.1", port)).unwrap();
        let port = listener.local_addr().unwrap().port();
        listener.set_nonblocking(true).unwrap();
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let (s, flag) = (store.clone(), stop.clone());
        let thread = std::thread::spawn(move || {
            while !flag.load(Ordering::SeqCst) {
                match listener.accept() {
                    Ok((conn, _)) => {
                        let _ = conn.set_nonblocking(false);
                        answer_connection(&s, conn);
                    }
                    Err(_) => std::thread::sleep(std::time::Duration::from_millis(5)),
                }
            }
        });
        Stoppable {
            url: format!("http://127.0.0.1:{port}/"),
            store,
            port,
            stop,
            thread: Some(thread),
        }
    }

    /// Close the port (connections are refused from now on).
    pub(crate) fn stop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }

    /// Serve the same store on the same port again.
    pub(crate) fn restart(&mut self) {
        self.stop();
        *self = Stoppable::on(self.store.clone(), self.port);
    }
}

impl Drop for Stoppable {
    fn drop(&mut self) {
        self.stop();
    }
}

/// Answer the one request of `conn` from `store`.
fn answer_connection(store: &Store, conn: std::net::TcpStream) {
    let mut reader = BufReader::new(conn.try_clone().unwrap());
    let mut request_line = String::new();
    if reader.read_line(&mut request_line).is_err() {
        return;
    }
    let mut length = 0usize;
    let mut form = false;
    loop {
        let mut h = String::new();
        if reader.read_line(&mut h).unwrap_or(0) == 0 || h == "\r\n" {
            break;
        }
        if let Some((k, v)) = h.split_once(':') {
            if k.eq_ignore_ascii_case("content-length") {
                length = v.trim().parse().unwrap_or(0);
            }
            if k.eq_ignore_ascii_case("content-type") {
                form = v.trim().starts_with("application/x-www-form-urlencoded");
            }
        }
    }
    let mut body = vec![0; length];
    if reader.read_exact(&mut body).is_err() {
        return;
    }
    let mut body = String::from_utf8_lossy(&body).into_owned();
    if form {
        // `query=...` or `update=...`, URL-encoded (what geosem sends).
        body = body
            .split('&')
            .find_map(|kv| {
                kv.strip_prefix("query=")
                    .or_else(|| kv.strip_prefix("update="))
            })
            .map(form_decode)
            .unwrap_or_default();
    }
    let path = request_line.split_whitespace().nth(1).unwrap_or("");
    let (status, answer) = match path {
        "/query" => answer_query(store, &body),
        "/update" => match SparqlEvaluator::new().parse_update(&body) {
            Ok(u) => match u.on_store(store).execute() {
                Ok(()) => ("204 No Content", String::new()),
                Err(e) => ("500 Internal Server Error", e.to_string()),
            },
            Err(e) => ("400 Bad Request", e.to_string()),
        },
        _ => ("404 Not Found", "no such endpoint".into()),
    };
    let mut conn = conn;
    let _ = write!(
        conn,
        "HTTP/1.1 {status}\r\nContent-Type: application/sparql-results+json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{answer}",
        answer.len()
    );
}

/// Decode one `application/x-www-form-urlencoded` value.
fn form_decode(v: &str) -> String {
    let mut out = Vec::with_capacity(v.len());
    let b = v.as_bytes();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < b.len() => {
                let hex = std::str::from_utf8(&b[i + 1..i + 3]).unwrap_or("");
                match u8::from_str_radix(hex, 16) {
                    Ok(x) => out.push(x),
                    Err(_) => out.extend_from_slice(&b[i..i + 3]),
                }
                i += 2;
            }
            x => out.push(x),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

fn answer_query(store: &Store, q: &str) -> (&'static str, String) {
    let prepared = match SparqlEvaluator::new().parse_query(q) {
        Ok(p) => p,
        Err(e) => return ("400 Bad Request", e.to_string()),
    };
    match prepared.on_store(store).execute() {
        Ok(QueryResults::Solutions(sol)) => {
            let vars: Vec<String> = sol
                .variables()
                .iter()
                .map(|v| v.as_str().to_string())
                .collect();
            let mut bindings = Vec::new();
            for s in sol {
                let Ok(s) = s else {
                    return ("500 Internal Server Error", "evaluation".into());
                };
                let mut b = serde_json::Map::new();
                for v in &vars {
                    if let Some(t) = s.get(v.as_str()) {
                        let j = match t {
                            Term::NamedNode(n) => {
                                serde_json::json!({"type": "uri", "value": n.as_str()})
                            }
                            Term::BlankNode(n) => {
                                serde_json::json!({"type": "bnode", "value": n.as_str()})
                            }
                            Term::Literal(l) => {
                                serde_json::json!({"type": "literal", "value": l.value(), "datatype": l.datatype().as_str()})
                            }
                            #[allow(unreachable_patterns)]
                            _ => continue,
                        };
                        b.insert(v.clone(), j);
                    }
                }
                bindings.push(serde_json::Value::Object(b));
            }
            let out =
                serde_json::json!({"head": {"vars": vars}, "results": {"bindings": bindings}});
            ("200 OK", out.to_string())
        }
        Ok(QueryResults::Boolean(b)) => (
            "200 OK",
            serde_json::json!({"head": {}, "boolean": b}).to_string(),
        ),
        Ok(_) => ("400 Bad Request", "graph results not supported".into()),
        Err(e) => ("500 Internal Server Error", e.to_string()),
    }
}
