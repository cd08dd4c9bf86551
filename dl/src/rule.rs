//! One rule: its variables bound left to right, its types checked, and
//! its ascent text. A body item keeps its place (the evaluation order of
//! ascent is the order written), so a formula computes as written.

use crate::ast::*;
use crate::check::Decls;
use crate::error::{Diagnostic, Pos, Problem};
use crate::suggest::nearest;
use crate::{Contract, Type};
use std::collections::{BTreeMap, HashMap};

/// What a rule needs to know of the rest of the program.
pub(crate) struct Cx<'a> {
    pub decls: &'a Decls,
    pub contract: &'a Contract,
    /// Rule names and patterns (`continue_*`) given by heads.
    pub rules: &'a [String],
}

/// A lowered rule: its ascent text (none when it has errors) and the
/// relations it uses.
pub(crate) struct Lowered {
    pub code: Option<String>,
    /// (relation, under `!` or in an aggregate, where).
    pub uses: Vec<(String, bool, Pos)>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Bound by an atom: a reference into the relation.
    Ref,
    /// Bound by a binding or an aggregate: a value of the column type.
    Value,
    /// A count: a `usize`.
    Count,
}

#[derive(Debug, Clone)]
struct Var {
    ty: Type,
    kind: Kind,
}

/// A typed value in the generated Rust: a number is an `i64`, a float an
/// `f64`, a symbol or text a `&str`.
#[derive(Debug, Clone)]
struct Val {
    ty: Type,
    code: String,
    /// A string constant (its type is that of what it meets).
    text: Option<String>,
    /// How the value reads in a message.
    what: String,
}

/// A user variable in the generated Rust: suffixed, so no name of the
/// language can clash with a Rust keyword or a name of the generated code.
fn rust_var(name: &str) -> String {
    format!("{name}_")
}

fn param_var(name: &str) -> String {
    format!("__param_{name}")
}

/// A float literal that reads back as the same number.
fn float_lit(f: f64) -> String {
    let s = format!("{f:?}");
    if f.is_sign_negative() {
        format!("({s})")
    } else {
        s
    }
}

fn int_lit(n: i64) -> String {
    if n < 0 {
        format!("({n})")
    } else {
        n.to_string()
    }
}

pub(crate) fn lower(rule: &Rule, cx: &Cx<'_>, errs: &mut Vec<Diagnostic>) -> Lowered {
    let before = errs.len();
    singletons(rule, errs);
    let mut l = Lowering {
        cx,
        errs,
        scope: HashMap::new(),
        params: BTreeMap::new(),
        items: Vec::new(),
        uses: Vec::new(),
    };
    for lit in &rule.body {
        l.literal(lit);
    }
    // Parameters only the head uses are read after the body.
    let mut head_params = Vec::new();
    for a in &rule.head.args {
        params_of(a, &mut head_params);
    }
    for p in head_params {
        l.read_param(&p);
    }
    let head = l.head(&rule.head);
    let uses = std::mem::take(&mut l.uses);
    let items = std::mem::take(&mut l.items);
    let code = head.filter(|_| errs.len() == before).map(|head| {
        if items.is_empty() {
            format!("{head};")
        } else {
            format!("{head} <--\n    {};", items.join(",\n    "))
        }
    });
    Lowered { code, uses }
}

/// A variable an atom binds and nothing else uses is most likely a
/// misspelling of another. (One that is used once elsewhere is unbound,
/// and said so where it is used.)
fn singletons(rule: &Rule, errs: &mut Vec<Diagnostic>) {
    // name, first position, occurrences, the first binds (a body atom)
    let mut seen: Vec<(String, Pos, usize, bool)> = Vec::new();
    let mut note = |n: &Name, binds: bool| match seen.iter_mut().find(|e| e.0 == n.text) {
        Some(e) => e.2 += 1,
        None => seen.push((n.text.clone(), n.pos, 1, binds)),
    };
    let atom = |a: &Atom, binds: bool, note: &mut dyn FnMut(&Name, bool)| {
        for e in &a.args {
            vars_of(e, &mut |n| note(n, binds));
        }
    };
    atom(&rule.head, false, &mut note);
    for lit in &rule.body {
        match lit {
            Literal::Atom(a) => atom(a, true, &mut note),
            Literal::Not(a) => atom(a, false, &mut note),
            Literal::Compare { lhs, rhs, .. } => {
                vars_of(lhs, &mut |n| note(n, false));
                vars_of(rhs, &mut |n| note(n, false));
            }
            Literal::Aggregate {
                var, over, atom: a, ..
            } => {
                note(var, false);
                if let Some(o) = over {
                    note(o, false);
                }
                atom(a, true, &mut note);
            }
        }
    }
    for (name, pos, n, binds) in seen {
        if n == 1 && binds && !name.starts_with('_') {
            errs.push(Diagnostic::new(pos, Problem::Singleton(name)));
        }
    }
}

