//! The Visual Genome learner on a small fixture in Visual Genome's format
//! (tests/fixtures/vg), with the expected probabilities computed by hand.

use geosem_knowledge::visual_genome::{count, turtle, Synonyms, VgOptions};
use geosem_knowledge::{KnowledgeError, Relation, Statement};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/vg")
        .join(name)
}

fn learn(opts: VgOptions) -> Vec<Statement> {
    let syn = Synonyms::load(&fixture("synonyms.yaml")).unwrap();
    let counts = count(
        &fixture("objects.json"),
        &fixture("relationships.json"),
        &syn,
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    assert_eq!(counts.images, 4);
    assert_eq!(counts.objects, 13);
    // sky and the odd string are not mapped; "banana" (first of two names) is.
    assert_eq!(counts.mapped_objects, 11);
    counts.statements(&opts)
}

fn p(st: &[Statement], r: Relation, s: &str, o: &str) -> Option<f64> {
    st.iter()
        .find(|x| x.relation == r && x.subject == s && x.object == o)
        .map(|x| x.probability)
}

const ALL: VgOptions = VgOptions {
    min_images: 1,
    min_probability: 0.0,
};

#[test]
fn co_location_is_images_together_over_the_rarer_class() {
    let st = learn(ALL);
    // N(Cup) = 3 (images 1, 2 "coffee cup", 4), N(Bottle) = 3 (1, 3 "water bottle", 4),
    // N(Table) = 2 (1, 2), N(Chair) = 1 (2, name form "Chair").
    // N(Bottle, Cup) = 2 (1, 4): 2 / min(3, 3)
    assert_eq!(
        p(&st, Relation::CoLocatedWith, "Bottle", "Cup"),
        Some(0.667)
    );
    // N(Cup, Table) = 2: 2 / min(3, 2)
    assert_eq!(p(&st, Relation::CoLocatedWith, "Cup", "Table"), Some(1.0));
    // N(Bottle, Table) = 1 (image 1): 1 / min(3, 2)
    assert_eq!(
        p(&st, Relation::CoLocatedWith, "Bottle", "Table"),
        Some(0.5)
    );
    // Once per pair, subject < object.
    assert_eq!(p(&st, Relation::CoLocatedWith, "Cup", "Bottle"), None);
}

#[test]
fn on_top_of_counts_on_predicates_in_any_case_and_spacing() {
    let st = learn(ALL);
    // Cup ON table (1), coffee cup "on top of" table (2): 2 / N(Cup, Table) = 2
    assert_eq!(p(&st, Relation::LocatedOnTopOf, "Cup", "Table"), Some(1.0));
    // "sitting on" (1): 1 / 1
    assert_eq!(
        p(&st, Relation::LocatedOnTopOf, "Bottle", "Table"),
        Some(1.0)
    );
    // "Standing  On" (3): 1 / 1
    assert_eq!(
        p(&st, Relation::LocatedOnTopOf, "Bottle", "DiningTable"),
        Some(1.0)
    );
    // cup "on" bottle (4) but not "near": 1 / N(Bottle, Cup) = 2
    assert_eq!(p(&st, Relation::LocatedOnTopOf, "Cup", "Bottle"), Some(0.5));
    // "under" and "next to" are not on.
    assert_eq!(p(&st, Relation::LocatedOnTopOf, "Table", "Cup"), None);
    assert_eq!(p(&st, Relation::LocatedOnTopOf, "Chair", "Table"), None);
}

#[test]
fn occlusion_needs_a_much_larger_box_covering_the_smaller_one() {
    let st = learn(ALL);
    // Image 1: cup (100 px^2) inside table (20000): one event in 2 images together.
    assert_eq!(p(&st, Relation::OcclusionBy, "Cup", "Table"), Some(0.5));
    // Image 2: coffee cup inside chair (4000 px^2): 1 / 1.
    assert_eq!(p(&st, Relation::OcclusionBy, "Cup", "Chair"), Some(1.0));
    // Image 1: bottle (300) inside table: 1 / 1.
    assert_eq!(p(&st, Relation::OcclusionBy, "Bottle", "Table"), Some(1.0));
    // Never the larger by the smaller; image 4's cup and bottle do not overlap.
    assert_eq!(p(&st, Relation::OcclusionBy, "Table", "Cup"), None);
    assert_eq!(p(&st, Relation::OcclusionBy, "Cup", "Bottle"), None);
}

#[test]
fn thresholds_drop_rare_pairs_and_low_probabilities() {
    let st = learn(VgOptions {
        min_images: 2,
        min_probability: 0.6,
    });
    // Only pairs seen together in >= 2 images, with p >= 0.6.
    assert_eq!(
        p(&st, Relation::CoLocatedWith, "Bottle", "Cup"),
        Some(0.667)
    );
    assert_eq!(p(&st, Relation::CoLocatedWith, "Bottle", "Table"), None);
    assert_eq!(p(&st, Relation::OcclusionBy, "Cup", "Table"), None);
    assert!(st.iter().all(|s| s.probability >= 0.6));
}

#[test]
fn the_output_is_turtle_in_the_ontology_vocabulary_with_sources() {
    let syn = Synonyms::load(&fixture("synonyms.yaml")).unwrap();
    let counts = count(
        &fixture("objects.json"),
        &fixture("relationships.json"),
        &syn,
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap();
    let ttl = turtle(&counts, &ALL, "geosem learn visual-genome ...").unwrap();
    assert!(ttl.contains("Counted: 4 images, 13 objects (11 mapped"));
    let mut k = geosem_knowledge::Knowledge::empty().unwrap();
    k.load_turtle(Path::new("vg.ttl"), &ttl).unwrap();
    assert!(ttl.contains("gs:source \"visual genome frequency statistics (2 of 3 images)\""));
}

#[test]
fn a_malformed_image_names_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("objects.json");
    std::fs::write(&bad, "[\n{\"image_id\": 1, \"objects\": []},\n{\"image_id\": 2,\n \"objects\": [{\"names\": 7}]}\n]").unwrap();
    let syn = Synonyms::load(&fixture("synonyms.yaml")).unwrap();
    let e = count(
        &bad,
        &fixture("relationships.json"),
        &syn,
        &indicatif::ProgressBar::hidden(),
    )
    .unwrap_err();
    match e {
        KnowledgeError::JsonSyntax { location, .. } => {
            assert_eq!(location.file, bad);
            assert_eq!(location.line, Some(4));
        }
        other => panic!("{other}"),
    }
}

#[test]
fn the_shipped_synonym_file_maps_to_declared_classes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/visual-genome-synonyms.yaml");
    let syn = Synonyms::load(&path).unwrap();
    assert!(syn.len() > 50);
    assert_eq!(syn.class("coffee cup"), Some("Cup"));
    let core = include_str!("../../ontology/core.ttl");
    for name in [
        "cup",
        "mug",
        "bottle",
        "table",
        "chair",
        "tv",
        "laptop",
        "orange",
        "warning sign",
    ] {
        assert!(syn.class(name).is_some(), "{name} unmapped");
    }
    for class in syn.classes() {
        assert!(
            core.contains(&format!("gs:{class} a owl:Class")),
            "{class} undeclared in core.ttl"
        );
    }
}
