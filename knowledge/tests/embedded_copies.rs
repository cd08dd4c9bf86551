//! The embedded ontology against the files of the checkout: a run never
//! uses an old copy silently (issue 16).

use geosem_knowledge::{changed_on_disk, Knowledge};

#[test]
fn the_checkouts_ontology_is_the_embedded_one_and_every_file_is_embedded() {
    assert_eq!(Knowledge::embedded_ontology_changed(), Vec::<String>::new());
}

#[test]
fn an_edited_or_added_file_is_named_and_a_missing_directory_is_not_checked() {
    let root = tempfile::tempdir().unwrap();
    let embedded = [("kb/a.ttl", "a\n"), ("kb/b.ttl", "b\n")];
    assert!(changed_on_disk(root.path(), &embedded, "kb", "ttl").is_empty());
    std::fs::create_dir(root.path().join("kb")).unwrap();
    std::fs::write(root.path().join("kb/a.ttl"), "a\n").unwrap();
    std::fs::write(root.path().join("kb/b.ttl"), "b\n").unwrap();
    std::fs::write(root.path().join("kb/notes.md"), "not an ontology").unwrap();
    assert!(changed_on_disk(root.path(), &embedded, "kb", "ttl").is_empty());
    std::fs::write(root.path().join("kb/b.ttl"), "b edited\n").unwrap();
    std::fs::write(root.path().join("kb/c.ttl"), "c\n").unwrap();
    assert_eq!(
        changed_on_disk(root.path(), &embedded, "kb", "ttl"),
        vec!["kb/b.ttl".to_string(), "kb/c.ttl".to_string()]
    );
    std::fs::remove_file(root.path().join("kb/a.ttl")).unwrap();
    assert_eq!(
        changed_on_disk(root.path(), &embedded, "kb", "ttl")[0],
        "kb/a.ttl",
        "a file gone from the checkout differs too"
    );
}
