//! geosem's queries and updates on real SPARQL servers (Virtuoso, Oxigraph's
//! server), each started on 127.0.0.1 with a throwaway database and loaded
//! with `SparqlEndpoint::push_prior` (what `geosem knowledge push` does).

use geosem_knowledge::{Knowledge, QueryFile, SparqlEndpoint, Value};

mod support {
    pub(crate) mod servers;
}
use support::servers;

fn policy_queries() -> Vec<QueryFile> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../rules/queries");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rq"))
        .collect();
    files.sort();
    files.iter().map(|f| QueryFile::load(f).unwrap()).collect()
}

/// Rows as sorted text, numbers to 9 decimals.
fn rows(k: &Knowledge, q: &QueryFile, target: &str) -> Vec<String> {
    let mut r: Vec<String> = q
        .run(k, &[("target", target)])
        .unwrap_or_else(|e| panic!("{}: {e}", q.path.display()))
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
}

#[test]
fn an_empty_server_is_refused_naming_knowledge_push_and_a_pushed_one_is_accepted() {
    for server in servers::all() {
        let endpoint = SparqlEndpoint::new(&server.url).unwrap();
        let e = endpoint.check_ontology().unwrap_err().to_string();
        assert!(
            e.contains("geosem knowledge push") && e.contains(&server.url),
            "{}: {e}",
            server.name
        );
        let sent = endpoint
            .push_prior(&Knowledge::embedded().unwrap())
            .unwrap();
        assert_eq!(
            sent,
            Knowledge::embedded().unwrap().store().len().unwrap(),
            "{}",
            server.name
        );
        endpoint.check_ontology().unwrap();
        // A second push replaces the prior: nothing doubles.
        endpoint
            .push_prior(&Knowledge::embedded().unwrap())
            .unwrap();
        let t = endpoint
            .select("SELECT (COUNT(*) AS ?n) WHERE { GRAPH <https://geosem.dev/graph/prior> { ?s ?p ?o } }")
            .unwrap();
        assert_eq!(
            t.get(0, "n").and_then(Value::as_f64),
            Some(sent as f64),
            "{}",
            server.name
        );
    }
}

/// Every policy query (rules/queries/*.rq, bound as the engine binds it)
/// gives on each server the rows of the embedded store, before and after
/// the same learning.
#[test]
fn the_policy_queries_on_each_real_server_give_the_embedded_rows() {
    let queries = policy_queries();
    assert!(queries.len() >= 8);
    for server in servers::all() {
        let endpoint = SparqlEndpoint::new(&server.url).unwrap();
        endpoint
            .push_prior(&Knowledge::embedded().unwrap())
            .unwrap();
        let mut remote = Knowledge::remote(endpoint).unwrap();
        let mut local = Knowledge::embedded().unwrap();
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
                    let started = std::time::Instant::now();
                    let r = rows(&remote, q, target);
                    let took = started.elapsed();
                    let started = std::time::Instant::now();
                    let l = rows(&local, q, target);
                    let embedded = started.elapsed();
                    assert_eq!(
                        r,
                        l,
                        "{}: {} for {target} (learned: {learned})",
                        server.name,
                        q.path.display()
                    );
                    // For BENCHMARKS.md: latency per query and server.
                    eprintln!(
                        "latency {} | {} | {target} | learned {learned} | {} rows | {:.1} ms | embedded {:.1} ms",
                        server.name,
                        q.name,
                        r.len(),
                        took.as_secs_f64() * 1e3,
                        embedded.as_secs_f64() * 1e3
                    );
                }
            }
        }
    }
}

