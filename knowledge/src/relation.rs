//! The four relations of the paper (section IV.A) as Rust values, and a
//! Turtle writer for statements in the vocabulary of `ontology/README.md`:
//! one blank node per statement, typed by the relation, with `gs:subject`,
//! `gs:object`, `gs:probability` (xsd:double) and `gs:source`.

use crate::error::KnowledgeError;
use std::fmt::Write as _;

/// A relation between two classes, with a probability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Relation {
    /// P(object class is found in a zone class).
    LocatedAt,
    /// Symmetric: P(the two object classes are found together).
    CoLocatedWith,
    /// P(subject stands on top of object).
    LocatedOnTopOf,
    /// P(subject is hidden by object).
    OcclusionBy,
}

impl Relation {
    pub const ALL: [Relation; 4] = [
        Relation::LocatedAt,
        Relation::CoLocatedWith,
        Relation::LocatedOnTopOf,
        Relation::OcclusionBy,
    ];

    /// The local name of the relation class (`CoLocatedWith`).
    pub fn local_name(self) -> &'static str {
        match self {
            Relation::LocatedAt => "LocatedAt",
            Relation::CoLocatedWith => "CoLocatedWith",
            Relation::LocatedOnTopOf => "LocatedOnTopOf",
            Relation::OcclusionBy => "OcclusionBy",
        }
    }

    /// Parse a local name, case-insensitively (`coLocatedWith`, `CoLocatedWith`).
    pub fn from_name(name: &str) -> Option<Relation> {
        Relation::ALL
            .into_iter()
            .find(|r| r.local_name().eq_ignore_ascii_case(name))
    }

    /// Whether (a, b) and (b, a) mean the same statement.
    pub fn is_symmetric(self) -> bool {
        self == Relation::CoLocatedWith
    }
}

impl std::fmt::Display for Relation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.local_name())
    }
}

/// One relation statement between two classes (local names in `gs:`).
#[derive(Debug, Clone, PartialEq)]
pub struct Statement {
    pub relation: Relation,
    pub subject: String,
    pub object: String,
    pub probability: f64,
    pub source: String,
}

/// Whether `name` can be written as `gs:name` in Turtle and is a class-like
/// local name: an ASCII letter, then letters, digits or `_`.
pub(crate) fn is_class_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// `Ok(name)` if it is a valid class name, else a typed error.
pub(crate) fn check_class_name(name: &str) -> Result<&str, KnowledgeError> {
    if is_class_name(name) {
        Ok(name)
    } else {
        Err(KnowledgeError::Name {
            name: name.to_string(),
        })
    }
}

/// A probability as a Turtle xsd:double literal with 3 decimals (`0.800e0`).
pub(crate) fn double_literal(p: f64) -> String {
    format!("{p:.3}e0")
}

/// Escape a string for a Turtle `"..."` literal.
pub(crate) fn escape_literal(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c => out.push(c),
        }
    }
    out
}

/// Turtle for `statements`, after a header of `#` comment lines (each line
/// of `header` becomes a comment). Statements are grouped by relation, in
/// the order given. Every name must pass [`is_class_name`].
pub(crate) fn to_turtle(header: &str, statements: &[Statement]) -> Result<String, KnowledgeError> {
    let mut out = String::new();
    for line in header.lines() {
        if line.is_empty() {
            out.push_str("#\n");
        } else {
            let _ = writeln!(out, "# {line}");
        }
    }
    out.push_str("@prefix gs:  <https://geosem.dev/ontology#> .\n");
    out.push_str("@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n");
    for relation in Relation::ALL {
        let mut first = true;
        for s in statements.iter().filter(|s| s.relation == relation) {
            if first {
                let _ = write!(out, "\n# {relation}\n");
                first = false;
            }
            check_class_name(&s.subject)?;
            check_class_name(&s.object)?;
            let _ = writeln!(
                out,
                "[] a gs:{relation} ; gs:subject gs:{} ; gs:object gs:{} ; gs:probability {} ; gs:source \"{}\" .",
                s.subject,
                s.object,
                double_literal(s.probability),
                escape_literal(&s.source)
            );
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_names_reject_what_turtle_cannot_prefix() {
        assert!(is_class_name("DiningTable"));
        assert!(is_class_name("TVStand"));
        assert!(!is_class_name("dining table"));
        assert!(!is_class_name("1Cup"));
        assert!(!is_class_name(""));
    }

    #[test]
    fn turtle_output_parses_and_keeps_probabilities() {
        let st = vec![Statement {
            relation: Relation::CoLocatedWith,
            subject: "Cup".into(),
            object: "Bottle".into(),
            probability: 0.62,
            source: "test \"quoted\"".into(),
        }];
        let ttl = to_turtle("a header\n\nsecond line", &st).unwrap();
        let mut k = crate::Knowledge::empty().unwrap();
        k.load_turtle(std::path::Path::new("t.ttl"), &ttl).unwrap();
        assert_eq!(k.store().len().unwrap(), 5);
        assert!(ttl.contains("0.620e0"));
    }

    #[test]
    fn turtle_output_refuses_invalid_class_names() {
        let st = vec![Statement {
            relation: Relation::LocatedAt,
            subject: "coffee cup".into(),
            object: "Kitchen".into(),
            probability: 0.5,
            source: "x".into(),
        }];
        assert!(matches!(
            to_turtle("", &st),
            Err(KnowledgeError::Name { .. })
        ));
    }
}
