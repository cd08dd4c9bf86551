//! Wraps rules/policy.dl into an `ascent!` program. The rules file's text
//! starts on line 1 of the generated file, so compiler errors point at the
//! same line numbers as rules/policy.dl. Also generates, from the `relation`
//! declarations, the by-name access the fixture runner and the knowledge
//! queries use (`rows`, `push_rows`, `copy_rows`).

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let manifest =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let rules_path = std::env::var("GEOSEM_POLICY")
        .map(PathBuf::from)
        .unwrap_or_else(|_| manifest.join("../rules/policy.dl"));
    println!("cargo:rerun-if-changed={}", rules_path.display());
    println!("cargo:rerun-if-env-changed=GEOSEM_POLICY");
    let rules = match std::fs::read_to_string(&rules_path) {
        Ok(r) => r,
        Err(e) => fail(&format!(
            "{}: cannot read the policy: {e}",
            rules_path.display()
        )),
    };
    let relations = match parse_relations(&rules) {
        Ok(r) => r,
        Err((line, msg)) => fail(&format!("{}:{line}: {msg}", rules_path.display())),
    };
    if let Err((line, msg)) = lint(&rules) {
        fail(&format!("{}:{line}: {msg}", rules_path.display()));
    }
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let program = format!("ascent::ascent! {{ pub struct PolicyProgram; {rules}\n}}\n");
    write(&out.join("policy.rs"), &program);

    let mut gen = String::new();
    gen.push_str("impl PolicyProgram {\n");
    gen.push_str("    /// Every relation of rules/policy.dl with its arity.\n");
    gen.push_str("    pub const RELATIONS: &'static [(&'static str, usize)] = &[\n");
    for (name, arity, _) in &relations {
        let _ = writeln!(gen, "        ({name:?}, {arity}),");
    }
    gen.push_str("    ];\n\n");
    gen.push_str("    /// The rule names of the `candidate` heads (`*`: any text).\n");
    gen.push_str("    pub const RULES: &'static [&'static str] = &[\n");
    for name in parse_rule_names(&rules) {
        let _ = writeln!(gen, "        {name:?},");
    }
    gen.push_str("    ];\n\n");
    gen.push_str("    /// The tuples of a relation, each column formatted as text.\n");
    gen.push_str(
        "    pub fn rows(&self, name: &str) -> Option<Vec<Vec<String>>> {\n        match name {\n",
    );
    for (name, arity, _) in &relations {
        let cols: Vec<String> = (0..*arity)
            .map(|i| format!("crate::policy::FactFmt::fact_fmt(&t.{i})"))
            .collect();
        let _ = writeln!(
            gen,
            "            {name:?} => Some(self.{name}.iter().map(|t| vec![{}]).collect()),",
            cols.join(", ")
        );
    }
    gen.push_str("            _ => None,\n        }\n    }\n\n");
    gen.push_str("    /// Add rows (from a SPARQL query or a fixture) to a relation.\n");
    gen.push_str("    pub fn push_rows(&mut self, name: &str, rows: &[Vec<geosem_knowledge::Value>]) -> Result<(), crate::policy::RowError> {\n        match name {\n");
    for (name, arity, _) in &relations {
        let cols: Vec<String> = (0..*arity)
            .map(|i| format!("crate::policy::FromValue::from_value(&row[{i}], {i})?"))
            .collect();
        let _ = writeln!(
            gen,
            "            {name:?} => {{ for row in rows {{ if row.len() != {arity} {{ return Err(crate::policy::RowError::Arity {{ expected: {arity}, found: row.len() }}); }} self.{name}.push(({},)); }} Ok(()) }}",
            cols.join(", ")
        );
    }
    gen.push_str("            _ => Err(crate::policy::RowError::UnknownRelation(name.to_string())),\n        }\n    }\n\n");
    gen.push_str("    /// Append relation `name`'s tuples of `from` (rows converted once,\n    /// loaded into many programs); false for no such relation.\n");
    gen.push_str("    pub fn copy_rows(&mut self, from: &PolicyProgram, name: &str) -> bool {\n        match name {\n");
    for (name, _, _) in &relations {
        let _ = writeln!(
            gen,
            "            {name:?} => {{ self.{name}.extend(from.{name}.iter().cloned()); true }}"
        );
    }
    gen.push_str("            _ => false,\n        }\n    }\n}\n");
    // The rules this binary was built from, to tell an edited file from them
    // at run time (crate::policy::stale_rules).
    let source = rules_path.canonicalize().unwrap_or(rules_path.clone());
    let _ = writeln!(
        gen,
        "/// The rules file this program was built from, and its text.\npub const BUILT_FROM: (&str, &str) = ({:?}, include_str!({:?}));",
        source.display().to_string(),
        source.display().to_string()
    );
    write(&out.join("relations.rs"), &gen);
}

fn write(path: &std::path::Path, text: &str) {
    if let Err(e) = std::fs::write(path, text) {
        fail(&format!("{}: cannot write: {e}", path.display()));
    }
}

fn fail(msg: &str) -> ! {
    println!("cargo:warning={msg}");
    eprintln!("error: {msg}");
    std::process::exit(1);
}

// The checks are shared with engine/tests/policy_check.rs, which tests them.
include!("build_support/policy_check.rs");
