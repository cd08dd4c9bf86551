//! One module per subcommand; each has an `Args` struct and a `run` function.

/// `println!` that does not panic when stdout is closed (`geosem run |
/// head`): the command goes on, and saves what it learned; the rest of its
/// output is dropped.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// `print!` the same way.
macro_rules! put {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($t)*);
    }};
}
pub(crate) mod bench;
#[cfg(feature = "onnx")]
pub(crate) mod detect;
pub(crate) mod knowledge;
pub(crate) mod learn;
pub(crate) mod play;
#[cfg(feature = "ros")]
pub(crate) mod ros;
pub(crate) mod rules;
pub(crate) mod run;
pub(crate) mod watch;
pub(crate) mod world;

/// Refuse to run or test compiled rules that are no longer those in the
/// rules file they were built from: after an edit of rules/policy.dl, the
/// old binary says so instead of testing the old rules.
pub(crate) fn refuse_stale_rules() -> anyhow::Result<()> {
    match geosem_engine::stale_rules() {
        Some(stale) => Err(anyhow::anyhow!("{stale}")),
        None => Ok(()),
    }
}

/// Say on stderr which ontology and query files of the checkout differ from
/// the copies embedded in this binary, when the embedded ones are used
/// (`ontology` / `queries`: no directory given): never silently the old one.
/// `flags`: the command has `--ontology` and `--queries`.
pub(crate) fn warn_embedded_changed(ontology: bool, queries: bool, flags: bool) {
    let say = |changed: Vec<String>, flag: &str, dir: &str| {
        if changed.is_empty() {
            return;
        }
        let hint = if flags {
            format!("`{flag} {dir}` uses the files, a rebuild embeds them")
        } else {
            "a rebuild embeds the files".to_string()
        };
        eprintln!(
            "geosem: warning: {} differ(s) from the copy embedded in this binary, which this command uses; {hint}",
            changed.join(", ")
        );
    };
    if ontology {
        say(
            geosem_engine::Knowledge::embedded_ontology_changed(),
            "--ontology",
            "ontology",
        );
    }
    if queries {
        say(
            geosem_engine::QuerySet::embedded_changed(),
            "--queries",
            "rules/queries",
        );
    }
}

/// The parameters a command runs with: `--params FILE`, else the checkout's
/// rules/params.yaml, else the copy built in. Says on stderr which values of
/// a file differ from the built-in ones, so that a changed value is seen to
/// be taken.
pub(crate) fn load_params(
    explicit: Option<&std::path::Path>,
) -> anyhow::Result<geosem_engine::ParamFile> {
    let (file, path) = geosem_engine::resolve_params(explicit)?;
    if let (Some(path), Ok(built)) = (path, geosem_engine::ParamFile::embedded()) {
        let changed = file.differences(built);
        if !changed.is_empty() {
            eprintln!(
                "geosem: parameters from {}: {}",
                path.display(),
                changed.join(", ")
            );
        }
    }
    Ok(file)
}