fn vars_of(e: &Expr, f: &mut dyn FnMut(&Name)) {
    match e {
        Expr::Var(n) => f(n),
        Expr::Str(t) => {
            for p in &t.parts {
                if let Part::Hole { var, .. } = p {
                    f(var);
                }
            }
        }
        Expr::Neg(a, _) | Expr::Abs(a, _) => vars_of(a, f),
        Expr::Binary(_, a, b, _) => {
            vars_of(a, f);
            vars_of(b, f);
        }
        Expr::Wildcard(_) | Expr::Int(..) | Expr::Float(..) | Expr::Param(_) => {}
    }
}

/// The parameters an expression reads, in the order written.
fn params_of(e: &Expr, out: &mut Vec<Name>) {
    match e {
        Expr::Param(n) => out.push(n.clone()),
        Expr::Neg(a, _) | Expr::Abs(a, _) => params_of(a, out),
        Expr::Binary(_, a, b, _) => {
            params_of(a, out);
            params_of(b, out);
        }
        _ => {}
    }
}

/// Does `name` match a rule name or pattern (`*`: any text)?
pub(crate) fn glob(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((pre, post)) => {
            name.len() >= pre.len() + post.len() && name.starts_with(pre) && name.ends_with(post)
        }
    }
}

enum Mode {
    Positive,
    Negative,
    /// In an aggregate: new variables are local to it (collected here).
    Aggregate(Vec<String>),
}

struct Lowering<'a, 'e> {
    cx: &'a Cx<'a>,
    errs: &'e mut Vec<Diagnostic>,
    scope: HashMap<String, Var>,
    /// Parameters read so far, and the Rust variable holding each.
    params: BTreeMap<String, String>,
    items: Vec<String>,
    uses: Vec<(String, bool, Pos)>,
}

impl Lowering<'_, '_> {
    fn err(&mut self, pos: Pos, problem: Problem) {
        self.errs.push(Diagnostic::new(pos, problem));
    }

    /// The declaration of `atom`'s relation, its arity checked.
    fn decl_of(&mut self, atom: &Atom) -> Option<Vec<(String, Type)>> {
        let Some(rel) = self.cx.decls.get(&atom.rel.text) else {
            let suggestion = nearest(&atom.rel.text, self.cx.decls.names());
            self.err(
                atom.rel.pos,
                Problem::UnknownRelation {
                    name: atom.rel.text.clone(),
                    suggestion,
                },
            );
            return None;
        };
        if rel.columns.len() != atom.args.len() {
            self.err(
                atom.rel.pos,
                Problem::Arity {
                    relation: rel.name.clone(),
                    expected: rel.columns.len(),
                    found: atom.args.len(),
                    columns: rel.signature(),
                },
            );
            return None;
        }
        Some(rel.columns.clone())
    }

