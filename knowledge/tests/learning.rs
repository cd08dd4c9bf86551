//! Online learning: evidence in the learned graph, the documented blend,
//! durable saves that survive a kill mid-write, located errors on damage.

use geosem_knowledge::{blend, PRIOR_WEIGHT};
use geosem_knowledge::{Knowledge, KnowledgeError, Relation};
use std::path::Path;

const PRIOR: &str = r#"
@prefix gs: <https://geosem.dev/ontology#> .
[] a gs:CoLocatedWith ; gs:subject gs:Cup ; gs:object gs:Bottle ; gs:probability 0.6e0 ; gs:source "test" .
[] a gs:CoLocatedWith ; gs:subject gs:Bottle ; gs:object gs:Cup ; gs:probability 0.4e0 ; gs:source "test, lower" .
[] a gs:LocatedAt ; gs:subject gs:Cup ; gs:object gs:Office ; gs:probability 0.5e0 ; gs:source "test" .
[] a gs:LocatedOnTopOf ; gs:subject gs:Cup ; gs:object gs:Table ; gs:probability 0.85e0 ; gs:source "test" .
"#;

fn prior() -> Knowledge {
    let mut k = Knowledge::empty().unwrap();
    k.load_turtle(Path::new("prior.ttl"), PRIOR).unwrap();
    k
}

fn scenes(k: &mut Knowledge) {
    k.update_relations(
        &[("Cup".into(), 1.0), ("Bottle".into(), 0.5)],
        Some("Office"),
    )
    .unwrap();
    // The same class twice in a scene counts once, with its best confidence.
    k.update_relations(&[("Cup".into(), 0.8), ("Cup".into(), 0.3)], Some("Office"))
        .unwrap();
    k.update_relations(&[("Bottle".into(), 1.0)], None).unwrap();
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn co_location_blends_prior_and_confidence_weighted_evidence() {
    let mut k = prior();
    scenes(&mut k);
    // s_Cup = 1.0 + 0.8 = 1.8, s_Bottle = 0.5 + 1.0 = 1.5, k = min(1.0, 0.5) = 0.5,
    // n = k = 0.5 (only scenes with both count), prior = max(0.6, 0.4) = 0.6:
    // p = (10 * 0.6 + 0.5) / (10 + 0.5) = 6.5 / 10.5
    let b = k.blended(Relation::CoLocatedWith, "Cup", "Bottle").unwrap();
    assert!(close(b.prior, 0.6), "{b:?}");
    assert!(close(b.count, 0.5) && close(b.trials, 0.5), "{b:?}");
    assert!(close(b.probability, 6.5 / 10.5), "{b:?}");
    // Symmetric: the other direction reads the same.
    let r = k.blended(Relation::CoLocatedWith, "Bottle", "Cup").unwrap();
    assert!(close(r.probability, b.probability), "{r:?}");
    assert!(close(blend(0.6, 0.5, 0.5), 6.5 / 10.5));
    assert_eq!(PRIOR_WEIGHT, 10.0);
}

#[test]
fn located_at_learns_from_scenes_in_the_believed_zone() {
    let mut k = prior();
    scenes(&mut k);
    // Two scenes in Office, Cup seen with 1.0 and 0.8: k = n = 1.8,
    // p = (10*0.5 + 1.8) / (10 + 1.8)
    let b = k.blended(Relation::LocatedAt, "Cup", "Office").unwrap();
    assert!(close(b.probability, 6.8 / 11.8), "{b:?}");
    // No prior: p = 0.5 / 10.5.
    let b = k.blended(Relation::LocatedAt, "Bottle", "Office").unwrap();
    assert!(
        close(b.prior, 0.0) && close(b.probability, 0.5 / 10.5),
        "{b:?}"
    );
    // Not learned online: the prior.
    let b = k.blended(Relation::LocatedOnTopOf, "Cup", "Table").unwrap();
    assert!(close(b.probability, 0.85), "{b:?}");
}

#[test]
fn seeing_one_object_without_the_other_does_not_lower_their_relations() {
    // A narrow view that shows the cup alone, or an office without the cup,
    // says nothing about what is next to it: regression for the blend that
    // counted such scenes against the relation (issue 7).
    let mut k = prior();
    let before = k.blended(Relation::CoLocatedWith, "Cup", "Bottle").unwrap();
    let at_before = k.blended(Relation::LocatedAt, "Cup", "Office").unwrap();
    for _ in 0..20 {
        k.update_relations(&[("Cup".into(), 1.0)], None).unwrap();
        k.update_relations(&[("Bottle".into(), 1.0)], Some("Office"))
            .unwrap();
    }
    let after = k.blended(Relation::CoLocatedWith, "Cup", "Bottle").unwrap();
    let at_after = k.blended(Relation::LocatedAt, "Cup", "Office").unwrap();
    assert!(close(after.probability, before.probability), "{after:?}");
    assert!(
        close(at_after.probability, at_before.probability),
        "{at_after:?}"
    );
    // Seen together, the belief rises.
    k.update_relations(&[("Cup".into(), 1.0), ("Bottle".into(), 1.0)], None)
        .unwrap();
    let together = k.blended(Relation::CoLocatedWith, "Cup", "Bottle").unwrap();
    assert!(together.probability > before.probability, "{together:?}");
}

#[test]
fn learning_never_touches_the_prior_and_reset_drops_only_evidence() {
    let mut k = prior();
    let before = k.store().len().unwrap();
    scenes(&mut k);
    assert!(k.store().len().unwrap() > before);
    k.reset_learned().unwrap();
    assert_eq!(k.store().len().unwrap(), before);
    let b = k.blended(Relation::CoLocatedWith, "Cup", "Bottle").unwrap();
    assert!(close(b.probability, 0.6));
}

#[test]
fn a_bad_class_name_records_nothing() {
    let mut k = prior();
    let before = k.store().len().unwrap();
    let e = k.update_relations(
        &[("Cup".into(), 1.0), ("coffee cup".into(), 1.0)],
        Some("Office"),
    );
    assert!(matches!(e, Err(KnowledgeError::Name { .. })));
    assert_eq!(k.store().len().unwrap(), before);
}

#[test]
fn saved_learning_survives_a_restart() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    let mut k = prior();
    scenes(&mut k);
    k.save_learned(&path).unwrap();
    let expected = k.blended(Relation::CoLocatedWith, "Cup", "Bottle").unwrap();

    let mut restarted = prior();
    assert!(restarted.load_learned(&path).unwrap());
    assert_eq!(
        restarted
            .blended(Relation::CoLocatedWith, "Cup", "Bottle")
            .unwrap(),
        expected
    );
    // No file yet: nothing learned, no error.
    assert!(!prior().load_learned(&dir.path().join("none.nt")).unwrap());
}

