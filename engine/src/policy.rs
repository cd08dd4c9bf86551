//! The compiled policy: `rules/policy.dl` compiled into an ascent program by
//! `build.rs` (with geosem-dl), plus the value types and helpers the
//! generated program uses, and by-name access to every relation (for
//! fixtures and knowledge queries).

use geosem_knowledge::Value;
use std::cmp::Ordering;
use std::hash::{Hash, Hasher};

/// Symbols in rules: interned strings, so literals like `"forward"` match
/// and joins compare pointers' worth of data. The vocabulary (classes, zones,
/// areas, actions, rule names) is finite, so interning never grows unbounded.
pub(crate) type Sym = &'static str;
/// Free text in a relation (explanations).
pub(crate) type Text = String;

/// The interned copy of `s`.
pub(crate) fn intern(s: &str) -> Sym {
    use std::collections::HashSet;
    use std::sync::{Mutex, OnceLock};
    static POOL: OnceLock<Mutex<HashSet<&'static str>>> = OnceLock::new();
    let pool = POOL.get_or_init(|| Mutex::new(HashSet::new()));
    let mut pool = match pool.lock() {
        Ok(p) => p,
        Err(poisoned) => poisoned.into_inner(),
    };
    if let Some(found) = pool.get(s) {
        return found;
    }
    let leaked: &'static str = Box::leak(s.to_string().into_boxed_str());
    pool.insert(leaked);
    leaked
}

/// A float that can live in a Datalog relation: total order, equality and
/// hashing by value (`-0.0 == 0.0`; every NaN equal to every NaN).
#[derive(Debug, Clone, Copy, Default)]
pub struct F(pub f64);

impl F {
    fn key(self) -> u64 {
        if self.0 == 0.0 {
            0
        } else if self.0.is_nan() {
            u64::MAX
        } else {
            self.0.to_bits()
        }
    }
}
impl PartialEq for F {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}
impl Eq for F {}
impl Hash for F {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state)
    }
}
impl PartialOrd for F {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for F {
    fn cmp(&self, other: &Self) -> Ordering {
        if self == other {
            Ordering::Equal
        } else {
            self.0.total_cmp(&other.0)
        }
    }
}
impl std::ops::Add for F {
    type Output = F;
    fn add(self, o: F) -> F {
        F(self.0 + o.0)
    }
}
impl std::iter::Sum for F {
    fn sum<I: Iterator<Item = F>>(iter: I) -> F {
        F(iter.map(|f| f.0).sum())
    }
}

/// Two decimals, for explanations.
pub(crate) fn fmt2(f: F) -> String {
    if f.0.is_infinite() {
        "inf".into()
    } else {
        format!("{:.2}", f.0)
    }
}

/// Integer division in rules: a division by zero is 0, not a panic.
// Called by the generated program only while a rule divides integers.
#[allow(dead_code)]
pub(crate) fn div_i64(a: i64, b: i64) -> i64 {
    a.checked_div(b).unwrap_or(0)
}

/// How a column value is printed in fixtures and `rows`.
pub(crate) trait FactFmt {
    fn fact_fmt(&self) -> String;
}
impl FactFmt for String {
    fn fact_fmt(&self) -> String {
        self.clone()
    }
}
impl FactFmt for &'static str {
    fn fact_fmt(&self) -> String {
        self.to_string()
    }
}
impl FactFmt for F {
    fn fact_fmt(&self) -> String {
        if self.0.is_infinite() {
            "inf".into()
        } else {
            // Up to 3 decimals, trailing zeros cut: fixtures compare text.
            let s = format!("{:.3}", self.0);
            let s = s.trim_end_matches('0').trim_end_matches('.');
            if s == "-0" {
                "0".into()
            } else {
                s.to_string()
            }
        }
    }
}
impl FactFmt for i64 {
    fn fact_fmt(&self) -> String {
        self.to_string()
    }
}

/// A column value as the rules interpreter holds it (the inputs of
/// [`crate::facts::evaluate_interpreted`]).
pub(crate) trait ToDl {
    fn to_dl(&self) -> geosem_dl::interp::Value;
}
impl ToDl for String {
    fn to_dl(&self) -> geosem_dl::interp::Value {
        geosem_dl::interp::Value::str(self)
    }
}
impl ToDl for &'static str {
    fn to_dl(&self) -> geosem_dl::interp::Value {
        geosem_dl::interp::Value::str(self)
    }
}
impl ToDl for F {
    fn to_dl(&self) -> geosem_dl::interp::Value {
        geosem_dl::interp::Value::Float(self.0)
    }
}
impl ToDl for i64 {
    fn to_dl(&self) -> geosem_dl::interp::Value {
        geosem_dl::interp::Value::Number(*self)
    }
}