    fn literal(&mut self, lit: &Literal) {
        // Parameters first, just before the item that reads them.
        let mut ps = Vec::new();
        if let Literal::Compare { lhs, rhs, op, .. } = lit {
            let binds_param = *op == CmpOp::Eq
                && matches!((lhs, rhs), (Expr::Var(v), Expr::Param(_)) if !self.scope.contains_key(&v.text));
            if !binds_param {
                params_of(lhs, &mut ps);
                params_of(rhs, &mut ps);
            }
        }
        for p in ps {
            self.read_param(&p);
        }
        match lit {
            Literal::Atom(a) => {
                self.uses.push((a.rel.text.clone(), false, a.rel.pos));
                if let Some(code) = self.atom(a, &mut Mode::Positive) {
                    self.items.push(code);
                }
            }
            Literal::Not(a) => {
                self.uses.push((a.rel.text.clone(), true, a.rel.pos));
                if let Some(code) = self.atom(a, &mut Mode::Negative) {
                    self.items.push(format!("!{code}"));
                }
            }
            Literal::Compare { op, lhs, rhs, pos } => self.compare(*op, lhs, rhs, *pos),
            Literal::Aggregate {
                var,
                func,
                over,
                atom,
                ..
            } => self.aggregate(var, *func, over.as_ref(), atom),
        }
    }

    /// `param("name", var)` unless this rule read `name` already.
    fn read_param(&mut self, p: &Name) {
        if self.params.contains_key(&p.text) {
            return;
        }
        let var = param_var(&p.text);
        if self.check_param(p) {
            self.items.push(format!("param({:?}, {var})", p.text));
        }
        self.params.insert(p.text.clone(), var);
    }

    fn check_param(&mut self, p: &Name) -> bool {
        let params = &self.cx.contract.params;
        if !params.contains(&p.text) {
            let suggestion =
                nearest(&p.text, params.iter().map(String::as_str)).map(|s| format!("${s}"));
            self.err(
                p.pos,
                Problem::UnknownParam {
                    name: p.text.clone(),
                    suggestion,
                },
            );
            return false;
        }
        let ok = self.cx.decls.get("param").is_some_and(|r| {
            r.columns.len() == 2 && r.columns[0].1.is_symbolic() && r.columns[1].1 == Type::Float
        });
        if !ok {
            self.err(p.pos, Problem::NoParamRelation(p.text.clone()));
        }
        ok
    }

    fn atom(&mut self, atom: &Atom, mode: &mut Mode) -> Option<String> {
        let cols = self.decl_of(atom)?;
        let mut args = Vec::new();
        let mut ok = true;
        for (arg, (col, ty)) in atom.args.iter().zip(&cols) {
            let place = format!("column `{col}` of {}", atom.rel.text);
            match self.body_arg(arg, *ty, &place, mode) {
                Some(code) => args.push(code),
                None => ok = false,
            }
        }
        ok.then(|| format!("{}({})", atom.rel.text, args.join(", ")))
    }

    fn body_arg(&mut self, arg: &Expr, ty: Type, place: &str, mode: &mut Mode) -> Option<String> {
        match arg {
            Expr::Wildcard(_) => Some("_".into()),
            Expr::Var(n) => {
                if let Some(v) = self.scope.get(&n.text).cloned() {
                    let refine = matches!(mode, Mode::Positive);
                    self.join_type(n, &v, ty, refine)?;
                    return Some(match v.kind {
                        Kind::Count => format!("({} as i64)", rust_var(&n.text)),
                        _ => rust_var(&n.text),
                    });
                }
                match mode {
                    Mode::Negative => {
                        self.err(n.pos, Problem::Unbound(n.text.clone()));
                        return None;
                    }
                    Mode::Aggregate(local) => local.push(n.text.clone()),
                    Mode::Positive => {}
                }
                self.scope.insert(
                    n.text.clone(),
                    Var {
                        ty,
                        kind: Kind::Ref,
                    },
                );
                Some(rust_var(&n.text))
            }
            Expr::Str(t) if t.constant().is_none() => {
                self.err(t.pos, Problem::TemplateHere);
                None
            }
            Expr::Int(..) | Expr::Float(..) | Expr::Str(_) => self.constant(arg, ty, place, false),
            _ => {
                self.err(arg.pos(), Problem::BodyArgument);
                None
            }
        }
    }

    /// A bound variable meets a column of type `ty` in an atom of the body.
    fn join_type(&mut self, n: &Name, v: &Var, ty: Type, refine: bool) -> Option<()> {
        let vt = if v.kind == Kind::Count {
            Type::Number
        } else {
            v.ty
        };
        if vt == ty {
            return Some(());
        }
        if vt.is_symbolic() && ty.is_symbolic() && (vt == Type::Symbol || ty == Type::Symbol) {
            // A symbol joined with an action column is an action from here on.
            if refine && vt == Type::Symbol {
                if let Some(var) = self.scope.get_mut(&n.text) {
                    var.ty = ty;
                }
            }
            return Some(());
        }
        self.err(
            n.pos,
            Problem::VariableType {
                var: n.text.clone(),
                first: vt,
                now: ty,
            },
        );
        None
    }

