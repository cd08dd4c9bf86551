//! The learned file loses nothing (issue 12, item 2): concurrent savers are
//! serialised and merge, a failed save leaves no temporary file and says
//! "cannot write", temporary files of killed runs are cleaned, and counts are
//! checked when read, with file and line.

use geosem_knowledge::SCENES_QUERY;
use geosem_knowledge::{Knowledge, KnowledgeError, Relation};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Barrier};

fn prior() -> Knowledge {
    let mut k = Knowledge::empty().unwrap();
    k.load_turtle(
        Path::new("prior.ttl"),
        "@prefix gs: <https://geosem.dev/ontology#> .\n[] a gs:CoLocatedWith ; gs:subject gs:Cup ; gs:object gs:Bottle ; gs:probability 0.6e0 .\n",
    )
    .unwrap();
    k
}

fn scenes_in(path: &Path) -> f64 {
    let mut k = prior();
    assert!(k.load_learned(path).unwrap(), "no file {}", path.display());
    k.select(Path::new("t"), SCENES_QUERY)
        .unwrap()
        .get(0, "scenes")
        .and_then(|v| v.as_f64())
        .unwrap_or(0.0)
}

fn count_of(path: &Path, relation: Relation, s: &str, o: &str) -> f64 {
    let mut k = prior();
    k.load_learned(path).unwrap();
    k.blended(relation, s, o).unwrap().count
}

/// Two stores that loaded one file save to it at once, again and again
/// (as two `geosem run --learned F` would): every scene of both is in it.
/// Without the lock the two read-modify-writes interleave; without the
/// merge the last writer's graph replaces the other's.
#[test]
fn two_writers_saving_one_learned_file_at_once_keep_both_runs_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    // Something learned before either run.
    let mut first = prior();
    first.load_learned(&path).unwrap();
    first
        .update_relations(&[("Cup".into(), 1.0)], Some("Office"))
        .unwrap();
    first.save_learned(&path).unwrap();

    const ROUNDS: usize = 15;
    let barrier = Arc::new(Barrier::new(2));
    let writers: Vec<_> = [("Cup", "Kitchen"), ("Bottle", "Office")]
        .into_iter()
        .map(|(class, zone)| {
            let path = path.clone();
            let barrier = barrier.clone();
            std::thread::spawn(move || {
                let mut k = prior();
                k.load_learned(&path).unwrap();
                barrier.wait();
                for _ in 0..ROUNDS {
                    k.update_relations(
                        &[(class.to_string(), 0.5), ("Table".into(), 1.0)],
                        Some(zone),
                    )
                    .unwrap();
                    k.save_learned(&path).unwrap();
                }
            })
        })
        .collect();
    for w in writers {
        w.join().unwrap();
    }
    assert_eq!(scenes_in(&path), 1.0 + 2.0 * ROUNDS as f64);
    let table_cup = count_of(&path, Relation::CoLocatedWith, "Cup", "Table");
    let table_bottle = count_of(&path, Relation::CoLocatedWith, "Bottle", "Table");
    assert!(
        (table_cup - 0.5 * ROUNDS as f64).abs() < 1e-9,
        "{table_cup}"
    );
    assert!(
        (table_bottle - 0.5 * ROUNDS as f64).abs() < 1e-9,
        "{table_bottle}"
    );
    // The earlier run's evidence is still there.
    let cup_office = count_of(&path, Relation::LocatedAt, "Cup", "Office");
    assert!((cup_office - 1.0).abs() < 1e-9, "{cup_office}");
}

/// A lone writer's file is exactly its store: merging changes nothing then.
#[test]
fn a_lone_writer_saves_exactly_what_its_store_holds() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    let mut k = prior();
    k.load_learned(&path).unwrap();
    for i in 0..3 {
        k.update_relations(
            &[("Cup".into(), 0.3 + 0.1 * i as f32), ("Bottle".into(), 0.7)],
            Some("Office"),
        )
        .unwrap();
        let saved = k.save_learned(&path).unwrap();
        assert_eq!(saved.merged_scenes, 0.0);
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            k.learned_ntriples().unwrap()
        );
    }
}

