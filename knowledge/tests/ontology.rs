//! The shipped ontology files: they load, every class a relation statement
//! names is declared, and the paper's real-world case comes out of them.

use geosem_knowledge::Knowledge;
use oxigraph::sparql::{QueryResults, SparqlEvaluator};

fn select(k: &Knowledge, q: &str) -> Vec<Vec<String>> {
    let QueryResults::Solutions(sol) = SparqlEvaluator::new()
        .parse_query(q)
        .unwrap()
        .on_store(&k.store())
        .execute()
        .unwrap()
    else {
        panic!("not a SELECT")
    };
    let vars: Vec<String> = sol
        .variables()
        .iter()
        .map(|v| v.as_str().to_string())
        .collect();
    sol.map(|s| {
        let s = s.unwrap();
        vars.iter()
            .map(|v| match s.get(v.as_str()) {
                Some(oxigraph::model::Term::NamedNode(n)) => {
                    geosem_knowledge::local_name(n.as_str()).to_string()
                }
                Some(oxigraph::model::Term::Literal(l)) => l.value().to_string(),
                Some(t) => t.to_string(),
                None => String::new(),
            })
            .collect()
    })
    .collect()
}

const PREFIX: &str = "PREFIX gs: <https://geosem.dev/ontology#>
PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>
PREFIX owl: <http://www.w3.org/2002/07/owl#>\n";

#[test]
fn every_class_in_a_relation_statement_is_declared_under_object_or_zone() {
    let k = Knowledge::embedded().unwrap();
    let rows = select(
        &k,
        &format!(
            "{PREFIX} SELECT DISTINCT ?c WHERE {{
                ?st a ?rel . ?rel rdfs:subClassOf gs:Relation .
                {{ ?st gs:subject ?c }} UNION {{ ?st gs:object ?c }}
                FILTER NOT EXISTS {{ ?c rdfs:subClassOf* gs:Object }}
                FILTER NOT EXISTS {{ ?c rdfs:subClassOf* gs:Zone }}
            }}"
        ),
    );
    assert!(rows.is_empty(), "undeclared classes: {rows:?}");
}

#[test]
fn every_relation_statement_has_probability_in_unit_interval_and_a_source() {
    let k = Knowledge::embedded().unwrap();
    let rows = select(
        &k,
        &format!(
            "{PREFIX} SELECT ?st WHERE {{
                ?st a ?rel . ?rel rdfs:subClassOf gs:Relation .
                OPTIONAL {{ ?st gs:probability ?p }} OPTIONAL {{ ?st gs:source ?s }}
                FILTER (!BOUND(?p) || !BOUND(?s) || ?p < 0 || ?p > 1 || DATATYPE(?p) != <http://www.w3.org/2001/XMLSchema#double>)
            }}"
        ),
    );
    assert!(rows.is_empty(), "{} bad statements", rows.len());
    let n = select(
        &k,
        &format!("{PREFIX} SELECT (COUNT(?st) AS ?n) WHERE {{ ?st a gs:LocatedAt }}"),
    );
    assert!(
        n[0][0].parse::<u32>().unwrap() > 100,
        "procthor.ttl not embedded? {n:?}"
    );
}

fn best(k: &Knowledge, rel: &str, s: &str, o: &str, symmetric: bool) -> f64 {
    let pattern = if symmetric {
        format!("{{ ?st gs:subject gs:{s} ; gs:object gs:{o} }} UNION {{ ?st gs:subject gs:{o} ; gs:object gs:{s} }}")
    } else {
        format!("?st gs:subject gs:{s} ; gs:object gs:{o} .")
    };
    let rows = select(
        k,
        &format!(
            "{PREFIX} SELECT (MAX(?p) AS ?best) WHERE {{ ?st a gs:{rel} ; gs:probability ?p ;
             gs:source \"hand-written, office setting after Banerjee et al.\" . {pattern} }}"
        ),
    );
    rows[0][0].parse().unwrap_or(0.0)
}

#[test]
fn the_papers_real_world_case_comes_out_of_the_office_knowledge() {
    let k = Knowledge::embedded().unwrap();
    assert!(best(&k, "CoLocatedWith", "Cup", "Bottle", true) >= 0.8);
    assert!(best(&k, "CoLocatedWith", "Cup", "Table", true) >= 0.8);
    assert!(best(&k, "LocatedOnTopOf", "Cup", "Table", false) >= 0.8);
    let chair = best(&k, "OcclusionBy", "Cup", "Chair", false);
    assert!(chair >= 0.5, "Chair occludes Cup: {chair}");
    assert!(best(&k, "LocatedAt", "SecuritySign", "SecurityRoom", false) >= 0.9);
    // The office zones exist with the README's hierarchy.
    let rows = select(
        &k,
        &format!(
            "{PREFIX} SELECT ?x WHERE {{ BIND(1 AS ?x)
             FILTER EXISTS {{ gs:Pantry rdfs:subClassOf* gs:Kitchen . gs:SecurityRoom rdfs:subClassOf* gs:RestrictedZone }} }}"
        ),
    );
    assert_eq!(rows.len(), 1);
}

#[test]
fn procthor_ttl_is_what_the_importer_generates_from_the_shared_data() {
    let dir = geosem_knowledge::procthor::default_dir();
    if !dir.join("receptacles.json").exists() {
        eprintln!(
            "skipped: no ProcTHOR data at {} (set GEOSEM_SHARED)",
            dir.display()
        );
        return;
    }
    let ttl = geosem_knowledge::procthor::import_turtle(
        &dir,
        "geosem knowledge import-procthor --from ../shared/data/procthor -o ontology/procthor.ttl",
    )
    .unwrap();
    assert!(
        ttl == include_str!("../../ontology/procthor.ttl"),
        "ontology/procthor.ttl is stale: regenerate it with the command in its header"
    );
}

#[test]
fn a_misspelt_target_class_is_refused_with_the_nearest_known_names() {
    let k = Knowledge::embedded().unwrap();
    k.check_class("Cup").unwrap();
    let cased = k.check_class("cup").unwrap_err();
    match &cased {
        geosem_knowledge::KnowledgeError::UnknownClass { suggestions, .. } => {
            assert_eq!(suggestions.first().map(String::as_str), Some("Cup"))
        }
        other => panic!("expected UnknownClass, got {other:?}"),
    }
    assert!(cased.to_string().contains("did you mean Cup"), "{cased}");
    let nonsense = k.check_class("Xyzzy").unwrap_err().to_string();
    assert!(
        nonsense.contains("\"Xyzzy\"") && !nonsense.contains("did you mean"),
        "{nonsense}"
    );
    assert!(k.check_class("").is_err());
    // A zone is not something to find, but is a side of a relation.
    assert!(k.check_class("Kitchen").is_err());
    k.check_object_or_zone("Kitchen").unwrap();
    k.check_object_or_zone("Bottle").unwrap();
    assert!(k.check_object_or_zone("bottle").is_err());
}