    /// A constant in a column of type `ty`; `defines`: a head may give a
    /// new rule name.
    fn constant(&mut self, e: &Expr, ty: Type, place: &str, defines: bool) -> Option<String> {
        let mismatch = |found: String| Problem::TypeMismatch {
            place: place.to_string(),
            expected: ty,
            found,
        };
        match (e, ty) {
            (Expr::Int(n, _), Type::Number) => Some(int_lit(*n)),
            (Expr::Int(n, _), Type::Float) => Some(format!("F({})", float_lit(*n as f64))),
            (Expr::Float(f, _), Type::Float) => Some(format!("F({})", float_lit(*f))),
            (Expr::Int(n, p), _) => {
                self.err(*p, mismatch(format!("number {n}")));
                None
            }
            (Expr::Float(f, p), _) => {
                self.err(*p, mismatch(format!("float {f:?}")));
                None
            }
            (Expr::Str(t), _) => {
                let s = t.constant().unwrap_or_default();
                if ty == Type::Text {
                    return Some(format!("String::from({s:?})"));
                }
                if !ty.is_symbolic() {
                    self.err(t.pos, mismatch(format!("symbol {s:?}")));
                    return None;
                }
                // A head gives rule names; every other name is checked.
                if !(defines && ty == Type::Rule) {
                    self.known_name(&s, ty, t.pos)?;
                }
                Some(format!("{s:?}"))
            }
            _ => None,
        }
    }

    /// A name constant of type `ty` must be one the engine (or, for rule
    /// names, a head) knows.
    fn known_name(&mut self, s: &str, ty: Type, pos: Pos) -> Option<()> {
        let known: Vec<String> = match ty {
            Type::Rule => {
                if self.cx.rules.iter().any(|r| glob(r, s)) {
                    return Some(());
                }
                self.cx.rules.to_vec()
            }
            _ => match self.cx.contract.names(ty) {
                None => return Some(()),
                Some(names) if names.iter().any(|n| n == s) => return Some(()),
                Some(names) => names.to_vec(),
            },
        };
        let suggestion = nearest(s, known.iter().map(String::as_str));
        self.err(
            pos,
            Problem::UnknownName {
                ty,
                name: s.to_string(),
                suggestion,
                known,
            },
        );
        None
    }

    fn compare(&mut self, op: CmpOp, lhs: &Expr, rhs: &Expr, pos: Pos) {
        if let (CmpOp::Eq, Expr::Var(v)) = (op, lhs) {
            if !self.scope.contains_key(&v.text) {
                return self.bind(v, rhs);
            }
        }
        let (Some(l), Some(r)) = (self.expr(lhs), self.expr(rhs)) else {
            return;
        };
        if let Some(code) = self.comparison(op, &l, &r, pos) {
            self.items.push(format!("if {code}"));
        }
    }