/// The second writer is told how many scenes it merged.
#[test]
fn a_save_says_how_many_scenes_another_run_saved_meanwhile() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    let mut a = prior();
    let mut b = prior();
    a.load_learned(&path).unwrap();
    b.load_learned(&path).unwrap();
    for _ in 0..2 {
        a.update_relations(&[("Cup".into(), 1.0)], None).unwrap();
    }
    b.update_relations(&[("Bottle".into(), 1.0)], None).unwrap();
    assert_eq!(a.save_learned(&path).unwrap().merged_scenes, 0.0);
    assert_eq!(b.save_learned(&path).unwrap().merged_scenes, 2.0);
    assert_eq!(scenes_in(&path), 3.0);
}

fn temps(dir: &Path) -> Vec<PathBuf> {
    let mut t: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(".tmp."))
        .collect();
    t.sort();
    t
}

#[test]
fn a_failed_save_says_cannot_write_and_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    // A directory where the file should be: the rename over it fails.
    let path = dir.path().join("learned.nt");
    std::fs::create_dir(&path).unwrap();
    std::fs::write(path.join("keep"), b"x").unwrap();
    let mut k = prior();
    k.update_relations(&[("Cup".into(), 1.0)], None).unwrap();
    let e = k.save_learned(&path).unwrap_err();
    assert!(matches!(e, KnowledgeError::Write { .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.contains("cannot write") && !text.contains("cannot read"),
        "{text}"
    );
    assert!(text.contains("learned.nt"), "{text}");
    assert_eq!(temps(dir.path()), Vec::<PathBuf>::new());
}

#[test]
fn a_save_that_cannot_succeed_is_found_before_the_episode() {
    let dir = tempfile::tempdir().unwrap();
    // The learned file's directory is a file: nothing can be written there.
    let blocker = dir.path().join("not-a-dir");
    std::fs::write(&blocker, b"x").unwrap();
    let path = blocker.join("learned.nt");
    let k = prior();
    let e = k.check_learned_writable(&path).unwrap_err();
    assert!(e.to_string().contains("cannot write"), "{e}");
    // A good place passes and is left as it was (no file, no temporary).
    let good = dir.path().join("sub/learned.nt");
    k.check_learned_writable(&good).unwrap();
    assert!(!good.exists());
    assert_eq!(temps(&dir.path().join("sub")), Vec::<PathBuf>::new());
}

#[test]
fn temporary_files_of_killed_runs_are_removed_by_the_next_save() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    // PIDs above the kernel's limit (4194304) never run.
    let dead = dir.path().join(".learned.nt.tmp.4294967");
    std::fs::write(&dead, vec![0u8; 1000]).unwrap();
    // A live process (init), fresh: maybe a writer without the lock, spared.
    let live = dir.path().join(".learned.nt.tmp.1");
    std::fs::write(&live, b"x").unwrap();
    // A live PID but an hour old: stale all the same.
    let old = dir.path().join(".learned.nt.tmp.2");
    let f = std::fs::File::create(&old).unwrap();
    f.set_modified(std::time::SystemTime::now() - std::time::Duration::from_secs(3600))
        .unwrap();
    drop(f);
    // Another file's temporaries are not this save's business.
    let other = dir.path().join(".other.nt.tmp.4294967");
    std::fs::write(&other, b"x").unwrap();

    let mut k = prior();
    k.update_relations(&[("Cup".into(), 1.0)], None).unwrap();
    k.save_learned(&path).unwrap();
    assert!(!dead.exists() && !old.exists());
    assert!(other.exists());
    assert_eq!(live.exists(), Path::new("/proc/1").exists());
}

