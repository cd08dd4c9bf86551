//! Rule unit tests on YAML fact fixtures (`rules/tests/*.yaml`): each case
//! gives the facts of one decision and the action, rule and relations the
//! rules must derive from them. `geosem rules test DIR` and `cargo test`
//! both run them; a failure prints expected and actual side by side.
//!
//! ```yaml
//! cases:
//!   - name: target visible at once -> stop
//!     facts:                     # a Snapshot; every field has a default
//!       target: Orange
//!       detections: [{class: Orange, confidence: 0.9, area: middle}]
//!       free: {left: 3.0, middle: 0.9, right: 3.0}
//!     knowledge:                 # optional: more Turtle, or rows replaced
//!       turtle: "..."
//!       rows: {zone_low: []}
//!     params: {found_estimate: 1.2}
//!     expect:
//!       action: stop_found
//!       rule: target_found
//!       relations: {target_close: [[0, middle, 0.9]]}   # exactly these rows
//!       contains: {rel: [[colocated, Apple, 0.6]]}       # at least these rows
//!       absent: {removed: [[middle, "*"]]}               # none of these ("*": any)
//! ```

mod spans;
mod vocab;

use crate::facts::{
    evaluate, evaluate_interpreted, Evaluation, KnowledgeRows, PreparedKnowledge, Snapshot,
};
use crate::interpreted::InterpretedRules;
use crate::policy::PolicyProgram;
use crate::queries::QuerySet;
use crate::EngineConfig;
use geosem_knowledge::{Knowledge, Value};
use serde::Deserialize;
use spans::{render_path, Seg, Tree};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A fixture file could not be used. Every variant that points into the
/// file reads `file:line:column: message`, on one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FixtureError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The text is no fixture: YAML syntax, a value of the wrong type, an
    /// unknown key (with the nearest known key).
    #[error("{path}:{line}:{column}: {message}")]
    Yaml {
        path: PathBuf,
        line: u64,
        column: u64,
        message: String,
    },
    /// A name outside the vocabulary of the rules (parameter, area, action,
    /// outcome, plan, class, relation) or a number outside its range.
    #[error("{path}:{line}:{column}: case `{case}`: {field}: {message}")]
    Invalid {
        path: PathBuf,
        line: u64,
        column: u64,
        case: String,
        /// Where in the case, `facts.detections[0].area`.
        field: String,
        message: String,
    },
    /// `cases: []`: a file that tests nothing is a mistake, not a pass.
    #[error("{path}:{line}:{column}: cases: the file has no cases (it would test nothing)")]
    NoCases {
        path: PathBuf,
        line: u64,
        column: u64,
    },
    /// The case could not be run (its knowledge, its rows).
    #[error("{path}:{line}:{column}: case `{case}`: {message}")]
    Case {
        path: PathBuf,
        line: u64,
        column: u64,
        case: String,
        message: String,
    },
    #[error("{0}")]
    Knowledge(#[from] geosem_knowledge::KnowledgeError),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FixtureFile {
    cases: Vec<Case>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    #[serde(default)]
    facts: Snapshot,
    #[serde(default)]
    knowledge: KnowledgeOverride,
    #[serde(default)]
    params: BTreeMap<String, f64>,
    expect: Expect,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct KnowledgeOverride {
    #[serde(default)]
    turtle: Option<String>,
    #[serde(default)]
    rows: BTreeMap<String, Vec<Vec<Cell>>>,
}

/// A cell of an expected row: text or number, compared as text or with a
/// tolerance of 0.005 when both sides are numbers.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum Cell {
    Num(f64),
    Text(String),
}

