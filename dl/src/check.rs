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
