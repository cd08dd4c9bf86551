//! A minimal SPARQL 1.1 Protocol server on loopback over an in-memory
//! oxigraph store holding the embedded ontology, to try
//! `geosem run --knowledge http://127.0.0.1:PORT/` and `geosem knowledge
//! ... --knowledge URL` by hand (the server of knowledge/tests/endpoint.rs, from
//! knowledge/tests/support/loopback_server.rs).
//!
//! `cargo run --release -p geosem-knowledge --example sparql_server -- [PORT]`
//! (queries: POST /query, updates: POST /update; one connection at a time).

use std::net::TcpListener;

#[path = "../tests/support/loopback_server.rs"]
mod loopback_server;

fn main() {
    let port: u16 = std::env::args()
        .nth(1)
        .map(|p| p.parse().expect("PORT is a number"))
        .unwrap_or(7878);
    let knowledge = geosem_knowledge::Knowledge::embedded().expect("embedded ontology");
    // Loopback only.
    let listener = TcpListener::bind(("127.0.0.1", port)).expect("bind 127.0.0.1");
    eprintln!(
        "serving the embedded ontology on http://{}/",
        listener.local_addr().unwrap()
    );
    loopback_server::serve_on(knowledge.store(), listener);
}