/// A row value could not fill a relation column.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum RowError {
    #[error("no relation `{0}` is declared in rules/policy.dl")]
    UnknownRelation(String),
    #[error("a row has {found} columns, the relation has {expected}")]
    Arity { expected: usize, found: usize },
    #[error("column {column}: expected {expected}, found {found:?}")]
    Type {
        column: usize,
        expected: &'static str,
        found: String,
    },
}

/// Conversion of a query or fixture value into a column type.
pub(crate) trait FromValue: Sized {
    fn from_value(v: &Value, column: usize) -> Result<Self, RowError>;
}
impl FromValue for String {
    fn from_value(v: &Value, column: usize) -> Result<Self, RowError> {
        match v {
            Value::Name(s) | Value::Text(s) => Ok(s.clone()),
            Value::Number(n) => Ok(n.to_string()),
            Value::Unbound => Err(RowError::Type {
                column,
                expected: "a name",
                found: "unbound".into(),
            }),
        }
    }
}
impl FromValue for &'static str {
    fn from_value(v: &Value, column: usize) -> Result<Self, RowError> {
        String::from_value(v, column).map(|s| intern(&s))
    }
}
impl FromValue for F {
    fn from_value(v: &Value, column: usize) -> Result<Self, RowError> {
        v.as_f64().map(F).ok_or_else(|| RowError::Type {
            column,
            expected: "a number",
            found: format!("{v:?}"),
        })
    }
}
impl FromValue for i64 {
    fn from_value(v: &Value, column: usize) -> Result<Self, RowError> {
        match v.as_f64() {
            Some(n) if n.fract() == 0.0 && n.abs() < 9.0e15 => Ok(n as i64),
            _ => Err(RowError::Type {
                column,
                expected: "an integer",
                found: format!("{v:?}"),
            }),
        }
    }
}

#[allow(clippy::all, unused, non_snake_case, non_camel_case_types)]
mod program {
    use super::{fmt2, intern, FactFmt, FromValue, RowError, Sym, Text, ToDl, F};
    use ascent::aggregators::{count, max, min, sum};
    include!(concat!(env!("OUT_DIR"), "/policy.rs"));
    include!(concat!(env!("OUT_DIR"), "/relations.rs"));
}

pub use program::PolicyProgram;

/// The rules file the policy was built from has changed on disk since:
/// the compiled rules are not the ones in the file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StaleRules {
    pub path: std::path::PathBuf,
    /// The first line (1-based) where the file and the built rules differ.
    pub line: usize,
}

impl std::fmt::Display for StaleRules {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}: the rules changed since this binary was built from them (this line is the first that differs); rebuild it (`cargo build`, with `--release` for a release binary) to run or test the rules in the file",
            self.path.display(),
            self.line
        )
    }
}

/// `Some` when the rules file this binary was built from is still there and
/// no longer holds the rules it was built from. A file that is gone (a
/// binary copied to a robot) or unreadable is not checked.
pub fn stale_rules() -> Option<StaleRules> {
    let (path, built) = program::BUILT_FROM;
    stale_against(std::path::Path::new(path), built)
}

/// Where the rules file this binary was built from was (its checkout's
/// rules/ folder holds the other files a run reads, such as params.yaml).
pub fn rules_built_from() -> &'static std::path::Path {
    std::path::Path::new(program::BUILT_FROM.0)
}

/// [`stale_rules`] for the file `path` against the text `built`.
pub(crate) fn stale_against(path: &std::path::Path, built: &str) -> Option<StaleRules> {
    let now = std::fs::read_to_string(path).ok()?;
    if now == built {
        return None;
    }
    let line = 1 + now
        .lines()
        .zip(built.lines())
        .take_while(|(a, b)| a == b)
        .count();
    Some(StaleRules {
        path: path.to_path_buf(),
        line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edited_rules_file_is_stale_at_its_first_changed_line_and_the_built_one_is_not() {
        let dir = std::env::temp_dir().join(format!("geosem-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("policy.dl");
        let built = "relation a(i64);\nrelation b(i64);\nb(1);\n";
        std::fs::write(&path, built).unwrap();
        assert_eq!(stale_against(&path, built), None);
        std::fs::write(&path, "relation a(i64);\nrelation b(i64);\nb(2);\n").unwrap();
        let stale = stale_against(&path, built).expect("edited");
        assert_eq!(stale.line, 3);
        assert!(
            stale.to_string().contains("policy.dl:3: the rules changed"),
            "{stale}"
        );
        std::fs::write(&path, "relation a(i64);\nrelation b(i64);\nb(1);\nb(3);\n").unwrap();
        assert_eq!(stale_against(&path, built).map(|s| s.line), Some(4));
        std::fs::remove_file(&path).unwrap();
        assert_eq!(
            stale_against(&path, built),
            None,
            "a file that is gone is not checked"
        );
        let _ = std::fs::remove_dir(&dir);
    }

    #[test]
    fn the_rules_this_binary_was_built_from_are_not_stale() {
        assert_eq!(stale_rules(), None);
    }
}
