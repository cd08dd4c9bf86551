//! The compiled program: the text inside `ascent! { .. }`, and the by-name
//! access to every relation the engine's fixtures and knowledge queries
//! use (`RELATIONS`, `RULES`, `rows`, `push_rows`, `copy_rows`), and every
//! relation as values for the interpreter (`values`).
//!
//! The generated code names the helpers of the engine's `crate::policy`
//! module (`F`, `Sym`, `Text`, `fmt2`, `intern`, `FactFmt`, `FromValue`,
//! `RowError`, `div_i64`, `ToDl`), which the including module has in scope.

use crate::check::Relation;
use std::fmt::Write as _;

/// A rules file compiled.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// Every declared relation, in the order of the file.
    pub relations: Vec<Relation>,
    /// The rule names of the heads (`continue_*` for a name made from a
    /// template), sorted.
    pub rules: Vec<String>,
    /// Declarations and rules in ascent's syntax, in the order of the file.
    pub program: String,
}

impl Compiled {
    /// The `ascent!` invocation that defines `pub struct {name}`.
    pub fn ascent(&self, name: &str) -> String {
        format!(
            "ascent::ascent! {{\npub struct {name};\n{}\n}}\n",
            self.program
        )
    }

    /// `impl {name}`: the relations and rule names, and rows by relation name.
    pub fn accessors(&self, name: &str) -> String {
        let mut g = String::new();
        let _ = writeln!(g, "impl {name} {{");
        g.push_str("    /// Every relation of the rules with its arity.\n");
        g.push_str("    pub const RELATIONS: &'static [(&'static str, usize)] = &[\n");
        for r in &self.relations {
            let _ = writeln!(g, "        ({:?}, {}),", r.name, r.columns.len());
        }
        g.push_str("    ];\n\n");
        g.push_str("    /// The rule names of the `candidate` heads (`*`: any text).\n");
        g.push_str("    pub const RULES: &'static [&'static str] = &[\n");
        for name in &self.rules {
            let _ = writeln!(g, "        {name:?},");
        }
        g.push_str("    ];\n\n");
        self.tuples_accessor(
            &mut g,
            "    /// The tuples of a relation, each column formatted as text.\n",
            "rows",
            "String",
            "FactFmt::fact_fmt",
        );
        g.push('\n');
        g.push_str("    /// Add rows (from a SPARQL query or a fixture) to a relation.\n");
        g.push_str("    pub fn push_rows(&mut self, name: &str, rows: &[Vec<geosem_knowledge::Value>]) -> Result<(), RowError> {\n        match name {\n");
        for r in &self.relations {
            let arity = r.columns.len();
            let cols: Vec<String> = (0..arity)
                .map(|i| format!("FromValue::from_value(&row[{i}], {i})?"))
                .collect();
            let _ = writeln!(
                g,
                "            {:?} => {{ for row in rows {{ if row.len() != {arity} {{ return Err(RowError::Arity {{ expected: {arity}, found: row.len() }}); }} self.{}.push(({},)); }} Ok(()) }}",
                r.name,
                r.name,
                cols.join(", ")
            );
        }
        g.push_str(
            "            _ => Err(RowError::UnknownRelation(name.to_string())),\n        }\n    }\n\n",
        );
        g.push_str("    /// Append relation `name`'s tuples of `from` (rows converted once,\n    /// loaded into many programs); false for no such relation.\n");
        let _ = writeln!(
            g,
            "    pub fn copy_rows(&mut self, from: &{name}, name: &str) -> bool {{\n        match name {{"
        );
        for r in &self.relations {
            let _ = writeln!(
                g,
                "            {:?} => {{ self.{}.extend(from.{}.iter().cloned()); true }}",
                r.name, r.name, r.name
            );
        }
        g.push_str("            _ => false,\n        }\n    }\n\n");
        self.tuples_accessor(
            &mut g,
            "    /// The tuples of a relation as the interpreter's values\n    /// (geosem_dl::interp), in the order the program holds them.\n",
            "values",
            "geosem_dl::interp::Value",
            "ToDl::to_dl",
        );
        g.push_str("}\n");
        g
    }

    /// `pub fn {name}(&self, relation) -> Option<Vec<Vec<{ty}>>>`: each
    /// relation's tuples in the order the program holds them, every column
    /// through `conv`.
    fn tuples_accessor(&self, g: &mut String, doc: &str, name: &str, ty: &str, conv: &str) {
        g.push_str(doc);
        let _ = writeln!(
            g,
            "    pub fn {name}(&self, name: &str) -> Option<Vec<Vec<{ty}>>> {{\n        match name {{"
        );
        for r in &self.relations {
            let cols: Vec<String> = (0..r.columns.len())
                .map(|i| format!("{conv}(&t.{i})"))
                .collect();
            let _ = writeln!(
                g,
                "            {:?} => Some(self.{}.iter().map(|t| vec![{}]).collect()),",
                r.name,
                r.name,
                cols.join(", ")
            );
        }
        g.push_str("            _ => None,\n        }\n    }\n");
    }
}