impl Cell {
    fn text(&self) -> String {
        match self {
            Cell::Num(n) => crate::policy::FactFmt::fact_fmt(&crate::policy::F(*n)),
            Cell::Text(s) => s.clone(),
        }
    }
    fn value(&self) -> Value {
        match self {
            Cell::Num(n) => Value::Number(*n),
            Cell::Text(s) => Value::Name(s.clone()),
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Expect {
    #[serde(default)]
    action: Option<String>,
    #[serde(default)]
    rule: Option<String>,
    #[serde(default)]
    relations: BTreeMap<String, Vec<Vec<Cell>>>,
    #[serde(default)]
    contains: BTreeMap<String, Vec<Vec<Cell>>>,
    #[serde(default)]
    absent: BTreeMap<String, Vec<Vec<Cell>>>,
}

/// One expectation that did not hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Mismatch {
    pub what: String,
    pub expected: Vec<String>,
    pub actual: Vec<String>,
}

/// The result of one case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub file: PathBuf,
    pub line: usize,
    pub name: String,
    pub mismatches: Vec<Mismatch>,
    pub micros: u128,
    /// The rule of the winning candidate (none: no candidate).
    pub winner: Option<String>,
    /// The rules of every candidate of the case, once each.
    pub fired: Vec<String>,
}

impl CaseResult {
    pub fn passed(&self) -> bool {
        self.mismatches.is_empty()
    }
}

/// Where the knowledge of the cases comes from, and which rules run them.
#[derive(Default)]
pub struct FixtureContext {
    pub ontology_dir: Option<PathBuf>,
    pub queries_dir: Option<PathBuf>,
    pub config: EngineConfig,
    /// The rules interpreted from a file (none: the compiled program).
    pub rules: Option<InterpretedRules>,
}

impl FixtureContext {
    /// The rule names and the relations (with their arities) of the rules
    /// the cases run on.
    fn rules_vocabulary(&self) -> (Vec<String>, Vec<(String, usize)>) {
        match &self.rules {
            Some(r) => (r.rules().to_vec(), r.relations()),
            None => (
                PolicyProgram::RULES.iter().map(|r| r.to_string()).collect(),
                PolicyProgram::RELATIONS
                    .iter()
                    .map(|&(n, a)| (n.to_string(), a))
                    .collect(),
            ),
        }
    }

    /// Evaluate one case's facts with the rules of this context.
    fn evaluate(
        &self,
        snap: &Snapshot,
        rows: &KnowledgeRows,
        params: &BTreeMap<String, f64>,
    ) -> Result<Evaluation, crate::facts::FactError> {
        match &self.rules {
            None => evaluate(snap, rows, params),
            Some(r) => evaluate_interpreted(snap, &PreparedKnowledge::new(rows)?, params, r),
        }
    }

