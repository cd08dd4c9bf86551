//! The program as a whole: declarations, `.input`/`.output` against the
//! engine's [`Contract`], every rule lowered ([`crate::rule`]), relations
//! nothing derives or nothing reads, and negation through recursion.

use crate::ast::*;
use crate::error::{Diagnostic, Pos, Problem};
use crate::gen::Compiled;
use crate::rule::{self, Cx};
use crate::suggest::nearest;
use crate::{Contract, Type};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// A declared relation.
#[derive(Debug, Clone, PartialEq)]
pub struct Relation {
    pub name: String,
    pub columns: Vec<(String, Type)>,
    pub input: bool,
    pub output: bool,
    pub pos: Pos,
}

impl Relation {
    /// `id: number, class: symbol`
    pub fn signature(&self) -> String {
        let cols: Vec<String> = self
            .columns
            .iter()
            .map(|(n, t)| format!("{n}: {}", t.name()))
            .collect();
        cols.join(", ")
    }
}

/// The declarations, by name.
pub(crate) struct Decls {
    list: Vec<Relation>,
    index: HashMap<String, usize>,
}

impl Decls {
    pub(crate) fn get(&self, name: &str) -> Option<&Relation> {
        self.index.get(name).map(|&i| &self.list[i])
    }
    pub(crate) fn names(&self) -> impl Iterator<Item = &str> {
        self.list.iter().map(|r| r.name.as_str())
    }
}

/// Words the generated Rust cannot use as a relation's field name.
const RUST_KEYWORDS: [&str; 51] = [
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try",
];

const START: Pos = Pos { line: 1, col: 1 };

pub(crate) fn check(
    file: &str,
    items: &[Item],
    contract: &Contract,
) -> Result<Compiled, Vec<Diagnostic>> {
    let mut errs = Vec::new();
    let mut decls = declarations(items, &mut errs);
    directives(items, &mut decls, &mut errs);
    against_contract(&decls, contract, &mut errs);

    let rules = rule_names(items, &decls);
    plan_rules(items, &decls, contract, &mut errs);
    let cx = Cx {
        decls: &decls,
        contract,
        rules: &rules,
    };
    let mut code = Vec::new();
    let mut derived: BTreeSet<String> = BTreeSet::new();
    let mut read: BTreeSet<String> = BTreeSet::new();
    let mut deps: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut negative: Vec<(String, String, Pos)> = Vec::new();
    for item in items {
        match item {
            Item::Decl(d) => {
                if let Some(r) = decls.get(&d.name.text) {
                    let types: Vec<&str> = r.columns.iter().map(|(_, t)| t.rust()).collect();
                    code.push(format!("relation {}({});", r.name, types.join(", ")));
                }
            }
            Item::Rule(r) => {
                let head = r.head.rel.text.clone();
                derived.insert(head.clone());
                let l = rule::lower(r, &cx, &mut errs);
                if let Some(c) = l.code {
                    code.push(format!("// {file}:{}\n{c}", r.head.rel.pos.line));
                }
                for (rel, neg, pos) in l.uses {
                    read.insert(rel.clone());
                    deps.entry(head.clone()).or_default().insert(rel.clone());
                    if neg {
                        negative.push((rel, head.clone(), pos));
                    }
                }
            }
            Item::Input(_) | Item::Output(_) => {}
        }
    }
    for r in &decls.list {
        if !r.input && !derived.contains(&r.name) {
            errs.push(Diagnostic::new(
                r.pos,
                Problem::NeverDerived(r.name.clone()),
            ));
        } else if !r.input && !r.output && !read.contains(&r.name) {
            errs.push(Diagnostic::new(r.pos, Problem::Unread(r.name.clone())));
        }
    }
    for (rel, head, pos) in negative {
        if reaches(&deps, &rel, &head) {
            errs.push(Diagnostic::new(
                pos,
                Problem::NotStratified {
                    relation: rel,
                    head,
                },
            ));
        }
    }
    if !errs.is_empty() {
        errs.sort_by_key(|d| d.pos);
        errs.dedup();
        return Err(errs);
    }
    Ok(Compiled {
        relations: decls.list,
        rules,
        program: code.join("\n"),
    })
}