    fn comparison(&mut self, op: CmpOp, l: &Val, r: &Val, pos: Pos) -> Option<String> {
        let eq = matches!(op, CmpOp::Eq | CmpOp::Ne);
        let o = op.rust();
        if l.ty.is_numeric() && r.ty.is_numeric() && l.text.is_none() && r.text.is_none() {
            if l.ty == Type::Number && r.ty == Type::Number {
                return Some(format!("{} {o} {}", l.code, r.code));
            }
            let (a, b) = (to_f64(l), to_f64(r));
            // Equality of floats is that of the columns (F): -0 = 0.
            return Some(if eq {
                format!("F({a}) {o} F({b})")
            } else {
                format!("{a} {o} {b}")
            });
        }
        let named = |v: &Val| v.ty.is_symbolic() || v.ty == Type::Text || v.text.is_some();
        let mismatch = |this: &mut Self| {
            this.err(
                pos,
                Problem::CompareTypes {
                    lhs: l.what.clone(),
                    rhs: r.what.clone(),
                },
            );
            None
        };
        if !(named(l) && named(r)) {
            return mismatch(self);
        }
        // A constant takes the type of what it meets, and is checked as one.
        match (&l.text, &r.text) {
            (Some(s), None) => self.known_name(s, r.ty, pos)?,
            (None, Some(s)) => self.known_name(s, l.ty, pos)?,
            _ => {}
        }
        let compatible = l.text.is_some()
            || r.text.is_some()
            || l.ty == r.ty
            || (l.ty.is_symbolic()
                && r.ty.is_symbolic()
                && (l.ty == Type::Symbol || r.ty == Type::Symbol));
        if !compatible {
            return mismatch(self);
        }
        if !eq {
            let ty = if l.text.is_some() { r.ty } else { l.ty };
            self.err(
                pos,
                Problem::OrderType {
                    op: op.text().into(),
                    ty,
                },
            );
            return None;
        }
        Some(format!("{} {o} {}", l.code, r.code))
    }

    /// `x = expr` for an `x` not bound yet.
    fn bind(&mut self, v: &Name, rhs: &Expr) {
        if let Expr::Param(p) = rhs {
            if self.check_param(p) {
                self.items
                    .push(format!("param({:?}, {})", p.text, rust_var(&v.text)));
            }
            self.params
                .entry(p.text.clone())
                .or_insert_with(|| rust_var(&v.text));
            self.scope.insert(
                v.text.clone(),
                Var {
                    ty: Type::Float,
                    kind: Kind::Ref,
                },
            );
            return;
        }
        let Some(val) = self.expr(rhs) else { return };
        let (ty, value) = match (val.ty, &val.text) {
            (_, Some(_)) => (Type::Symbol, val.code.clone()),
            (Type::Float, _) => (Type::Float, format!("F({})", val.code)),
            (Type::Text, _) => (Type::Text, format!("{}.to_string()", val.code)),
            (ty, _) => (ty, val.code.clone()),
        };
        self.items
            .push(format!("let {} = {value}", rust_var(&v.text)));
        self.scope.insert(
            v.text.clone(),
            Var {
                ty,
                kind: Kind::Value,
            },
        );
    }

    fn aggregate(&mut self, var: &Name, func: AggFn, over: Option<&Name>, atom: &Atom) {
        self.uses.push((atom.rel.text.clone(), true, atom.rel.pos));
        if self.scope.contains_key(&var.text) {
            self.err(var.pos, Problem::AggregateBound(var.text.clone()));
            return;
        }
        let mut mode = Mode::Aggregate(Vec::new());
        let code = self.atom(atom, &mut mode);
        let Mode::Aggregate(local) = mode else { return };
        let over_var = over.map(|o| (o, self.scope.get(&o.text).cloned()));
        for name in &local {
            self.scope.remove(name);
        }
        let Some(code) = code else { return };
        let (call, var_info) = match over_var {
            None => (
                "count()".to_string(),
                Var {
                    ty: Type::Number,
                    kind: Kind::Count,
                },
            ),
            Some((o, info)) => {
                if !local.contains(&o.text) {
                    let problem = if info.is_some() {
                        Problem::AggregateBound(o.text.clone())
                    } else {
                        Problem::AggregateVariable {
                            var: o.text.clone(),
                            relation: atom.rel.text.clone(),
                        }
                    };
                    self.err(o.pos, problem);
                    return;
                }
                let ty = info.map_or(Type::Number, |i| i.ty);
                if !ty.is_numeric() {
                    self.err(
                        o.pos,
                        Problem::AggregateType {
                            func: func.name().into(),
                            var: o.text.clone(),
                            ty,
                        },
                    );
                    return;
                }
                (
                    format!("{}({})", func.name(), rust_var(&o.text)),
                    Var {
                        ty,
                        kind: Kind::Value,
                    },
                )
            }
        };
        self.items
            .push(format!("agg {} = {call} in {code}", rust_var(&var.text)));
        self.scope.insert(var.text.clone(), var_info);
    }

