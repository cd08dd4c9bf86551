//! Compiles rules/policy.dl (the rule language of geosem-dl) into an
//! `ascent!` program, `policy.rs`, and the by-name access to its relations
//! the fixture runner and the knowledge queries use, `relations.rs`. A rule
//! that does not compile fails the build with `rules/policy.dl:LINE:COL:`
//! and what is wrong, in the rules' terms. GEOSEM_POLICY names another
//! rules file.

use std::path::{Path, PathBuf};

include!("build_support/contract.rs");

fn main() {
    let manifest =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let (rules_path, shown) = match std::env::var("GEOSEM_POLICY") {
        Ok(p) => (PathBuf::from(&p), p),
        Err(_) => (
            manifest.join("../rules/policy.dl"),
            "rules/policy.dl".into(),
        ),
    };
    let queries_dir = manifest.join("../rules/queries");
    let params_path = manifest.join("../rules/params.yaml");
    println!("cargo:rerun-if-changed={}", rules_path.display());
    println!("cargo:rerun-if-changed={}", params_path.display());
    println!("cargo:rerun-if-changed={}", queries_dir.display());
    println!("cargo:rerun-if-env-changed=GEOSEM_POLICY");
    let rules = std::fs::read_to_string(&rules_path)
        .unwrap_or_else(|e| fail(&format!("{shown}: cannot read the rules: {e}")));
    let params = std::fs::read_to_string(&params_path).unwrap_or_else(|e| {
        fail(&format!(
            "rules/params.yaml: cannot read the parameters: {e}"
        ))
    });
    let contract = contract(query_names(&queries_dir), param_names(&params));
    let compiled =
        geosem_dl::compile(&shown, &rules, &contract).unwrap_or_else(|e| fail(&e.to_string()));

    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    write(&out.join("policy.rs"), &compiled.ascent("PolicyProgram"));
    // The rules this binary was built from, to tell an edited file from them
    // at run time (crate::policy::stale_rules).
    let source = rules_path.canonicalize().unwrap_or(rules_path);
    let source = source.display().to_string();
    let relations = format!(
        "{}/// The rules file this program was built from, and its text.\npub(crate) const BUILT_FROM: (&str, &str) = ({source:?}, include_str!({source:?}));\n",
        compiled.accessors("PolicyProgram")
    );
    write(&out.join("relations.rs"), &relations);
}

/// The relations the knowledge queries fill: rules/queries/<name>.rq.
fn query_names(dir: &Path) -> Vec<String> {
    let entries = std::fs::read_dir(dir)
        .unwrap_or_else(|e| fail(&format!("{}: cannot list the queries: {e}", dir.display())));
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.strip_suffix(".rq").map(str::to_string)
        })
        .collect();
    names.sort();
    names
}

fn write(path: &Path, text: &str) {
    if let Err(e) = std::fs::write(path, text) {
        fail(&format!("{}: cannot write: {e}", path.display()));
    }
}

/// Each line of `msg` as a build error (cargo shows them first), then stop.
fn fail(msg: &str) -> ! {
    for line in msg.lines() {
        println!("cargo::error={line}");
    }
    std::process::exit(1);
}