/// A saved file with one count line changed to `count`.
fn with_count(dir: &Path, node: &str, count: &str) -> (PathBuf, u64) {
    let path = dir.join("learned.nt");
    let mut k = prior();
    k.update_relations(
        &[("Cup".into(), 0.9), ("Bottle".into(), 0.5)],
        Some("Office"),
    )
    .unwrap();
    k.save_learned(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let needle =
        format!("<https://geosem.dev/learned/{node}> <https://geosem.dev/ontology#count> ");
    let mut line = 0;
    let changed: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if l.starts_with(&needle) {
                line = i as u64 + 1;
                format!("{needle}{count} .\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    assert!(line > 0, "no count of {node} in\n{text}");
    std::fs::write(&path, changed).unwrap();
    (path, line)
}

fn refused_at(path: &Path, line: u64) -> String {
    let mut k = prior();
    let before = k.store().len().unwrap();
    let e = k.load_learned(path).unwrap_err();
    match &e {
        KnowledgeError::Learned { location, .. } => {
            assert_eq!(location.file, path);
            assert_eq!(location.line, Some(line), "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        k.store().len().unwrap(),
        before,
        "loaded from a refused file"
    );
    let text = e.to_string();
    assert!(text.contains(&format!("learned.nt:{line}:")), "{text}");
    text
}

#[test]
fn a_count_that_is_not_a_finite_number_at_least_zero_is_refused_with_file_and_line() {
    let double = "<http://www.w3.org/2001/XMLSchema#double>";
    for (node, count) in [
        ("CoLocatedWith/Bottle/Cup", format!("\"NaN\"^^{double}")),
        ("LocatedAt/Cup/Office", format!("\"NaN\"^^{double}")),
        ("seen/Cup", format!("\"INF\"^^{double}")),
        ("zone/Office", format!("\"-1.0E0\"^^{double}")),
        ("LocatedAt/Cup/Office", format!("\"Unbound\"^^{double}")),
        ("scenes", "\"three\"".to_string()),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (path, line) = with_count(dir.path(), node, &count);
        let text = refused_at(&path, line);
        assert!(text.contains(node), "{text}");
    }
}

#[test]
fn counts_that_disagree_with_each_other_are_refused_with_file_and_line() {
    let double = "<http://www.w3.org/2001/XMLSchema#double>";
    // A pair seen together more often than one of its objects was seen.
    for node in [
        "CoLocatedWith/Bottle/Cup",
        "LocatedAt/Cup/Office",
        "seen/Bottle",
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (path, line) = with_count(dir.path(), node, &format!("\"5.0E0\"^^{double}"));
        let text = refused_at(&path, line);
        assert!(text.contains("inconsistent counts"), "{text}");
    }
}

#[test]
fn a_second_count_for_one_node_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("learned.nt");
    let mut k = prior();
    k.update_relations(&[("Cup".into(), 1.0)], None).unwrap();
    k.save_learned(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let count = text
        .lines()
        .find(|l| {
            l.starts_with("<https://geosem.dev/learned/scenes> <https://geosem.dev/ontology#count>")
        })
        .unwrap()
        .to_string();
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len();
    // Insert a second count (0.5) before the marker, with the marker fixed.
    let triples: usize = lines[n - 1]
        .trim_start_matches("# end of geosem learned graph: ")
        .trim_end_matches(" triples")
        .parse()
        .unwrap();
    let mut out: String = lines[..n - 1].iter().map(|l| format!("{l}\n")).collect();
    out.push_str(&count.replace("1.0E0", "0.5E0").replace("\"1\"", "\"0.5\""));
    out.push('\n');
    out.push_str(&format!(
        "# end of geosem learned graph: {} triples\n",
        triples + 1
    ));
    std::fs::write(&path, out).unwrap();
    let e = prior().load_learned(&path).unwrap_err();
    assert!(e.to_string().contains("a second count"), "{e}");
    assert!(e.to_string().contains(&format!("learned.nt:{}:", n)), "{e}");
}