fn declarations(items: &[Item], errs: &mut Vec<Diagnostic>) -> Decls {
    let mut decls = Decls {
        list: Vec::new(),
        index: HashMap::new(),
    };
    for item in items {
        let Item::Decl(d) = item else { continue };
        let name = &d.name.text;
        if let Some(first) = decls.get(name) {
            let first = first.pos.line;
            errs.push(Diagnostic::new(
                d.name.pos,
                Problem::DeclaredTwice {
                    name: name.clone(),
                    first,
                },
            ));
            continue;
        }
        if RUST_KEYWORDS.contains(&name.as_str()) {
            errs.push(Diagnostic::new(
                d.name.pos,
                Problem::ReservedName(name.clone()),
            ));
        }
        if d.columns.is_empty() {
            errs.push(Diagnostic::new(
                d.name.pos,
                Problem::NoColumns(name.clone()),
            ));
        }
        for (i, c) in d.columns.iter().enumerate() {
            if d.columns[..i].iter().any(|p| p.name.text == c.name.text) {
                errs.push(Diagnostic::new(
                    c.name.pos,
                    Problem::DuplicateColumn {
                        relation: name.clone(),
                        column: c.name.text.clone(),
                    },
                ));
            }
        }
        decls.index.insert(name.clone(), decls.list.len());
        decls.list.push(Relation {
            name: name.clone(),
            columns: d
                .columns
                .iter()
                .map(|c| (c.name.text.clone(), c.ty))
                .collect(),
            input: false,
            output: false,
            pos: d.name.pos,
        });
    }
    decls
}

fn directives(items: &[Item], decls: &mut Decls, errs: &mut Vec<Diagnostic>) {
    for item in items {
        let (n, directive) = match item {
            Item::Input(n) => (n, "input"),
            Item::Output(n) => (n, "output"),
            _ => continue,
        };
        let Some(&i) = decls.index.get(&n.text) else {
            let suggestion = nearest(&n.text, decls.names());
            errs.push(Diagnostic::new(
                n.pos,
                Problem::UnknownRelation {
                    name: n.text.clone(),
                    suggestion,
                },
            ));
            continue;
        };
        let r = &mut decls.list[i];
        let flag = if directive == "input" {
            &mut r.input
        } else {
            &mut r.output
        };
        if *flag {
            errs.push(Diagnostic::new(
                n.pos,
                Problem::DirectiveTwice {
                    directive: directive.into(),
                    relation: n.text.clone(),
                },
            ));
        }
        *flag = true;
    }
}

/// What the engine fills must be `.input`, what it reads `.output`, with
/// the column types its Rust has; an `.input` nothing fills is an error.
fn against_contract(decls: &Decls, contract: &Contract, errs: &mut Vec<Diagnostic>) {
    let types = |t: &[Type]| t.iter().map(|t| t.name()).collect::<Vec<_>>().join(", ");
    let mut columns = |name: &str, want: &[Type], r: &Relation| {
        let have: Vec<Type> = r.columns.iter().map(|c| c.1).collect();
        let same =
            have.len() == want.len() && have.iter().zip(want).all(|(a, b)| a.rust() == b.rust());
        if !same {
            errs.push(Diagnostic::new(
                r.pos,
                Problem::EngineColumns {
                    relation: name.to_string(),
                    engine: types(want),
                    here: types(&have),
                },
            ));
        }
    };
    let mut missing = Vec::new();
    for (name, want) in &contract.fills {
        match decls.get(name) {
            Some(r) if r.input => columns(name, want, r),
            Some(r) => missing.push((r.pos, fills(name, want))),
            None => missing.push((START, fills(name, want))),
        }
    }
    for (name, want) in &contract.reads {
        match decls.get(name) {
            Some(r) if r.output => columns(name, want, r),
            Some(r) => missing.push((r.pos, reads(name, want))),
            None => missing.push((START, reads(name, want))),
        }
    }
    for name in &contract.queries {
        match decls.get(name) {
            Some(r) if r.input => {}
            Some(r) => missing.push((r.pos, Problem::QueryFills(name.clone()))),
            None => missing.push((START, Problem::QueryFills(name.clone()))),
        }
    }
    for r in &decls.list {
        let filled =
            contract.fills.iter().any(|(n, _)| *n == r.name) || contract.queries.contains(&r.name);
        if r.input && !filled {
            missing.push((r.pos, Problem::NotFilled(r.name.clone())));
        }
    }
    errs.extend(missing.into_iter().map(|(p, e)| Diagnostic::new(p, e)));
}

fn fills(name: &str, want: &[Type]) -> Problem {
    Problem::EngineFills {
        relation: name.to_string(),
        columns: want.iter().map(|t| t.name()).collect::<Vec<_>>().join(", "),
    }
}

fn reads(name: &str, want: &[Type]) -> Problem {
    Problem::EngineReads {
        relation: name.to_string(),
        columns: want.iter().map(|t| t.name()).collect::<Vec<_>>().join(", "),
    }
}

