//! Is a name a class the knowledge knows? Checked before a robot moves (a
//! target of `geosem run`, a suite episode, a ROS goal, a rule fixture), so
//! a misspelt class is an error with the nearest known names, not an
//! episode spent looking for nothing.
//!
//! Suggestions: a case-insensitive match first (`cup` -> `Cup`), then names
//! within a small edit distance (Levenshtein, case-insensitive), nearest
//! first.

use crate::error::KnowledgeError;
use std::collections::HashSet;

/// At most this many names are suggested.
pub const MAX_SUGGESTIONS: usize = 3;

/// `Ok` when `name` is in `known` ([`crate::Knowledge::check_class`] and
/// [`crate::Knowledge::check_object_or_zone`] check the knowledge's classes); else the error, with suggestions from
/// `known`. `what` says what kind of name was expected ("object class").
pub fn check_in(name: &str, known: &HashSet<String>, what: &str) -> Result<(), KnowledgeError> {
    if known.contains(name) {
        return Ok(());
    }
    Err(KnowledgeError::UnknownClass {
        name: name.to_string(),
        what: what.to_string(),
        suggestions: suggest(name, known),
    })
}

/// The names of `known` nearest to `name`, nearest first (at most
/// [`MAX_SUGGESTIONS`]): every case-insensitive match, else every name within
/// an edit distance of a third of the name's length (at least 1, at most 3).
pub fn suggest<'a>(name: &str, known: impl IntoIterator<Item = &'a String>) -> Vec<String> {
    let lower = name.to_lowercase();
    if lower.is_empty() {
        return Vec::new();
    }
    let limit = (lower.chars().count() / 3).clamp(1, 3);
    let mut near: Vec<(usize, &String)> = known
        .into_iter()
        .filter_map(|k| {
            let d = edit_distance(&lower, &k.to_lowercase());
            (d <= limit).then_some((d, k))
        })
        .collect();
    near.sort();
    // Only the right case when there is one: `bottle` is Bottle, not Kettle.
    if near.first().is_some_and(|(d, _)| *d == 0) {
        near.retain(|(d, _)| *d == 0);
    }
    near.into_iter()
        .take(MAX_SUGGESTIONS)
        .map(|(_, k)| k.clone())
        .collect()
}

/// Levenshtein distance over chars.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = if ca == *cb {
                diagonal
            } else {
                1 + diagonal.min(above).min(row[j])
            };
            diagonal = above;
        }
    }
    row[b.len()]
}

/// The message of [`KnowledgeError::UnknownClass`].
pub(crate) fn unknown_class_message(name: &str, what: &str, suggestions: &[String]) -> String {
    let mut m = if name.is_empty() {
        format!("an empty name is not an {what}")
    } else {
        format!("{name:?} is not an {what} of the knowledge")
    };
    match suggestions {
        [] => {}
        [one] => m.push_str(&format!(" (did you mean {one}?)")),
        many => m.push_str(&format!(" (did you mean one of {}?)", many.join(", "))),
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn known(names: &[&str]) -> HashSet<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_edit_distance_counts_insertions_deletions_and_substitutions() {
        assert_eq!(edit_distance("cup", "cup"), 0);
        assert_eq!(edit_distance("cup", "cups"), 1);
        assert_eq!(edit_distance("cup", "cap"), 1);
        assert_eq!(edit_distance("bottle", "botle"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn a_wrongly_cased_class_suggests_the_right_case_first() {
        let k = known(&["Cup", "Cap", "Bottle", "Kettle"]);
        assert_eq!(suggest("cup", &k), vec!["Cup".to_string()]);
        assert_eq!(suggest("bottle", &k), vec!["Bottle".to_string()]);
        // No case match: the near ones, nearest first.
        assert_eq!(
            suggest("Cop", &k),
            vec!["Cap".to_string(), "Cup".to_string()]
        );
    }

    #[test]
    fn a_misspelt_class_suggests_the_nearest_names_and_nothing_far() {
        let k = known(&["Bottle", "Cup", "Laptop"]);
        assert_eq!(suggest("Botle", &k), vec!["Bottle".to_string()]);
        assert!(suggest("Xyzzy", &k).is_empty());
        assert!(suggest("", &k).is_empty());
    }

    #[test]
    fn an_unknown_class_error_names_the_class_and_the_suggestion() {
        let k = known(&["Cup"]);
        let e = check_in("cup", &k, "object class").unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("\"cup\"") && m.contains("did you mean Cup?"),
            "{m}"
        );
        assert!(check_in("Cup", &k, "object class").is_ok());
        let empty = check_in("", &k, "object class").unwrap_err().to_string();
        assert!(empty.contains("empty"), "{empty}");
    }
}