    fn knowledge(&self) -> Result<Knowledge, FixtureError> {
        Ok(match &self.ontology_dir {
            Some(d) => Knowledge::load_dir(d)?,
            None => Knowledge::embedded()?,
        })
    }
    fn queries(&self) -> Result<QuerySet, FixtureError> {
        Ok(match &self.queries_dir {
            Some(d) => QuerySet::load_dir(d)?,
            None => QuerySet::embedded()?,
        })
    }
}

/// Every `*.yaml` in `dir` (or `dir` itself when it is a file), in name order.
pub fn fixture_files(dir: &Path) -> Result<Vec<PathBuf>, FixtureError> {
    if dir.is_file() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let entries = std::fs::read_dir(dir).map_err(|source| FixtureError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml" || x == "yml"))
        .collect();
    files.sort();
    Ok(files)
}

/// Run every case of one fixture file.
pub fn run_file(path: &Path, ctx: &FixtureContext) -> Result<Vec<CaseResult>, FixtureError> {
    let text = std::fs::read_to_string(path).map_err(|source| FixtureError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    run_text(path, &text, ctx)
}

/// Run the cases of a fixture given as text (`path` names it in messages).
/// Every case is checked against the vocabulary of the rules before any
/// runs: a fixture that names something the rules do not know is an error,
/// never a case that passes on defaults.
pub fn run_text(
    path: &Path,
    text: &str,
    ctx: &FixtureContext,
) -> Result<Vec<CaseResult>, FixtureError> {
    // The untyped reading first: a syntax error is reported the same way
    // by both, and the typed reading's errors are then about types and keys.
    let tree = Tree::parse(text).map_err(|e| yaml_error(path, &e))?;
    let file: FixtureFile = serde_saphyr::from_str(text).map_err(|e| yaml_error(path, &e))?;
    if file.cases.is_empty() {
        let at = tree.find(&[Seg::key("cases")], false);
        return Err(FixtureError::NoCases {
            path: path.to_path_buf(),
            line: at.line,
            column: at.column,
        });
    }
    let base = ctx.knowledge()?;
    let base_classes = base.object_classes()?;
    let queries = ctx.queries()?;
    let (rule_names, relations) = ctx.rules_vocabulary();
    let mut results = Vec::new();
    let mut rows_cache: BTreeMap<String, KnowledgeRows> = BTreeMap::new();
    let mut names: HashMap<String, u64> = HashMap::new();
    for (i, case) in file.cases.into_iter().enumerate() {
        let at = vec![Seg::key("cases"), Seg::Index(i)];
        let name_at = tree.find(&[Seg::key("cases"), Seg::Index(i), Seg::key("name")], true);
        let line = name_at.line as usize;
        let case_err = |message: String| FixtureError::Case {
            path: path.to_path_buf(),
            line: name_at.line,
            column: name_at.column,
            case: case.name.clone(),
            message,
        };
        let invalid = |p: vocab::Problem| {
            let pos = tree.find(&p.path, p.key);
            FixtureError::Invalid {
                path: path.to_path_buf(),
                line: pos.line,
                column: pos.column,
                case: case.name.clone(),
                field: render_path(p.path.get(at.len()..).unwrap_or_default()),
                message: p.message,
            }
        };
        let start = std::time::Instant::now();
        let own = own_store(&case, ctx, path, &case_err)?;
        let own_classes = match &own {
            Some(k) => Some(k.object_classes()?),
            None => None,
        };
        let vocabulary = vocab::Vocabulary {
            classes: own_classes.as_ref().unwrap_or(&base_classes),
            params: &ctx.config.params,
            rules: &rule_names,
            relations: &relations,
        };
        vocab::check_case(&case, &at, &vocabulary).map_err(invalid)?;
        if let Some(first) = names.insert(case.name.clone(), name_at.line) {
            return Err(invalid(vocab::Problem {
                path: [at.clone(), vec![Seg::key("name")]].concat(),
                key: false,
                message: format!("the case at line {first} has this name already"),
            }));
        }
        let rows = case_rows(
            &case,
            own.as_ref(),
            &base,
            &queries,
            &mut rows_cache,
            &case_err,
        )?;
        let mut params = ctx.config.params.clone();
        params.extend(case.params.iter().map(|(k, v)| (k.clone(), *v)));
        let eval = ctx
            .evaluate(&case.facts, &rows, &params)
            .map_err(|e| case_err(e.to_string()))?;
        let mismatches = mismatches(&case.expect, &eval, &case_err)?;
        results.push(CaseResult {
            file: path.to_path_buf(),
            line,
            name: case.name,
            mismatches,
            micros: start.elapsed().as_micros(),
            winner: eval.winner().map(|w| w.rule.clone()),
            fired: fired(&eval),
        });
    }
    Ok(results)
}

/// A case evaluated by both evaluators, for the test that keeps the
/// interpreter the compiled program's equal.
pub struct BothEvaluations {
    pub case: String,
    pub compiled: Evaluation,
    pub interpreted: Evaluation,
}

/// Every case of the fixture file `path` evaluated by the compiled program
/// and by `rules`, on the same facts, knowledge and parameters.
pub fn evaluate_both(
    path: &Path,
    ctx: &FixtureContext,
    rules: &InterpretedRules,
) -> Result<Vec<BothEvaluations>, FixtureError> {
    let text = std::fs::read_to_string(path).map_err(|source| FixtureError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let file: FixtureFile = serde_saphyr::from_str(&text).map_err(|e| yaml_error(path, &e))?;
    let base = ctx.knowledge()?;
    let queries = ctx.queries()?;
    let mut cache = BTreeMap::new();
    let mut out = Vec::new();
    for case in file.cases {
        let case_err = |message: String| FixtureError::Case {
            path: path.to_path_buf(),
            line: 0,
            column: 0,
            case: case.name.clone(),
            message,
        };
        let own = own_store(&case, ctx, path, &case_err)?;
        let rows = case_rows(&case, own.as_ref(), &base, &queries, &mut cache, &case_err)?;
        let mut params = ctx.config.params.clone();
        params.extend(case.params.iter().map(|(k, v)| (k.clone(), *v)));
        let fail = |e: crate::facts::FactError| case_err(e.to_string());
        let compiled = evaluate(&case.facts, &rows, &params).map_err(fail)?;
        let prepared = PreparedKnowledge::new(&rows).map_err(fail)?;
        let interpreted =
            evaluate_interpreted(&case.facts, &prepared, &params, rules).map_err(fail)?;
        out.push(BothEvaluations {
            case: case.name,
            compiled,
            interpreted,
        });
    }
    Ok(out)
}

/// A store of its own for a case with more Turtle, so the override cannot
/// leak into other cases (none: the case uses the shared store).
fn own_store(
    case: &Case,
    ctx: &FixtureContext,
    path: &Path,
    case_err: &dyn Fn(String) -> FixtureError,
) -> Result<Option<Knowledge>, FixtureError> {
    let Some(ttl) = &case.knowledge.turtle else {
        return Ok(None);
    };
    let mut k = ctx.knowledge()?;
    k.load_turtle(&path.with_extension("yaml#knowledge.turtle"), ttl)
        .map_err(|e| case_err(e.to_string()))?;
    Ok(Some(k))
}

/// The rules that proposed a candidate, each once, by name.
fn fired(eval: &Evaluation) -> Vec<String> {
    let mut fired: Vec<String> = eval.candidates.iter().map(|c| c.rule.clone()).collect();
    fired.sort();
    fired.dedup();
    fired
}

/// The knowledge rows of `case`: its own store's (`own`) or the shared
/// store's (`base`, queried once per target through `cache`), with the
/// case's rows put over them.
fn case_rows(
    case: &Case,
    own: Option<&Knowledge>,
    base: &Knowledge,
    queries: &QuerySet,
    cache: &mut BTreeMap<String, KnowledgeRows>,
    case_err: &dyn Fn(String) -> FixtureError,
) -> Result<KnowledgeRows, FixtureError> {
    let mut rows = match own {
        Some(k) => queries
            .rows_for(k, &case.facts.target)
            .map_err(|e| case_err(e.to_string()))?,
        None => match cache.get(&case.facts.target) {
            Some(r) => r.clone(),
            None => {
                let r = queries
                    .rows_for(base, &case.facts.target)
                    .map_err(|e| case_err(e.to_string()))?;
                cache.insert(case.facts.target.clone(), r.clone());
                r
            }
        },
    };
    for (rel, given) in &case.knowledge.rows {
        rows.insert(
            rel.clone(),
            given
                .iter()
                .map(|r| r.iter().map(Cell::value).collect())
                .collect(),
        );
    }
    Ok(rows)
}

/// What `eval` got wrong of `expect`.
fn mismatches(
    expect: &Expect,
    eval: &Evaluation,
    case_err: &dyn Fn(String) -> FixtureError,
) -> Result<Vec<Mismatch>, FixtureError> {
    let mut mismatches = winner_mismatches(expect, eval);
    let relation_rows = |name: &str| -> Result<Vec<Vec<String>>, FixtureError> {
        eval.rows(name)
            .ok_or_else(|| case_err(format!("expect: no relation `{name}` in rules/policy.dl")))
    };
    for (name, want) in &expect.relations {
        let mut got = relation_rows(name)?;
        got.sort();
        let mut want_txt: Vec<Vec<String>> = want
            .iter()
            .map(|r| r.iter().map(Cell::text).collect())
            .collect();
        want_txt.sort();
        let same = got.len() == want_txt.len()
            && want_txt
                .iter()
                .all(|w| got.iter().any(|g| row_matches(w, g)));
        if !same {
            mismatches.push(Mismatch {
                what: format!("relation {name}"),
                expected: want_txt.iter().map(|r| fmt_row(r)).collect(),
                actual: got.iter().map(|r| fmt_row(r)).collect(),
            });
        }
    }
    for (name, want) in &expect.contains {
        let got = relation_rows(name)?;
        let missing: Vec<Vec<String>> = want
            .iter()
            .map(|r| r.iter().map(Cell::text).collect::<Vec<_>>())
            .filter(|w| !got.iter().any(|g| row_matches(w, g)))
            .collect();
        if !missing.is_empty() {
            let mut actual: Vec<String> = got.iter().map(|r| fmt_row(r)).collect();
            actual.sort();
            mismatches.push(Mismatch {
                what: format!("relation {name} contains"),
                expected: missing.iter().map(|r| fmt_row(r)).collect(),
                actual,
            });
        }
    }
    for (name, banned) in &expect.absent {
        let got = relation_rows(name)?;
        let present: Vec<String> = got
            .iter()
            .filter(|g| {
                banned
                    .iter()
                    .any(|b| row_matches(&b.iter().map(Cell::text).collect::<Vec<_>>(), g))
            })
            .map(|r| fmt_row(r))
            .collect();
        if !present.is_empty() {
            mismatches.push(Mismatch {
                what: format!("relation {name} must not contain"),
                expected: banned
                    .iter()
                    .map(|r| fmt_row(&r.iter().map(Cell::text).collect::<Vec<_>>()))
                    .collect(),
                actual: present,
            });
        }
    }
    Ok(mismatches)
}

/// The winner's action and rule against `expect`'s.
fn winner_mismatches(expect: &Expect, eval: &Evaluation) -> Vec<Mismatch> {
    let mut mismatches = Vec::new();
    let winner = eval.winner();
    if let Some(a) = &expect.action {
        let got = winner
            .map(|w| w.action.clone())
            .unwrap_or_else(|| "(none)".into());
        if *a != got {
            mismatches.push(Mismatch {
                what: "action".into(),
                expected: vec![a.clone()],
                actual: vec![format!(
                    "{got}  (rule {})",
                    winner.map(|w| w.rule.as_str()).unwrap_or("-")
                )],
            });
        }
    }
    if let Some(r) = &expect.rule {
        let got = winner
            .map(|w| w.rule.clone())
            .unwrap_or_else(|| "(none)".into());
        if *r != got {
            mismatches.push(Mismatch {
                what: "rule".into(),
                expected: vec![r.clone()],
                actual: vec![format!(
                    "{got}: {}",
                    winner.map(|w| w.because.as_str()).unwrap_or("")
                )],
            });
        }
    }
    mismatches
}

/// A YAML error as `file:line:column: message`: the parser's message
/// without its snippet or its own "at line N, column M", on one line; an
/// unknown key with the nearest known key.
fn yaml_error(path: &Path, e: &serde_saphyr::Error) -> FixtureError {
    use serde_saphyr::MessageFormatter as _;
    let mut inner = e;
    // The location is that of the original error, under any wrapper.
    while let serde_saphyr::Error::WithSnippet { error, .. }
    | serde_saphyr::Error::AliasError { error, .. } = inner
    {
        inner = error;
    }
    let (line, column) = e
        .location()
        .or_else(|| inner.location())
        .map_or((0, 0), |l| (l.line(), l.column()));
    let message = match inner {
        serde_saphyr::Error::SerdeUnknownField {
            field, expected, ..
        } => {
            let known: Vec<String> = expected.iter().map(|k| k.to_string()).collect();
            let mut m = format!("unknown key {field:?}");
            match vocab::suggest(field, &known).as_slice() {
                [] => m.push_str(&format!(" (known: {})", known.join(", "))),
                [one] => m.push_str(&format!(" (did you mean {one}?)")),
                many => m.push_str(&format!(" (did you mean one of {}?)", many.join(", "))),
            }
            m
        }
        other => serde_saphyr::DefaultMessageFormatter
            .format_message(other)
            .into_owned(),
    };
    // One line: the message may quote the input.
    let message = message
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    FixtureError::Yaml {
        path: path.to_path_buf(),
        line,
        column,
        message,
    }
}

fn row_matches(want: &[String], got: &[String]) -> bool {
    want.len() == got.len()
        && want.iter().zip(got).all(|(w, g)| {
            w == "*"
                || w == g
                || match (w.parse::<f64>(), g.parse::<f64>()) {
                    (Ok(a), Ok(b)) => (a - b).abs() <= 0.005,
                    _ => false,
                }
        })
}

fn fmt_row(r: &[String]) -> String {
    format!("({})", r.join(", "))
}

/// Per rule of the policy, the cases where it won and those where it fired
/// without winning (`geosem rules test --coverage`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RuleCoverage {
    pub rule: String,
    /// `file:line` of each case the rule won.
    pub won: Vec<String>,
    /// `file:line` of each case it fired in without winning.
    pub fired: Vec<String>,
}

/// The coverage of `rules` (the rule names of the policy's `candidate`
/// heads, in their order; a name ending in `*` is made up at run time and
/// stands for every name with that prefix that is not a rule of its own) by
/// the cases of `results`.
pub fn coverage(rules: &[&str], results: &[CaseResult]) -> Vec<RuleCoverage> {
    let mut names: Vec<&str> = Vec::new();
    for r in rules {
        if !names.contains(r) {
            names.push(r);
        }
    }
    let is_rule = |n: &str| names.contains(&n);
    names
        .iter()
        .map(|&rule| {
            let matches = |n: &str| match rule.strip_suffix('*') {
                Some(prefix) => n.starts_with(prefix) && !is_rule(n),
                None => n == rule,
            };
            let at = |r: &CaseResult| format!("{}:{}", r.file.display(), r.line);
            let won_by = |r: &CaseResult| r.winner.as_deref().is_some_and(matches);
            RuleCoverage {
                rule: rule.to_string(),
                won: results.iter().filter(|r| won_by(r)).map(at).collect(),
                fired: results
                    .iter()
                    .filter(|r| !won_by(r) && r.fired.iter().any(|n| matches(n)))
                    .map(at)
                    .collect(),
            }
        })
        .collect()
}

/// The coverage table: a line per rule, how many cases it won and fired in
/// without winning, the first cases of each, and `NEVER FIRED` / `never
/// won`.
pub fn render_coverage(cov: &[RuleCoverage]) -> String {
    let width = cov.iter().map(|c| c.rule.len()).max().unwrap_or(4).max(4);
    let mut out = String::new();
    let _ = writeln!(out, "{:<width$}  won  fired, not won  cases", "rule");
    for c in cov {
        let first = |v: &[String]| {
            let mut s = v.iter().take(2).cloned().collect::<Vec<_>>().join(", ");
            if v.len() > 2 {
                s.push_str(", ...");
            }
            s
        };
        let note = match (c.won.is_empty(), c.fired.is_empty()) {
            (false, _) => first(&c.won),
            (true, false) => format!("never won; fired in {}", first(&c.fired)),
            (true, true) => "NEVER FIRED".to_string(),
        };
        let _ = writeln!(
            out,
            "{:<width$}  {:>3}  {:>14}  {note}",
            c.rule,
            c.won.len(),
            c.fired.len()
        );
    }
    out
}

/// The report `geosem rules test` prints: one line per case; for a failure,
/// expected and actual side by side.
pub fn render_report(results: &[CaseResult]) -> String {
    let mut out = String::new();
    for r in results {
        let status = if r.passed() { "PASS" } else { "FAIL" };
        let _ = writeln!(
            out,
            "{status}  {}:{}  {}  ({} us)",
            r.file.display(),
            r.line,
            r.name,
            r.micros
        );
        for m in &r.mismatches {
            let width = m.expected.iter().map(|s| s.len()).max().unwrap_or(0).max(8);
            let _ = writeln!(out, "      {}:", m.what);
            let _ = writeln!(out, "        {:<width$} | actual", "expected");
            let n = m.expected.len().max(m.actual.len());
            for i in 0..n {
                let e = m.expected.get(i).map(String::as_str).unwrap_or("");
                let a = m.actual.get(i).map(String::as_str).unwrap_or("");
                let mark = if e == a { " " } else { "≠" };
                let _ = writeln!(out, "      {mark} {e:<width$} | {a}");
            }
        }
    }
    let failed = results.iter().filter(|r| !r.passed()).count();
    let _ = writeln!(out, "{} passed, {} failed", results.len() - failed, failed);
    out
}