    /// A value in an expression.
    fn expr(&mut self, e: &Expr) -> Option<Val> {
        match e {
            Expr::Var(n) => {
                let Some(v) = self.scope.get(&n.text).cloned() else {
                    self.err(n.pos, Problem::Unbound(n.text.clone()));
                    return None;
                };
                let r = rust_var(&n.text);
                let code = match (v.ty, v.kind) {
                    (_, Kind::Count) => format!("({r} as i64)"),
                    (Type::Float, _) => format!("{r}.0"),
                    (Type::Text, _) => format!("{r}.as_str()"),
                    (_, Kind::Ref) => format!("(*{r})"),
                    (_, _) => r,
                };
                Some(Val {
                    ty: v.ty,
                    code,
                    text: None,
                    what: format!("`{}`, {}", n.text, v.ty.article()),
                })
            }
            Expr::Int(n, _) => Some(Val {
                ty: Type::Number,
                code: int_lit(*n),
                text: None,
                what: format!("number {n}"),
            }),
            Expr::Float(f, _) => Some(Val {
                ty: Type::Float,
                code: float_lit(*f),
                text: None,
                what: format!("float {f:?}"),
            }),
            Expr::Str(t) => match t.constant() {
                Some(s) => Some(Val {
                    ty: Type::Symbol,
                    code: format!("{s:?}"),
                    what: format!("{s:?}"),
                    text: Some(s),
                }),
                None => {
                    self.err(t.pos, Problem::TemplateHere);
                    None
                }
            },
            Expr::Param(p) => {
                let var = self.params.get(&p.text).cloned()?;
                Some(Val {
                    ty: Type::Float,
                    code: format!("{var}.0"),
                    text: None,
                    what: format!("`${}`, a float", p.text),
                })
            }
            Expr::Wildcard(p) => {
                self.err(*p, Problem::Wildcard);
                None
            }
            Expr::Neg(a, _) => {
                let a = self.numeric(a)?;
                let code = match a.ty {
                    Type::Float => format!("(-{})", a.code),
                    _ => format!("i64::wrapping_neg({})", a.code),
                };
                Some(Val { code, ..a })
            }
            Expr::Abs(a, _) => {
                let a = self.numeric(a)?;
                let code = match a.ty {
                    Type::Float => format!("f64::abs({})", a.code),
                    _ => format!("i64::wrapping_abs({})", a.code),
                };
                Some(Val { code, ..a })
            }
            Expr::Binary(op, a, b, _) => {
                let (a, b) = (self.numeric(a), self.numeric(b));
                let (a, b) = (a?, b?);
                if a.ty == Type::Number && b.ty == Type::Number {
                    let f = match op {
                        BinOp::Add => "i64::wrapping_add",
                        BinOp::Sub => "i64::wrapping_sub",
                        BinOp::Mul => "i64::wrapping_mul",
                        BinOp::Div => "crate::policy::div_i64",
                    };
                    return Some(Val {
                        ty: Type::Number,
                        code: format!("{f}({}, {})", a.code, b.code),
                        text: None,
                        what: "a number computed here".into(),
                    });
                }
                Some(Val {
                    ty: Type::Float,
                    code: format!("({} {} {})", to_f64(&a), op.rust(), to_f64(&b)),
                    text: None,
                    what: "a float computed here".into(),
                })
            }
        }
    }

    fn numeric(&mut self, e: &Expr) -> Option<Val> {
        let v = self.expr(e)?;
        if v.ty.is_numeric() && v.text.is_none() {
            return Some(v);
        }
        let ty = if v.text.is_some() { Type::Symbol } else { v.ty };
        self.err(e.pos(), Problem::ArithmeticType { ty });
        None
    }

    fn head(&mut self, atom: &Atom) -> Option<String> {
        let cols = self.decl_of(atom)?;
        if let Some(rel) = self.cx.decls.get(&atom.rel.text) {
            if rel.input {
                self.err(atom.rel.pos, Problem::DerivesInput(rel.name.clone()));
                return None;
            }
        }
        let mut args = Vec::new();
        let mut ok = true;
        for (arg, (col, ty)) in atom.args.iter().zip(&cols) {
            let place = format!("column `{col}` of {}", atom.rel.text);
            match self.head_arg(arg, *ty, &place) {
                Some(code) => args.push(code),
                None => ok = false,
            }
        }
        ok.then(|| format!("{}({})", atom.rel.text, args.join(", ")))
    }

