//! Object size is knowledge (ontology/sizes.ttl, rules/queries/object_size.rq):
//! every class a detector can report has one, so a distance is always
//! estimated from a size and never from a fallback.

use geosem_engine::Knowledge;
use geosem_engine::{
    BBox, Detection, Engine, EngineConfig, FreeSpace, Observation, Outcome, QuerySet,
};
use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Deserialize)]
struct PaletteFile {
    classes: BTreeMap<String, [u8; 3]>,
    #[serde(flatten)]
    _rest: BTreeMap<String, serde::de::IgnoredAny>,
}

fn palette_classes() -> Vec<String> {
    let p: PaletteFile =
        serde_saphyr::from_str(include_str!("../../models/classes/sim.yaml")).unwrap();
    p.classes.into_keys().collect()
}

fn coco_classes() -> Vec<String> {
    let m: BTreeMap<String, Option<String>> =
        serde_saphyr::from_str(include_str!("../../models/classes/coco.yaml")).unwrap();
    let mut out: Vec<String> = m.into_values().flatten().collect();
    out.sort();
    out.dedup();
    out
}

#[test]
fn every_class_the_sim_palette_or_the_coco_map_produces_has_a_size() {
    let engine = Engine::with_defaults("Cup").unwrap();
    let (palette, coco) = (palette_classes(), coco_classes());
    assert!(
        palette.len() > 40 && coco.len() > 20,
        "{palette:?} {coco:?}"
    );
    let missing: Vec<&String> = palette
        .iter()
        .chain(&coco)
        .filter(|c| engine.apparent_size(c).is_none())
        .collect();
    assert!(
        missing.is_empty(),
        "no typical size in ontology/sizes.ttl for {missing:?}"
    );
    for c in palette.iter().chain(&coco) {
        let [across, up] = engine.apparent_size(c).unwrap();
        assert!(
            across > 0.0 && up > 0.0 && across < 10.0 && up < 10.0,
            "{c}: {across} x {up}"
        );
    }
}

/// Every object class of the ontology without subclasses (what a detector
/// reports) has a size of its own or its superclass's; only the surfaces
/// that fill the view have none.
#[test]
fn every_leaf_object_class_of_the_ontology_has_a_size() {
    let k = Knowledge::embedded().unwrap();
    let engine = Engine::with_defaults("Cup").unwrap();
    let leaves = k
        .select(
            std::path::Path::new("leaves.rq"),
            "PREFIX gs: <https://geosem.dev/ontology#>
             PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>
             SELECT ?c WHERE { ?c rdfs:subClassOf+ gs:Object .
               FILTER NOT EXISTS { ?sub rdfs:subClassOf ?c } }",
        )
        .unwrap();
    let leaves: Vec<String> = leaves
        .rows
        .iter()
        .filter_map(|r| r.first().and_then(|v| v.as_str()).map(str::to_string))
        .collect();
    assert!(leaves.len() > 100, "{}", leaves.len());
    let missing: Vec<&String> = leaves
        .iter()
        .filter(|c| !["Wall", "Floor", "Ceiling"].contains(&c.as_str()))
        .filter(|c| engine.apparent_size(c).is_none())
        .collect();
    assert!(missing.is_empty(), "{missing:?}");
}

#[test]
fn every_size_statement_has_three_positive_dimensions_and_a_source() {
    let k = Knowledge::embedded().unwrap();
    let bad = k
        .select(
            std::path::Path::new("bad-sizes.rq"),
            "PREFIX gs: <https://geosem.dev/ontology#>
             SELECT ?st WHERE { ?st a gs:TypicalSize .
               OPTIONAL { ?st gs:width ?w } OPTIONAL { ?st gs:height ?h }
               OPTIONAL { ?st gs:depth ?d } OPTIONAL { ?st gs:source ?s }
               OPTIONAL { ?st gs:subject ?c }
               FILTER (!BOUND(?w) || !BOUND(?h) || !BOUND(?d) || !BOUND(?s) || !BOUND(?c)
                       || ?w <= 0 || ?h <= 0 || ?d <= 0 || ?w > 5 || ?h > 5 || ?d > 5) }",
        )
        .unwrap();
    assert!(
        bad.rows.is_empty(),
        "{} bad size statements",
        bad.rows.len()
    );
}

/// A class added under a sized class takes its size; its own statement
/// wins over the superclass's.
#[test]
fn a_subclass_takes_its_nearest_sized_superclass_size() {
    let mut k = Knowledge::embedded().unwrap();
    k.load_turtle(
        std::path::Path::new("extra.ttl"),
        "@prefix gs: <https://geosem.dev/ontology#> .
         @prefix owl: <http://www.w3.org/2002/07/owl#> .
         @prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
         gs:TeaCup a owl:Class ; rdfs:subClassOf gs:Cup .
         gs:ChinaTeaCup a owl:Class ; rdfs:subClassOf gs:TeaCup .",
    )
    .unwrap();
    let engine = Engine::new(
        EngineConfig::default(),
        k,
        QuerySet::embedded().unwrap(),
        "Cup",
    )
    .unwrap();
    let cup = engine.apparent_size("Cup").unwrap();
    assert_eq!(engine.apparent_size("ChinaTeaCup"), Some(cup));
    // Mug has a size of its own, not the Cup's.
    assert_ne!(engine.apparent_size("Mug"), Some(cup));
}

/// The engine used to stop at "0.00 m away" when the way to a target of no
/// known size (a keyboard) was blocked: now the keyboard's size says it is
/// 2.3 m off, and a blocked step does not end the episode.
#[test]
fn a_blocked_step_toward_a_far_keyboard_does_not_stop() {
    let mut engine = Engine::with_defaults("Keyboard").unwrap();
    let [across, _] = engine.apparent_size("Keyboard").unwrap();
    // 640 px wide, 70 degree camera: focal 457 px; a box for 2.34 m.
    let focal = 320.0 / (35f64.to_radians()).tan();
    let w = (focal * across / 2.34) as f32;
    let obs = Observation {
        time: 0.0,
        image_size: (640, 480),
        detections: vec![Detection {
            class: "Keyboard".into(),
            confidence: 0.9,
            bbox: BBox::new(320.0 - w / 2.0, 300.0, 320.0 + w / 2.0, 306.0),
        }],
        free_space: FreeSpace {
            per_area: vec![3.0, 0.2, 3.0],
        },
    };
    for outcome in [Outcome::Start, Outcome::Blocked] {
        let d = engine.decide(&obs, outcome).unwrap();
        assert!(
            !matches!(d.action, geosem_engine::Action::Stop(_)),
            "{outcome:?}: {d}"
        );
    }
}
