//! What an endpoint may reach (knowledge/src/reach.rs): a URL off loopback is
//! refused when the endpoint is made, and nothing the server answers (a
//! redirect) takes the client elsewhere.

use geosem_knowledge::{KnowledgeError, Reach, ReachError, SparqlEndpoint};
use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::time::Duration;

#[test]
fn a_non_loopback_knowledge_url_is_refused_when_the_endpoint_is_made() {
    for url in [
        "http://10.0.0.1:1/",
        "http://192.168.1.1:9/",
        "http://sparql.example.com/",
    ] {
        match SparqlEndpoint::new(url) {
            Err(KnowledgeError::Reach(ReachError::NotLoopback { url: u, .. })) => {
                assert_eq!(u, url)
            }
            other => panic!("{url}: {other:?}"),
        }
        assert!(
            SparqlEndpoint::with_reach(url, Reach::Remote).is_ok(),
            "{url}"
        );
    }
    for url in [
        "http://127.0.0.1:7878/",
        "http://localhost:7878/",
        "http://[::1]:7878/",
    ] {
        assert!(SparqlEndpoint::new(url).is_ok(), "{url}");
    }
}

/// Answers every request on 127.0.0.1 with a 307 to `location`.
fn redirecting_server(location: String) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    std::thread::spawn(move || {
        for conn in listener.incoming() {
            let Ok(mut conn) = conn else { continue };
            let mut reader = BufReader::new(conn.try_clone().unwrap());
            let mut line = String::new();
            while reader.read_line(&mut line).unwrap_or(0) > 0 && line != "\r\n" {
                line.clear();
            }
            let _ = write!(
                conn,
                "HTTP/1.1 307 Temporary Redirect\r\nLocation: {location}\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
            );
        }
    });
    url
}

#[test]
fn a_redirect_is_not_followed_by_the_endpoint_client() {
    // The redirect's target is on loopback too, so only the "no redirects"
    // setting (not the loopback check) keeps the client from going there.
    let target = TcpListener::bind("127.0.0.1:0").unwrap();
    target.set_nonblocking(true).unwrap();
    let location = format!("http://{}/query", target.local_addr().unwrap());
    let url = redirecting_server(location.clone());
    for reach in [Reach::Loopback, Reach::Remote] {
        let e = SparqlEndpoint::with_reach(&url, reach)
            .unwrap()
            .select("ASK {}")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("307") && e.contains(&location) && e.contains("not followed"),
            "{reach:?}: {e}"
        );
    }
    std::thread::sleep(Duration::from_millis(50));
    assert!(
        target.accept().is_err(),
        "the client followed the redirect to {location}"
    );
}
