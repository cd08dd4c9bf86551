//! The SPARQL 1.1 Protocol backend against a real endpoint on loopback: a
//! minimal HTTP server in this test wrapping an in-memory oxigraph store
//! (oxigraph's own server, oxigraph-cli, needs RocksDB: about 25 minutes to
//! build on 2 cores, too slow for CI).

use geosem_knowledge::{Backend, Knowledge, QueryFile, Relation, SparqlEndpoint, Value};
use oxigraph::model::Term;
use oxigraph::sparql::{QueryResults, SparqlEvaluator};
use oxigraph::store::Store;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpListener;

/// Serve SPARQL on 127.0.0.1 (a random port) from `store`, one thread.
fn serve(store: Store) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    std::thread::spawn(move || {
        for conn in listener.incoming() {
            let Ok(conn) = conn else { continue };
            let mut reader = BufReader::new(conn.try_clone().unwrap());
            let mut request_line = String::new();
            if reader.read_line(&mut request_line).is_err() {
                continue;
            }
            let mut length = 0usize;
            loop {
                let mut h = String::new();
                if reader.read_line(&mut h).unwrap_or(0) == 0 || h == "\r\n" {
                    break;
                }
                if let Some((k, v)) = h.split_once(':') {
                    if k.eq_ignore_ascii_case("content-length") {
                        length = v.trim().parse().unwrap_or(0);
                    }
                }
            }
            let mut body = vec![0; length];
            if reader.read_exact(&mut body).is_err() {
                continue;
            }
            let body = String::from_utf8_lossy(&body).into_owned();
            let path = request_line.split_whitespace().nth(1).unwrap_or("");
            let (status, answer) = match path {
                "/query" => answer_query(&store, &body),
                "/update" => match SparqlEvaluator::new().parse_update(&body) {
                    Ok(u) => match u.on_store(&store).execute() {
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
    });
    url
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

#[test]
fn learning_through_an_endpoint_gives_the_same_blend_as_the_embedded_store() {
    let embedded = Knowledge::embedded().unwrap();
    // The endpoint's store starts with the same prior.
    let url = serve(embedded.store().clone());
    let mut remote = Backend::Remote(SparqlEndpoint::new(&url).unwrap());
    let mut local = Backend::Local(Knowledge::embedded().unwrap());
    let scene = [("Cup".to_string(), 0.9f32), ("Bottle".to_string(), 0.7)];
    for b in [&mut remote, &mut local] {
        b.update_relations(&scene, Some("Office")).unwrap();
        b.update_relations(&scene[..1], Some("Office")).unwrap();
    }
    for (rel, s, o) in [
        (Relation::CoLocatedWith, "Cup", "Bottle"),
        (Relation::CoLocatedWith, "Bottle", "Cup"),
        (Relation::LocatedAt, "Cup", "Office"),
        (Relation::LocatedOnTopOf, "Cup", "Table"),
    ] {
        let r = remote.blended(rel, s, o).unwrap();
        let l = local.blended(rel, s, o).unwrap();
        assert!(
            (r.probability - l.probability).abs() < 1e-12,
            "{r:?} vs {l:?}"
        );
        assert!(r.count > 0.0 || rel == Relation::LocatedOnTopOf, "{r:?}");
    }
    let e = remote.explain("Bottle", "Cup").unwrap();
    assert_eq!(e.scenes, 2.0);
    remote.reset_learned().unwrap();
    assert_eq!(remote.explain("Bottle", "Cup").unwrap().scenes, 0.0);
}

#[test]
fn an_endpoint_error_names_the_url_and_the_status() {
    let url = serve(Store::new().unwrap());
    let remote = Backend::Remote(SparqlEndpoint::new(&url).unwrap());
    let e = remote
        .select("SELECT ?x WHERE { broken")
        .unwrap_err()
        .to_string();
    assert!(e.contains(&url) && e.contains("400"), "{e}");
    let e = SparqlEndpoint::new("https://example.invalid/")
        .unwrap_err()
        .to_string();
    assert!(e.contains("http://"), "{e}");
}

/// The policy's queries (`rules/queries/*.rq`, as the engine runs them) on a
/// `Knowledge::remote` give the rows of the embedded store, before and after
/// learning through it (the updates go to the endpoint too).
#[test]
fn the_policy_queries_on_a_remote_knowledge_give_the_embedded_rows() {
    let url = serve(Knowledge::embedded().unwrap().store().clone());
    let mut remote = Knowledge::remote(SparqlEndpoint::new(&url).unwrap()).unwrap();
    let mut local = Knowledge::embedded().unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../rules/queries");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rq"))
        .collect();
    files.sort();
    let queries: Vec<QueryFile> = files.iter().map(|f| QueryFile::load(f).unwrap()).collect();
    assert!(queries.len() >= 3, "{files:?}");
    let rows = |k: &Knowledge, q: &QueryFile, target: &str| {
        let mut r: Vec<String> = q
            .run(k, &[("target", target)])
            .unwrap()
            .iter()
            .map(|row| {
                row.iter()
                    .map(|v| match v {
                        Value::Number(n) => format!("{n:.9}"),
                        other => format!("{other:?}"),
                    })
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect();
        r.sort();
        r
    };
    let scenes = [
        (
            vec![("Cup", 0.9f32), ("Bottle", 0.7), ("Table", 0.8)],
            "Kitchen",
        ),
        (vec![("Cup", 0.6), ("Laptop", 0.9)], "Office"),
        (vec![("Bottle", 1.0), ("Mug", 0.5)], "Kitchen"),
    ];
    for learned in [false, true] {
        if learned {
            for (objects, zone) in &scenes {
                let objects: Vec<(String, f32)> =
                    objects.iter().map(|(c, p)| (c.to_string(), *p)).collect();
                remote.update_relations(&objects, Some(zone)).unwrap();
                local.update_relations(&objects, Some(zone)).unwrap();
            }
        }
        for q in &queries {
            for target in ["Cup", "Mug", "Bottle"] {
                let (r, l) = (rows(&remote, q, target), rows(&local, q, target));
                assert_eq!(
                    r,
                    l,
                    "{} for {target} (learned: {learned})",
                    q.path.display()
                );
            }
        }
    }
    // What was learned is in the endpoint, not in the remote's local store.
    assert_eq!(remote.store().len().unwrap(), 0);
    let e = remote.explain("Bottle", "Cup").unwrap();
    assert_eq!(e.scenes, 3.0);
    let err = remote
        .save_learned(std::path::Path::new("x.nt"))
        .unwrap_err();
    assert!(err.to_string().contains(&url), "{err}");
}