#[test]
fn a_truncated_learned_file_gives_a_located_error_and_loads_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    let mut k = prior();
    scenes(&mut k);
    k.save_learned(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let lines = text.lines().count() as u64;

    // Cut at a line boundary: every line parses, only the end marker is missing.
    let cut: String = text.lines().take(5).map(|l| format!("{l}\n")).collect();
    std::fs::write(&path, &cut).unwrap();
    let mut fresh = prior();
    let before = fresh.store().len().unwrap();
    match fresh.load_learned(&path) {
        Err(KnowledgeError::Learned { location, message }) => {
            assert_eq!(location.file, path);
            assert_eq!(location.line, Some(5), "{message}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(fresh.store().len().unwrap(), before);

    // Cut mid-line.
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let e = fresh.load_learned(&path).unwrap_err();
    assert!(matches!(e, KnowledgeError::Learned { .. }), "{e}");
    assert!(e.to_string().contains("--ignore-learned"), "{e}");

    // Garbage inside: the N-Triples error names the line.
    let broken = text.replacen("<https://geosem.dev/learned/", "<broken iri ", 1);
    std::fs::write(&path, broken).unwrap();
    match fresh.load_learned(&path).unwrap_err() {
        KnowledgeError::Learned { location, .. } => {
            let l = location.line.unwrap();
            assert!(l >= 3 && l < lines, "{l}")
        }
        other => panic!("{other}"),
    }
}

const CHILD: &str = "GEOSEM_TEST_SAVE_LOOP";

/// Child side of the kill test: save two different learned graphs in turn,
/// forever, until killed.
#[test]
fn child_saves_in_a_loop_when_asked() {
    let Some(path) = std::env::var_os(CHILD) else {
        return;
    };
    let path = std::path::PathBuf::from(path);
    let mut small = prior();
    small
        .update_relations(&[("Cup".into(), 1.0)], None)
        .unwrap();
    let mut large = prior();
    for i in 0..200 {
        large
            .update_relations(
                &[(format!("Thing{i}"), 1.0), ("Cup".into(), 0.5)],
                Some("Office"),
            )
            .unwrap();
    }
    small.save_learned(&path).unwrap();
    std::fs::write(path.with_extension("ready"), b"1").unwrap();
    loop {
        large.save_learned(&path).unwrap();
        small.save_learned(&path).unwrap();
    }
}

#[test]
fn a_kill_mid_save_leaves_the_old_or_the_new_complete_graph() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    let exe = std::env::current_exe().unwrap();
    let mut small = prior();
    small
        .update_relations(&[("Cup".into(), 1.0)], None)
        .unwrap();
    let small_text = small.learned_ntriples().unwrap();
    for round in 0..5u64 {
        let _ = std::fs::remove_file(path.with_extension("ready"));
        let mut child = std::process::Command::new(&exe)
            .args([
                "--exact",
                "child_saves_in_a_loop_when_asked",
                "--nocapture",
                "--test-threads=1",
            ])
            .env(CHILD, &path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        while !path.with_extension("ready").exists() {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        // Let it get into the save loop, at a different point each round.
        std::thread::sleep(std::time::Duration::from_millis(20 + 13 * round));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();

        let mut k = prior();
        assert!(k.load_learned(&path).unwrap(), "round {round}: no file");
        let text = std::fs::read_to_string(&path).unwrap();
        let scenes = k
            .select(Path::new("t"), geosem_knowledge::SCENES_QUERY)
            .unwrap();
        let n = scenes.get(0, "scenes").and_then(|v| v.as_f64());
        if text == small_text {
            assert_eq!(n, Some(1.0));
        } else {
            assert_eq!(n, Some(200.0), "round {round}: neither graph");
        }
    }
}

#[test]
fn the_blend_query_file_runs_with_bound_variables_like_the_engine_binds_them() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("queries/blended_relations.rq");
    let q = geosem_knowledge::QueryFile::load(&path).unwrap();
    assert_eq!(
        q.variables,
        [
            "relation",
            "subject",
            "object",
            "probability",
            "prior",
            "count",
            "trials"
        ]
    );
    let mut k = prior();
    scenes(&mut k);
    let rows = q
        .run(&k, &[("subject", "Cup"), ("relation", "CoLocatedWith")])
        .unwrap();
    assert_eq!(rows.len(), 1, "{rows:?}");
    assert_eq!(rows[0][2].as_str(), Some("Bottle"));
    assert!(close(rows[0][3].as_f64().unwrap(), 6.5 / 10.5));
}

#[test]
fn explain_shows_prior_sources_evidence_and_final_probability() {
    let mut k = Knowledge::embedded().unwrap();
    for _ in 0..3 {
        k.update_relations(
            &[("Cup".into(), 0.9), ("Bottle".into(), 0.9)],
            Some("Office"),
        )
        .unwrap();
    }
    let e = k.explain("Bottle", "Cup").unwrap();
    assert_eq!(e.scenes, 3.0);
    assert!(
        e.priors.iter().any(|p| p.source.contains("Banerjee")),
        "{e:?}"
    );
    let co = e
        .blends
        .iter()
        .find(|b| b.relation == Relation::CoLocatedWith)
        .unwrap();
    // prior 0.85 (office), k = 2.7, n = 2.7 + 2.7 - 2.7: p = (8.5 + 2.7) / 12.7
    assert!(close(co.probability, 11.2 / 12.7), "{co:?}");
    let text = e.to_text("Bottle", "Cup");
    assert!(
        text.contains("k = 2.70") && text.contains("hand-written"),
        "{text}"
    );
}

#[test]
fn compaction_keeps_what_was_learned_and_every_clone_sees_later_learning() {
    let mut k = prior();
    let mut other = k.clone();
    // A handle taken now reads the store as it is until it is replaced.
    let handle = k.store();
    // Enough scenes to cross the automatic compaction at least once.
    let n = geosem_knowledge::COMPACT_EVERY + 10;
    for _ in 0..n {
        k.update_relations(&[("Cup".into(), 1.0)], Some("Office"))
            .unwrap();
    }
    let b = other.blended(Relation::LocatedAt, "Cup", "Office").unwrap();
    assert!(
        close(b.count, n as f64) && close(b.trials, n as f64),
        "{b:?}"
    );
    // The store was swapped: the old handle misses what is learned now.
    k.update_relations(&[("Bottle".into(), 1.0)], None).unwrap();
    assert!(
        handle.len().unwrap() < k.store().len().unwrap(),
        "no compaction after {n} updates"
    );
    let (len, learned) = (k.store().len().unwrap(), k.learned_ntriples().unwrap());
    k.compact().unwrap();
    assert_eq!(k.store().len().unwrap(), len);
    assert_eq!(k.learned_ntriples().unwrap(), learned);
    // Learning through the other clone lands in the store both read.
    other
        .update_relations(&[("Cup".into(), 1.0)], Some("Office"))
        .unwrap();
    let b = k.blended(Relation::LocatedAt, "Cup", "Office").unwrap();
    assert!(close(b.count, n as f64 + 1.0), "{b:?}");
}

#[test]
fn a_batch_of_scenes_records_what_the_scenes_one_by_one_record() {
    let scenes: Vec<geosem_knowledge::SceneEvidence> = vec![
        (
            vec![("Cup".into(), 1.0), ("Bottle".into(), 0.5)],
            Some("Office".into()),
        ),
        (vec![("Cup".into(), 0.8)], Some("Office".into())),
        (vec![("Bottle".into(), 1.0)], None),
    ];
    let mut one_by_one = prior();
    for (objects, zone) in &scenes {
        one_by_one
            .update_relations(objects, zone.as_deref())
            .unwrap();
    }
    let mut batched = prior();
    batched.update_relations_batch(&scenes).unwrap();
    assert_eq!(
        batched.learned_ntriples().unwrap(),
        one_by_one.learned_ntriples().unwrap()
    );
}