    fn head_arg(&mut self, arg: &Expr, ty: Type, place: &str) -> Option<String> {
        let mismatch = |found: String| Problem::TypeMismatch {
            place: place.to_string(),
            expected: ty,
            found,
        };
        match arg {
            Expr::Var(n) => {
                let Some(v) = self.scope.get(&n.text).cloned() else {
                    self.err(n.pos, Problem::HeadUnbound(n.text.clone()));
                    return None;
                };
                let r = rust_var(&n.text);
                let vt = if v.kind == Kind::Count {
                    Type::Number
                } else {
                    v.ty
                };
                let fits = vt == ty || (ty == Type::Symbol && vt.is_symbolic());
                match (v.kind, vt, ty) {
                    (Kind::Count, _, Type::Number) => Some(format!("({r} as i64)")),
                    (Kind::Count, _, Type::Float) => Some(format!("F(({r} as i64) as f64)")),
                    (Kind::Ref, Type::Number, Type::Float) => Some(format!("F((*{r}) as f64)")),
                    (_, Type::Number, Type::Float) => Some(format!("F({r} as f64)")),
                    _ if fits => Some(r),
                    _ => {
                        self.err(n.pos, mismatch(format!("`{}`, {}", n.text, vt.article())));
                        None
                    }
                }
            }
            Expr::Wildcard(p) => {
                self.err(*p, Problem::Wildcard);
                None
            }
            Expr::Str(t) if t.constant().is_none() => self.template(t, ty, place),
            Expr::Int(..) | Expr::Float(..) | Expr::Str(_) => self.constant(arg, ty, place, true),
            _ => {
                let v = self.expr(arg)?;
                match (v.ty, ty) {
                    (Type::Number, Type::Number) => Some(v.code),
                    (Type::Number | Type::Float, Type::Float) => Some(format!("F({})", to_f64(&v))),
                    _ => {
                        self.err(arg.pos(), mismatch(v.what));
                        None
                    }
                }
            }
        }
    }

    /// A string with holes: `format!` for text, interned for a name.
    fn template(&mut self, t: &Template, ty: Type, place: &str) -> Option<String> {
        if !matches!(ty, Type::Text | Type::Symbol | Type::Rule) {
            self.err(
                t.pos,
                Problem::TemplateType {
                    place: place.to_string(),
                    ty,
                },
            );
            return None;
        }
        let mut fmt = String::new();
        let mut args = Vec::new();
        for part in &t.parts {
            match part {
                Part::Text(s) => fmt.push_str(&s.replace('{', "{{").replace('}', "}}")),
                Part::Hole { var, format } => {
                    fmt.push_str("{}");
                    let Some(v) = self.scope.get(&var.text).cloned() else {
                        self.err(var.pos, Problem::HeadUnbound(var.text.clone()));
                        continue;
                    };
                    let r = rust_var(&var.text);
                    let float = v.ty == Type::Float && v.kind != Kind::Count;
                    args.push(match (float, format, v.kind) {
                        (true, HoleFormat::Plain, _) => format!("{r}.0"),
                        (true, HoleFormat::Default, Kind::Ref) => format!("fmt2(*{r})"),
                        (true, HoleFormat::Default, _) => format!("fmt2({r})"),
                        (false, HoleFormat::Plain, _) => {
                            self.err(
                                var.pos,
                                Problem::PlainNotFloat {
                                    var: var.text.clone(),
                                    ty: v.ty,
                                },
                            );
                            continue;
                        }
                        (false, HoleFormat::Default, _) => r,
                    });
                }
            }
        }
        let call = if args.is_empty() {
            format!("format!({fmt:?})")
        } else {
            format!("format!({fmt:?}, {})", args.join(", "))
        };
        Some(if ty == Type::Text {
            call
        } else {
            format!("intern(&{call})")
        })
    }
}

fn to_f64(v: &Val) -> String {
    if v.ty == Type::Number {
        format!("({} as f64)", v.code)
    } else {
        v.code.clone()
    }
}
