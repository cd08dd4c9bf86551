//! The SPARQL 1.1 Protocol backend against a real endpoint on loopback: the
//! minimal HTTP server of tests/support/loopback_server.rs wrapping an
//! in-memory oxigraph store (oxigraph's own server, oxigraph-cli, needs
//! RocksDB: about 25 minutes to build on 2 cores, too slow for CI).

use geosem_knowledge::{Knowledge, QueryFile, Relation, SparqlEndpoint, Value};
use oxigraph::store::Store;

mod support {
    pub(crate) mod loopback_server;
}
use support::loopback_server::serve;

#[test]
fn learning_through_an_endpoint_gives_the_same_blend_as_the_embedded_store() {
    let embedded = Knowledge::embedded().unwrap();
    // The endpoint's store starts with the same prior.
    let url = serve(embedded.store());
    let mut remote = Knowledge::remote(SparqlEndpoint::new(&url).unwrap()).unwrap();
    let mut local = Knowledge::embedded().unwrap();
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
    let remote = Knowledge::remote(SparqlEndpoint::new(&url).unwrap()).unwrap();
    let e = remote
        .select(std::path::Path::new("<query>"), "SELECT ?x WHERE { broken")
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
    let url = serve(Knowledge::embedded().unwrap().store());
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