/// The rule names heads give in their `rule` columns: a constant is
/// itself, a string with holes the pattern with `*` for each hole. Sorted,
/// each once.
fn rule_names(items: &[Item], decls: &Decls) -> Vec<String> {
    let mut out = BTreeSet::new();
    for item in items {
        let Item::Rule(r) = item else { continue };
        let Some(rel) = decls.get(&r.head.rel.text) else {
            continue;
        };
        for (arg, (_, ty)) in r.head.args.iter().zip(&rel.columns) {
            if let (Expr::Str(t), Type::Rule) = (arg, ty) {
                let name: String = t
                    .parts
                    .iter()
                    .map(|p| match p {
                        Part::Text(s) => s.as_str(),
                        Part::Hole { .. } => "*",
                    })
                    .collect();
                out.insert(name);
            }
        }
    }
    out.into_iter().collect()
}

/// The engine's side of its plans ([`Contract::continue_prefix`]): a rule
/// named with the prefix names a plan (or holds a hole: any plan but those
/// its body rules out with `hole != "plan"`), and each plan a head starts
/// as a constant action has a rule that takes its next steps.
fn plan_rules(items: &[Item], decls: &Decls, contract: &Contract, errs: &mut Vec<Diagnostic>) {
    let prefix = contract.continue_prefix.as_str();
    if prefix.is_empty() {
        return;
    }
    let mut continued: BTreeSet<&str> = BTreeSet::new();
    // Where each plan is first started, in file order.
    let mut started: Vec<(&str, Pos)> = Vec::new();
    for item in items {
        let Item::Rule(r) = item else { continue };
        let Some(rel) = decls.get(&r.head.rel.text) else {
            continue;
        };
        for (arg, (_, ty)) in r.head.args.iter().zip(&rel.columns) {
            let Expr::Str(t) = arg else { continue };
            match (ty, t.constant()) {
                (Type::Rule, Some(name)) => {
                    let Some(plan) = name.strip_prefix(prefix) else {
                        continue;
                    };
                    match contract.plans.iter().find(|p| *p == plan) {
                        Some(p) => {
                            continued.insert(p.as_str());
                        }
                        None => errs.push(Diagnostic::new(
                            t.pos,
                            Problem::ContinuesNoPlan {
                                rule: name.clone(),
                                plan: plan.to_string(),
                                suggestion: nearest(
                                    plan,
                                    contract.plans.iter().map(String::as_str),
                                )
                                .map(|p| format!("{prefix}{p}")),
                                known: contract.plans.clone(),
                            },
                        )),
                    }
                }
                // A name made from a variable after the prefix may be any plan.
                (Type::Rule, None) => {
                    if matches!(t.parts.first(), Some(Part::Text(s)) if s.as_str() == prefix) {
                        let excluded = excluded_plans(t, &r.body);
                        continued.extend(
                            contract
                                .plans
                                .iter()
                                .map(String::as_str)
                                .filter(|p| !excluded.iter().any(|e| e == p)),
                        );
                    }
                }
                (Type::Action, Some(name)) => {
                    if let Some(p) = contract.plans.iter().find(|p| **p == name) {
                        if !started.iter().any(|(q, _)| q == p) {
                            started.push((p.as_str(), t.pos));
                        }
                    }
                }
                _ => {}
            }
        }
    }
    for (plan, pos) in started {
        if !continued.contains(plan) {
            errs.push(Diagnostic::new(
                pos,
                Problem::PlanNotContinued {
                    plan: plan.to_string(),
                    prefix: prefix.to_string(),
                },
            ));
        }
    }
}

/// The constants a rule named `prefix{v}` rules out for `v` in its body
/// (`v != "bypass"`); none when the name is any other template.
fn excluded_plans(name: &Template, body: &[Literal]) -> Vec<String> {
    let [Part::Text(_), Part::Hole { var, .. }] = name.parts.as_slice() else {
        return Vec::new();
    };
    body.iter()
        .filter_map(|l| match l {
            Literal::Compare {
                op: CmpOp::Ne,
                lhs,
                rhs,
                ..
            } => match (lhs, rhs) {
                (Expr::Var(v), Expr::Str(c)) | (Expr::Str(c), Expr::Var(v))
                    if v.text == var.text =>
                {
                    c.constant()
                }
                _ => None,
            },
            _ => None,
        })
        .collect()
}

/// Does `from` depend on `to` (through any number of rules)?
fn reaches(deps: &BTreeMap<String, BTreeSet<String>>, from: &str, to: &str) -> bool {
    let mut stack = vec![from];
    let mut seen = BTreeSet::new();
    while let Some(r) = stack.pop() {
        if r == to {
            return true;
        }
        if seen.insert(r) {
            stack.extend(deps.get(r).into_iter().flatten().map(String::as_str));
        }
    }
    false
}