/// Four robots learning at once on one server, each into its own graph:
/// every robot's graph holds all its scenes, and the blended probability is
/// the blend of the prior with the sum over the robots.
#[test]
fn four_concurrent_learners_lose_nothing_and_the_blend_reads_their_sum() {
    use geosem_knowledge::Relation;
    use geosem_knowledge::{blend, robot_graph};
    const SCENES: usize = 20;
    for server in servers::all() {
        let endpoint = SparqlEndpoint::new(&server.url).unwrap();
        endpoint
            .push_prior(&Knowledge::embedded().unwrap())
            .unwrap();
        let before = Knowledge::remote(endpoint.clone())
            .unwrap()
            .blended(Relation::LocatedAt, "Cup", "Kitchen")
            .unwrap();
        std::thread::scope(|s| {
            for r in 0..4 {
                let url = server.url.clone();
                s.spawn(move || {
                    let mut k = Knowledge::remote(
                        SparqlEndpoint::new(&url)
                            .unwrap()
                            .with_robot(&format!("robot-{r}"))
                            .unwrap(),
                    )
                    .unwrap();
                    for _ in 0..SCENES {
                        k.update_relations(&[("Cup".to_string(), 0.5)], Some("Kitchen"))
                            .unwrap();
                    }
                });
            }
        });
        for r in 0..4 {
            let g = robot_graph(&format!("robot-{r}")).unwrap();
            let t = endpoint
                .select_precise(
                    &format!("SELECT ?n WHERE {{ GRAPH <{g}> {{ <https://geosem.dev/learned/LocatedAt/Cup/Kitchen> <https://geosem.dev/ontology#count> ?n }} }}"),
                    &["n".to_string()],
                )
                .unwrap();
            assert_eq!(
                t.get(0, "n").and_then(Value::as_f64),
                Some(0.5 * SCENES as f64),
                "{}: robot-{r}",
                server.name
            );
        }
        let after = Knowledge::remote(endpoint.clone())
            .unwrap()
            .blended(Relation::LocatedAt, "Cup", "Kitchen")
            .unwrap();
        let k = 4.0 * 0.5 * SCENES as f64;
        assert_eq!(after.count, k, "{}", server.name);
        assert!(
            (after.probability - blend(before.prior, k, k)).abs() < 1e-12,
            "{}: {after:?} (prior {})",
            server.name,
            before.prior
        );
    }
}

/// `geosem knowledge push --learned` / `pull` on each real server: two
/// robots' learned files pushed (one twice), pulled back as one file whose
/// counts are their sum, at full precision.
#[test]
fn learned_files_pushed_and_pulled_back_keep_their_counts_on_each_server() {
    use geosem_knowledge::Relation;
    let dir = tempfile::tempdir().unwrap();
    let file = |name: &str, scenes: &[(&[(&str, f32)], &str)]| {
        let mut k = Knowledge::embedded().unwrap();
        for (objects, zone) in scenes {
            let seen: Vec<(String, f32)> =
                objects.iter().map(|(c, p)| (c.to_string(), *p)).collect();
            k.update_relations(&seen, Some(zone)).unwrap();
        }
        let path = dir.path().join(name);
        k.save_learned(&path).unwrap();
        (path, k)
    };
    let (a, ka) = file(
        "a.nt",
        &[
            (&[("Cup", 0.9), ("Bottle", 0.7)], "Kitchen"),
            (&[("Cup", 4.0 / 9.0), ("Laptop", 1.0)], "Office"),
        ],
    );
    let (b, kb) = file("b.nt", &[(&[("Cup", 0.5), ("Bottle", 1.0)], "Kitchen")]);
    for server in servers::all() {
        let robot = |id: &str| {
            SparqlEndpoint::new(&server.url)
                .unwrap()
                .with_robot(id)
                .unwrap()
        };
        robot("a").push_learned(&a).unwrap();
        robot("b").push_learned(&b).unwrap();
        let moved = robot("a").push_learned(&a).unwrap();
        assert_eq!(moved.scenes, 2.0, "{}", server.name);
        let pulled = dir
            .path()
            .join(format!("{}.nt", server.name.replace(' ', "-")));
        let moved = robot("a").pull_learned(&pulled).unwrap();
        assert_eq!(moved.scenes, 3.0, "{}", server.name);
        let mut fleet = Knowledge::embedded().unwrap();
        fleet.load_learned(&pulled).unwrap();
        for (rel, s, o) in [
            (Relation::CoLocatedWith, "Cup", "Bottle"),
            (Relation::CoLocatedWith, "Cup", "Laptop"),
            (Relation::LocatedAt, "Cup", "Kitchen"),
            (Relation::LocatedAt, "Cup", "Office"),
        ] {
            let sum = ka.blended(rel, s, o).unwrap().count + kb.blended(rel, s, o).unwrap().count;
            let got = fleet.blended(rel, s, o).unwrap().count;
            assert!(
                (got - sum).abs() < 1e-9,
                "{}: {rel:?}({s}, {o}) = {got}, expected {sum}",
                server.name
            );
        }
    }
}
