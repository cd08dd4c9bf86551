//! The rules evaluated without compiling them: a checked rules file run
//! over input facts, bottom-up to the fixpoint, stratum by stratum, with
//! the results the generated ascent program gives (the fast loop of
//! `geosem rules test`: an edit of the rules needs no rebuild).
//!
//! Only a file that passed the checks of [`crate::compile`] is interpreted,
//! so types are known to agree and values can carry their own: a `number`
//! column holds [`Value::Number`], a `float` one [`Value::Float`], every
//! name or text [`Value::Str`]. Where the generated code would widen a
//! number to a float (arithmetic with a float, a float column), so does the
//! interpreter, in the order written.
//!
//! The order of tuples is that of ascent on a program without recursion:
//! each relation in the order its tuples were derived, rules in file order,
//! each body a nested loop over its relations in their order. It matters
//! only to a float `sum`, whose additions keep that order.

use crate::ast::{
    AggFn, Atom, BinOp, CmpOp, Expr, HoleFormat, Item, Literal, Part as TemplatePart, Rule,
};
use crate::check::Relation;
use crate::Type;
use std::cmp::Ordering;
use std::collections::{HashMap, HashSet};
use std::hash::{Hash, Hasher};
use std::sync::Arc;

/// A value of a column.
#[derive(Debug, Clone)]
pub enum Value {
    Number(i64),
    Float(f64),
    /// A name (a symbol, an action, ...) or free text.
    Str(Arc<str>),
}

impl Value {
    pub fn str(s: &str) -> Value {
        Value::Str(Arc::from(s))
    }

    fn type_name(&self) -> &'static str {
        match self {
            Value::Number(_) => "a number",
            Value::Float(_) => "a float",
            Value::Str(_) => "a name or text",
        }
    }

    fn as_f64(&self) -> f64 {
        match self {
            Value::Number(n) => *n as f64,
            Value::Float(f) => *f,
            Value::Str(_) => f64::NAN,
        }
    }
}

/// A float as the generated code's `F` compares it: `-0.0` is `0.0`, every
/// NaN is every NaN.
fn float_key(f: f64) -> u64 {
    if f == 0.0 {
        0
    } else if f.is_nan() {
        u64::MAX
    } else {
        f.to_bits()
    }
}

/// The total order of `F`: equal keys are equal, the rest by `total_cmp`.
fn float_cmp(a: f64, b: f64) -> Ordering {
    if float_key(a) == float_key(b) {
        Ordering::Equal
    } else {
        a.total_cmp(&b)
    }
}

impl PartialEq for Value {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Value::Number(a), Value::Number(b)) => a == b,
            (Value::Float(a), Value::Float(b)) => float_key(*a) == float_key(*b),
            (Value::Str(a), Value::Str(b)) => a == b,
            _ => false,
        }
    }
}
impl Eq for Value {}
impl Hash for Value {
    fn hash<H: Hasher>(&self, state: &mut H) {
        match self {
            Value::Number(n) => (0u8, n).hash(state),
            Value::Float(f) => (1u8, float_key(*f)).hash(state),
            Value::Str(s) => (2u8, s).hash(state),
        }
    }
}

/// The order of a column's values (`max`, `min`): that of `i64`, of `F`.
fn value_cmp(a: &Value, b: &Value) -> Ordering {
    match (a, b) {
        (Value::Number(a), Value::Number(b)) => a.cmp(b),
        (Value::Str(a), Value::Str(b)) => a.cmp(b),
        _ => float_cmp(a.as_f64(), b.as_f64()),
    }
}

/// The input facts do not fit the rules.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    #[error("no input relation `{0}` is declared in the rules")]
    UnknownRelation(String),
    #[error("relation `{relation}`: a row has {found} columns, the relation has {expected}")]
    Arity {
        relation: String,
        expected: usize,
        found: usize,
    },
    #[error("relation `{relation}`, column `{column}`: the rules declare {}, the row gives {found}", expected.article())]
    Type {
        relation: String,
        column: String,
        expected: Type,
        found: &'static str,
    },
}

/// A rules file ready to be interpreted ([`crate::interpret`]).
#[derive(Debug, Clone)]
pub struct Program {
    relations: Vec<Relation>,
    rules: Vec<String>,
    plans: Vec<Plan>,
    /// The column sets each relation is looked up by (all columns: its
    /// full index, always there, at position 0).
    indices: Vec<Vec<Vec<usize>>>,
    /// Groups of rules evaluated together, in ascent's order.
    sccs: Vec<Scc>,
}

#[derive(Debug, Clone)]
struct Scc {
    rules: Vec<usize>,
    /// The relations its rules derive.
    heads: Vec<usize>,
    /// A rule reads a relation the group derives: iterate to the fixpoint.
    looping: bool,
}

/// Every relation after a run.
#[derive(Debug, Clone)]
pub struct Derived {
    names: HashMap<String, usize>,
    tuples: Vec<Vec<Vec<Value>>>,
}

impl Derived {
    /// The tuples of relation `name` (none: no such relation), in the order
    /// they were given or derived.
    pub fn rows(&self, name: &str) -> Option<&[Vec<Value>]> {
        let &i = self.names.get(name)?;
        self.tuples.get(i).map(Vec::as_slice)
    }
}

/// A column of a body atom, as ascent sees it after its desugaring.
#[derive(Debug, Clone)]
enum Col {
    Const(Value),
    /// A variable bound before the atom: part of the lookup key.
    Bound(usize),
    /// The first use of a variable.
    Bind(usize),
    /// A variable used again in the same atom: a check on the tuple.
    Check(usize),
    Wild,
}

/// A body atom: the relation, its columns, and the index it is looked up by.
#[derive(Debug, Clone)]
struct Clause {
    rel: usize,
    cols: Vec<Col>,
    /// Into `Program::indices[rel]`.
    index: usize,
    /// The columns of the lookup key, in column order.
    key: Vec<usize>,
}

#[derive(Debug, Clone)]
enum Ex {
    Var(usize),
    Const(Value),
    Neg(Box<Ex>),
    Abs(Box<Ex>),
    Bin(BinOp, Box<Ex>, Box<Ex>),
}

#[derive(Debug, Clone)]
enum Step {
    Clause(Clause),
    /// ascent's "simple join": the first two atoms of a body, both of plain
    /// variables, joined by iterating one's index on the shared columns
    /// (the one with fewer keys, when `reorderable`) and looking the other up.
    Join {
        a: Clause,
        b: Clause,
        reorderable: bool,
    },
    Test {
        op: CmpOp,
        lhs: Ex,
        rhs: Ex,
    },
    Let {
        var: usize,
        ex: Ex,
    },
    /// An aggregate, or a negation (`!atom`: true when no tuple matches).
    Agg {
        atom: Clause,
        func: Option<AggFn>,
        /// The aggregated variable, and whether its column is a float.
        over: Option<(usize, bool)>,
        var: usize,
    },
}

#[derive(Debug, Clone)]
enum HeadArg {
    Ex(Ex, Type),
    Template(Vec<Piece>),
}

#[derive(Debug, Clone)]
enum Piece {
    Text(String),
    Hole(usize, HoleFormat),
}

#[derive(Debug, Clone)]
struct Plan {
    head: usize,
    args: Vec<HeadArg>,
    steps: Vec<Step>,
    vars: usize,
    /// The relations of the body, in order (ascent's dependency graph).
    reads: Vec<usize>,
}

/// One rule lowered as geosem-dl lowers it to ascent (rule.rs): the same
/// body items in the same order, `$name` read by a `param` atom just before
/// its first use.
struct Planner<'a> {
    index: &'a HashMap<String, usize>,
    relations: &'a [Relation],
    indices: &'a mut Vec<Vec<Vec<usize>>>,
    slots: HashMap<String, usize>,
    bound: HashSet<usize>,
    /// `$name` to the variable holding it.
    params: HashMap<String, usize>,
    items: Vec<Item2>,
}

/// A body item before the simple join is found.
enum Item2 {
    Atom { rel: usize, cols: Vec<Col> },
    Step(Step),
}

impl Planner<'_> {
    fn slot(&mut self, name: &str) -> usize {
        let n = self.slots.len();
        *self.slots.entry(name.to_string()).or_insert(n)
    }

    fn fresh(&mut self) -> usize {
        let n = self.slots.len();
        self.slots.insert(format!(" {n}"), n);
        n
    }

    fn rel(&self, atom: &Atom) -> usize {
        // Checked: every atom names a declared relation.
        self.index.get(&atom.rel.text).copied().unwrap_or(0)
    }

    fn column_type(&self, rel: usize, i: usize) -> Type {
        self.relations
            .get(rel)
            .and_then(|r| r.columns.get(i))
            .map_or(Type::Symbol, |c| c.1)
    }

    /// The index of `rel` on `cols` (registered on first use).
    fn index_of(&mut self, rel: usize, key: &[usize]) -> usize {
        let arity = self.relations.get(rel).map_or(0, |r| r.columns.len());
        if key.len() == arity {
            return 0;
        }
        let list = &mut self.indices[rel];
        match list.iter().position(|k| k == key) {
            Some(i) => i,
            None => {
                list.push(key.to_vec());
                list.len() - 1
            }
        }
    }

    fn clause(&mut self, rel: usize, cols: Vec<Col>) -> Clause {
        let key: Vec<usize> = cols
            .iter()
            .enumerate()
            .filter(|(_, c)| matches!(c, Col::Const(_) | Col::Bound(_)))
            .map(|(i, _)| i)
            .collect();
        let index = self.index_of(rel, &key);
        Clause {
            rel,
            cols,
            index,
            key,
        }
    }

    /// The columns of a body atom; `local` collects the variables it binds.
    fn cols(&mut self, atom: &Atom, rel: usize, local: &mut Vec<usize>) -> Vec<Col> {
        let mut cols = Vec::new();
        let mut here: HashSet<usize> = HashSet::new();
        for (i, arg) in atom.args.iter().enumerate() {
            let ty = self.column_type(rel, i);
            cols.push(match arg {
                Expr::Var(n) => {
                    let s = self.slot(&n.text);
                    if here.contains(&s) {
                        Col::Check(s)
                    } else if self.bound.contains(&s) {
                        Col::Bound(s)
                    } else {
                        here.insert(s);
                        local.push(s);
                        Col::Bind(s)
                    }
                }
                Expr::Int(n, _) => Col::Const(widen(Value::Number(*n), ty)),
                Expr::Float(f, _) => Col::Const(Value::Float(*f)),
                Expr::Str(t) => Col::Const(Value::str(&t.constant().unwrap_or_default())),
                _ => Col::Wild,
            });
        }
        for s in &here {
            self.bound.insert(*s);
        }
        cols
    }

    fn ex(&mut self, e: &Expr) -> Ex {
        match e {
            Expr::Var(n) => Ex::Var(self.slot(&n.text)),
            Expr::Int(n, _) => Ex::Const(Value::Number(*n)),
            Expr::Float(f, _) => Ex::Const(Value::Float(*f)),
            Expr::Str(t) => Ex::Const(Value::str(&t.constant().unwrap_or_default())),
            // Read before (`read_param`): the variable of its `param` atom.
            Expr::Param(p) => match self.params.get(&p.text) {
                Some(&s) => Ex::Var(s),
                None => Ex::Const(Value::Float(f64::NAN)),
            },
            Expr::Neg(a, _) => Ex::Neg(Box::new(self.ex(a))),
            Expr::Abs(a, _) => Ex::Abs(Box::new(self.ex(a))),
            Expr::Binary(op, a, b, _) => Ex::Bin(*op, Box::new(self.ex(a)), Box::new(self.ex(b))),
            Expr::Wildcard(_) => Ex::Const(Value::Number(0)),
        }
    }

    /// `param("name", var)`, binding `var`.
    fn param_atom(&mut self, name: &str, var: usize) {
        let rel = self.index.get("param").copied().unwrap_or(0);
        self.bound.insert(var);
        self.items.push(Item2::Atom {
            rel,
            cols: vec![Col::Const(Value::str(name)), Col::Bind(var)],
        });
    }

    fn read_param(&mut self, p: &str) {
        if self.params.contains_key(p) {
            return;
        }
        let var = self.slot(&format!("$ {p}"));
        self.param_atom(p, var);
        self.params.insert(p.to_string(), var);
    }

    fn literal(&mut self, lit: &Literal) {
        if let Literal::Compare { lhs, rhs, op, .. } = lit {
            let binds_param = *op == CmpOp::Eq
                && matches!((lhs, rhs), (Expr::Var(v), Expr::Param(_)) if !self.is_bound(&v.text));
            if !binds_param {
                let mut ps = Vec::new();
                params_of(lhs, &mut ps);
                params_of(rhs, &mut ps);
                for p in ps {
                    self.read_param(&p);
                }
            }
        }
        match lit {
            Literal::Atom(a) => {
                let rel = self.rel(a);
                let cols = self.cols(a, rel, &mut Vec::new());
                self.items.push(Item2::Atom { rel, cols });
            }
            Literal::Not(a) => {
                let rel = self.rel(a);
                let cols = self.cols(a, rel, &mut Vec::new());
                let atom = self.clause(rel, cols);
                let var = self.fresh();
                self.items.push(Item2::Step(Step::Agg {
                    atom,
                    func: None,
                    over: None,
                    var,
                }));
            }
            Literal::Compare { op, lhs, rhs, .. } => {
                if let (CmpOp::Eq, Expr::Var(v)) = (op, lhs) {
                    if !self.is_bound(&v.text) {
                        let s = self.slot(&v.text);
                        if let Expr::Param(p) = rhs {
                            self.param_atom(&p.text, s);
                            self.params.entry(p.text.clone()).or_insert(s);
                            return;
                        }
                        let ex = self.ex(rhs);
                        self.bound.insert(s);
                        self.items.push(Item2::Step(Step::Let { var: s, ex }));
                        return;
                    }
                }
                let step = Step::Test {
                    op: *op,
                    lhs: self.ex(lhs),
                    rhs: self.ex(rhs),
                };
                self.items.push(Item2::Step(step));
            }
            Literal::Aggregate {
                var,
                func,
                over,
                atom,
                ..
            } => {
                let rel = self.rel(atom);
                let mut local = Vec::new();
                let cols = self.cols(atom, rel, &mut local);
                let over = over.as_ref().map(|o| {
                    let s = self.slot(&o.text);
                    let float = atom
                        .args
                        .iter()
                        .position(|a| matches!(a, Expr::Var(n) if n.text == o.text))
                        .is_some_and(|i| self.column_type(rel, i) == Type::Float);
                    (s, float)
                });
                // Variables new in the aggregate are its own.
                for s in local {
                    self.bound.remove(&s);
                }
                let atom = self.clause(rel, cols);
                let v = self.slot(&var.text);
                self.bound.insert(v);
                self.items.push(Item2::Step(Step::Agg {
                    atom,
                    func: Some(*func),
                    over,
                    var: v,
                }));
            }
        }
    }

    fn is_bound(&self, name: &str) -> bool {
        self.slots.get(name).is_some_and(|s| self.bound.contains(s))
    }

    fn head_arg(&mut self, e: &Expr, ty: Type) -> HeadArg {
        match e {
            Expr::Str(t) if t.constant().is_none() => HeadArg::Template(
                t.parts
                    .iter()
                    .map(|p| match p {
                        TemplatePart::Text(s) => Piece::Text(s.clone()),
                        TemplatePart::Hole { var, format } => {
                            Piece::Hole(self.slot(&var.text), *format)
                        }
                    })
                    .collect(),
            ),
            _ => HeadArg::Ex(self.ex(e), ty),
        }
    }

    /// The body items as steps: the first two atoms a simple join when
    /// ascent makes them one (ascent_hir's `first_two_clauses_simple`).
    fn steps(&mut self) -> Vec<Step> {
        let items = std::mem::take(&mut self.items);
        let first = items.iter().position(|i| matches!(i, Item2::Atom { .. }));
        let mut join = None;
        if let Some(f) = first {
            if let (Item2::Atom { rel: ra, cols: ca }, Some(Item2::Atom { rel: rb, cols: cb })) =
                (&items[f], items.get(f + 1))
            {
                join = self.simple_join(*ra, ca, *rb, cb, &items[..f]);
            }
        }
        let mut steps = Vec::new();
        let mut skip = None;
        for (i, item) in items.into_iter().enumerate() {
            if Some(i) == skip {
                continue;
            }
            match item {
                Item2::Atom { rel, cols } => {
                    if Some(i) == first {
                        if let Some(j) = join.take() {
                            steps.push(j);
                            skip = Some(i + 1);
                            continue;
                        }
                    }
                    steps.push(Step::Clause(self.clause(rel, cols)));
                }
                Item2::Step(s) => steps.push(s),
            }
        }
        steps
    }

    fn simple_join(
        &mut self,
        ra: usize,
        ca: &[Col],
        rb: usize,
        cb: &[Col],
        before: &[Item2],
    ) -> Option<Step> {
        let plain = |c: &Col| !matches!(c, Col::Const(_));
        if !ca.iter().all(plain) || !cb.iter().all(plain) {
            return None;
        }
        // The first atom may use no variable bound before it.
        if ca.iter().any(|c| matches!(c, Col::Bound(_))) {
            return None;
        }
        // The second may not use one variable twice.
        let bound_b: Vec<usize> = cb
            .iter()
            .filter_map(|c| match c {
                Col::Bound(s) => Some(*s),
                _ => None,
            })
            .collect();
        let unique: HashSet<usize> = bound_b.iter().copied().collect();
        if unique.len() != bound_b.len() {
            return None;
        }
        // Variables bound before the first atom (lets, aggregates).
        let pre: HashSet<usize> = before
            .iter()
            .filter_map(|i| match i {
                Item2::Step(Step::Let { var, .. }) | Item2::Step(Step::Agg { var, .. }) => {
                    Some(*var)
                }
                _ => None,
            })
            .collect();
        let reorderable = !bound_b.iter().any(|s| pre.contains(s));
        let key_a: Vec<usize> = ca
            .iter()
            .enumerate()
            .filter(|(_, c)| matches!(c, Col::Bind(s) if unique.contains(s)))
            .map(|(i, _)| i)
            .collect();
        let index_a = self.index_of(ra, &key_a);
        let a = Clause {
            rel: ra,
            cols: ca.to_vec(),
            index: index_a,
            key: key_a,
        };
        let b = self.clause(rb, cb.to_vec());
        Some(Step::Join { a, b, reorderable })
    }
}

/// The parameters an expression reads, in the order written.
fn params_of(e: &Expr, out: &mut Vec<String>) {
    match e {
        Expr::Param(n) => out.push(n.text.clone()),
        Expr::Neg(a, _) | Expr::Abs(a, _) => params_of(a, out),
        Expr::Binary(_, a, b, _) => {
            params_of(a, out);
            params_of(b, out);
        }
        _ => {}
    }
}

/// A number where the column is a float is widened, as the generated code
/// writes `F(n as f64)`.
fn widen(v: Value, ty: Type) -> Value {
    match (v, ty) {
        (Value::Number(n), Type::Float) => Value::Float(n as f64),
        (v, _) => v,
    }
}

fn plan(
    rule: &Rule,
    index: &HashMap<String, usize>,
    relations: &[Relation],
    indices: &mut Vec<Vec<Vec<usize>>>,
) -> Plan {
    let mut p = Planner {
        index,
        relations,
        indices,
        slots: HashMap::new(),
        bound: HashSet::new(),
        params: HashMap::new(),
        items: Vec::new(),
    };
    for lit in &rule.body {
        p.literal(lit);
    }
    // Parameters only the head uses are read after the body.
    let mut head_params = Vec::new();
    for a in &rule.head.args {
        params_of(a, &mut head_params);
    }
    for name in head_params {
        p.read_param(&name);
    }
    let reads: Vec<usize> = p
        .items
        .iter()
        .map(|i| match i {
            Item2::Atom { rel, .. } => *rel,
            Item2::Step(Step::Agg { atom, .. }) => atom.rel,
            Item2::Step(_) => usize::MAX,
        })
        .filter(|&r| r != usize::MAX)
        .collect();
    let steps = p.steps();
    let head = p.rel(&rule.head);
    let args = rule
        .head
        .args
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let ty = p.column_type(head, i);
            p.head_arg(a, ty)
        })
        .collect();
    Plan {
        head,
        args,
        steps,
        vars: p.slots.len(),
        reads,
    }
}

/// ascent's order of the rules: its dependency graph of rules (a rule
/// depends on the rules whose heads its body reads), condensed into
/// strongly connected groups, as ascent_mir builds it with petgraph.
fn sccs(plans: &[Plan]) -> Vec<Scc> {
    use petgraph::graphmap::DiGraphMap;
    let mut heads: HashMap<usize, Vec<usize>> = HashMap::new();
    for (i, p) in plans.iter().enumerate() {
        heads.entry(p.head).or_default().push(i);
    }
    let mut edges = Vec::new();
    for (i, p) in plans.iter().enumerate() {
        for r in &p.reads {
            for &j in heads.get(r).into_iter().flatten() {
                edges.push((j, i));
            }
        }
    }
    let mut graph = DiGraphMap::<usize, ()>::from_edges(&edges);
    for i in 0..plans.len() {
        graph.add_node(i);
    }
    let graph = graph.into_graph::<usize>();
    let condensed = petgraph::algo::condensation(graph, true);
    let groups: Vec<&Vec<usize>> = condensed.node_weights().collect();
    groups
        .into_iter()
        .rev()
        .map(|rules| {
            let mut heads: Vec<usize> = rules.iter().map(|&r| plans[r].head).collect();
            heads.sort_unstable();
            heads.dedup();
            let looping = rules
                .iter()
                .any(|&r| plans[r].reads.iter().any(|x| heads.contains(x)));
            Scc {
                rules: rules.clone(),
                heads,
                looping,
            }
        })
        .collect()
}

impl Program {
    /// `items` must be those of a file that passed the checks (`relations`
    /// its declarations, `rules` its rule names).
    pub(crate) fn new(items: &[Item], relations: Vec<Relation>, rules: Vec<String>) -> Program {
        let index: HashMap<String, usize> = relations
            .iter()
            .enumerate()
            .map(|(i, r)| (r.name.clone(), i))
            .collect();
        let mut indices: Vec<Vec<Vec<usize>>> = relations
            .iter()
            .map(|r| vec![(0..r.columns.len()).collect()])
            .collect();
        let plans: Vec<Plan> = items
            .iter()
            .filter_map(|it| match it {
                Item::Rule(r) => Some(plan(r, &index, &relations, &mut indices)),
                _ => None,
            })
            .collect();
        let sccs = sccs(&plans);
        Program {
            relations,
            rules,
            plans,
            indices,
            sccs,
        }
    }

    /// Every declared relation, in the order of the file.
    pub fn relations(&self) -> &[Relation] {
        &self.relations
    }

    /// The rule names of the heads, as [`crate::Compiled::rules`].
    pub fn rules(&self) -> &[String] {
        &self.rules
    }

    /// Run the rules over `inputs` (rows of `.input` relations, in the
    /// order the generated program would hold them; a relation may come
    /// more than once) to the fixpoint.
    pub fn run(&self, inputs: &[(String, Vec<Vec<Value>>)]) -> Result<Derived, InputError> {
        let names: HashMap<String, usize> = self
            .relations
            .iter()
            .enumerate()
            .map(|(i, r)| (r.name.clone(), i))
            .collect();
        let mut db = Db {
            rels: self
                .indices
                .iter()
                .map(|list| Rel {
                    tuples: Vec::new(),
                    full: Full::default(),
                    parts: list.iter().skip(1).map(|_| Part::default()).collect(),
                })
                .collect(),
        };
        for (name, rows) in inputs {
            let i = *names
                .get(name)
                .filter(|&&i| self.relations[i].input)
                .ok_or_else(|| InputError::UnknownRelation(name.clone()))?;
            for row in rows {
                let t = checked_row(&self.relations[i], row)?;
                db.rels[i].tuples.push(t);
            }
        }
        // ascent's `update_indices_priv`: every index of the input tuples.
        for (r, rel) in db.rels.iter_mut().enumerate() {
            for (n, t) in rel.tuples.iter().enumerate() {
                rel.full.insert(Key(t.clone()), n);
                for (cols, part) in self.indices[r].iter().skip(1).zip(&mut rel.parts) {
                    part.entry(Key(project(t, cols))).or_default().push(n);
                }
            }
        }
        for scc in &self.sccs {
            self.run_scc(scc, &mut db);
        }
        Ok(Derived {
            names,
            tuples: db.rels.into_iter().map(|r| r.tuples).collect(),
        })
    }

    /// One group of rules, as ascent's generated `run` does it: the heads'
    /// indices start over (what earlier groups derived is the delta), new
    /// tuples go to `new`, and the versions are merged at the end the way
    /// ascent merges them (the order of each index's keys and tuples is
    /// what later joins and sums iterate).
    fn run_scc(&self, scc: &Scc, db: &mut Db) {
        let mut work: HashMap<usize, Versions> = HashMap::new();
        for &h in &scc.heads {
            let rel = &mut db.rels[h];
            work.insert(
                h,
                Versions {
                    delta_full: std::mem::take(&mut rel.full),
                    delta: rel.parts.iter_mut().map(std::mem::take).collect(),
                    total_full: Full::default(),
                    total: rel.parts.iter().map(|_| Part::default()).collect(),
                    new_full: Full::default(),
                    new: rel.parts.iter().map(|_| Part::default()).collect(),
                },
            );
        }
        loop {
            let mut changed = false;
            for &r in &scc.rules {
                let plan = &self.plans[r];
                let mut out = Vec::new();
                {
                    let view = View {
                        db,
                        work: &work,
                        looping: scc.looping,
                    };
                    let mut env = vec![Value::Number(0); plan.vars];
                    Eval {
                        view: &view,
                        plan,
                        out: &mut out,
                    }
                    .steps(0, &mut env);
                }
                let Some(v) = work.get_mut(&plan.head) else {
                    continue;
                };
                let rel = &mut db.rels[plan.head];
                for t in out {
                    let key = Key(t);
                    if v.total_full.contains_key(&key) || v.delta_full.contains_key(&key) {
                        continue;
                    }
                    let n = rel.tuples.len();
                    if let hashbrown::hash_map::RawEntryMut::Vacant(e) =
                        v.new_full.raw_entry_mut().from_key(&key)
                    {
                        e.insert(key.clone(), n);
                        for (cols, part) in self.indices[plan.head].iter().skip(1).zip(&mut v.new) {
                            part.entry(Key(project(&key.0, cols)))
                                .or_insert_with(|| Vec::with_capacity(4))
                                .push(n);
                        }
                        rel.tuples.push(key.0);
                        changed = true;
                    }
                }
            }
            for v in work.values_mut() {
                v.shift();
            }
            if !scc.looping || !changed {
                break;
            }
        }
        if !scc.looping {
            for v in work.values_mut() {
                v.shift();
            }
        }
        for (h, v) in work {
            let rel = &mut db.rels[h];
            rel.full = v.total_full;
            rel.parts = v.total;
        }
    }
}

/// The columns `cols` of `t`.
fn project(t: &[Value], cols: &[usize]) -> Vec<Value> {
    cols.iter().filter_map(|&c| t.get(c).cloned()).collect()
}

type Fx = std::hash::BuildHasherDefault<rustc_hash::FxHasher>;
/// An index on some of the columns: key to the tuples' positions (ascent's
/// `RelIndexType1`, a std HashMap).
type Part = HashMap<Key, Vec<usize>, Fx>;
/// The index on all columns (ascent's full index, a hashbrown map).
type Full = hashbrown::HashMap<Key, usize, Fx>;

/// A key hashed as the generated program hashes the tuple of its columns
/// (`i64`, `F` by its key, `&str`), so that ascent's maps and these keep
/// their keys in the same order.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Key(Vec<Value>);

impl Hash for Key {
    fn hash<H: Hasher>(&self, state: &mut H) {
        for v in &self.0 {
            match v {
                Value::Number(n) => n.hash(state),
                Value::Float(f) => float_key(*f).hash(state),
                Value::Str(s) => s.as_ref().hash(state),
            }
        }
    }
}

struct Rel {
    tuples: Vec<Vec<Value>>,
    full: Full,
    /// In the order of `Program::indices[rel][1..]`.
    parts: Vec<Part>,
}

struct Db {
    rels: Vec<Rel>,
}

/// The three versions of a derived relation's indices while its group runs.
struct Versions {
    total_full: Full,
    total: Vec<Part>,
    delta_full: Full,
    delta: Vec<Part>,
    new_full: Full,
    new: Vec<Part>,
}

impl Versions {
    /// ascent's `merge_delta_to_total_new_to_delta`.
    fn shift(&mut self) {
        move_full(&mut self.delta_full, &mut self.total_full);
        std::mem::swap(&mut self.new_full, &mut self.delta_full);
        for ((d, t), n) in self
            .delta
            .iter_mut()
            .zip(&mut self.total)
            .zip(&mut self.new)
        {
            move_part(d, t);
            std::mem::swap(n, d);
        }
    }
}

/// ascent's `move_index_contents` for `RelIndexType1`.
fn move_part(from: &mut Part, to: &mut Part) {
    use std::collections::hash_map::Entry;
    if from.len() > to.len() {
        std::mem::swap(from, to);
    }
    for (k, mut v) in from.drain() {
        match to.entry(k) {
            Entry::Occupied(e) => {
                let existing = e.into_mut();
                if v.len() > existing.len() {
                    std::mem::swap(&mut v, existing);
                }
                existing.append(&mut v);
            }
            Entry::Vacant(e) => {
                e.insert(v);
            }
        }
    }
}

/// ascent's `move_index_contents` for its full index.
fn move_full(from: &mut Full, to: &mut Full) {
    if from.len() > to.len() {
        std::mem::swap(from, to);
    }
    to.reserve(from.len());
    for (k, v) in from.drain() {
        to.insert(k, v);
    }
}

/// What a rule of a group reads: lower groups' relations as they are, the
/// group's own (when it loops) as its total and delta.
struct View<'a> {
    db: &'a Db,
    work: &'a HashMap<usize, Versions>,
    looping: bool,
}

impl View<'_> {
    fn tuple(&self, rel: usize, n: usize) -> &[Value] {
        &self.db.rels[rel].tuples[n]
    }

    /// The positions of the tuples of `rel` whose key columns (index
    /// `index`) are `key`, in the index's order.
    fn group(&self, rel: usize, index: usize, key: &Key) -> Vec<usize> {
        let mut out = Vec::new();
        let mut from = |full: &Full, parts: &[Part]| {
            if index == 0 {
                out.extend(full.get(key).copied());
            } else if let Some(g) = parts.get(index - 1).and_then(|p| p.get(key)) {
                out.extend(g.iter().copied());
            }
        };
        match self.work.get(&rel) {
            Some(v) if self.looping => {
                from(&v.total_full, &v.total);
                from(&v.delta_full, &v.delta);
            }
            _ => {
                let r = &self.db.rels[rel];
                from(&r.full, &r.parts);
            }
        }
        out
    }

    /// The keys of index `index` of `rel` with their tuples, in the map's
    /// order; and its number of keys (ascent's `len_estimate`).
    fn all(&self, rel: usize, index: usize) -> Vec<(Key, Vec<usize>)> {
        let r = &self.db.rels[rel];
        if index == 0 {
            r.full.iter().map(|(k, &n)| (k.clone(), vec![n])).collect()
        } else {
            r.parts
                .get(index - 1)
                .map(|p| p.iter().map(|(k, g)| (k.clone(), g.clone())).collect())
                .unwrap_or_default()
        }
    }

    fn len(&self, rel: usize, index: usize) -> usize {
        let r = &self.db.rels[rel];
        if index == 0 {
            r.full.len()
        } else {
            r.parts.get(index - 1).map_or(0, |p| p.len())
        }
    }

    /// Does the simple join read only relations of lower groups?
    fn settled(&self, rel: usize) -> bool {
        !(self.looping && self.work.contains_key(&rel))
    }
}

/// A row of an input relation, its values of the declared column types (a
/// number in a float column widened, as the engine's loading does).
fn checked_row(rel: &Relation, row: &[Value]) -> Result<Vec<Value>, InputError> {
    if row.len() != rel.columns.len() {
        return Err(InputError::Arity {
            relation: rel.name.clone(),
            expected: rel.columns.len(),
            found: row.len(),
        });
    }
    row.iter()
        .zip(&rel.columns)
        .map(|(v, (col, ty))| {
            let ok = match (v, ty) {
                (Value::Number(_), Type::Number | Type::Float) => true,
                (Value::Float(_), Type::Float) => true,
                (Value::Str(_), t) => !t.is_numeric(),
                _ => false,
            };
            if ok {
                Ok(widen(v.clone(), *ty))
            } else {
                Err(InputError::Type {
                    relation: rel.name.clone(),
                    column: col.clone(),
                    expected: *ty,
                    found: v.type_name(),
                })
            }
        })
        .collect()
}

/// One rule evaluated over the relations as they are.
struct Eval<'a> {
    view: &'a View<'a>,
    plan: &'a Plan,
    out: &'a mut Vec<Vec<Value>>,
}

impl<'a> Eval<'a> {
    fn key(&self, c: &Clause, env: &[Value]) -> Key {
        Key(c
            .key
            .iter()
            .map(|&i| match &c.cols[i] {
                Col::Const(v) => v.clone(),
                Col::Bound(s) | Col::Bind(s) | Col::Check(s) => env[*s].clone(),
                Col::Wild => Value::Number(0),
            })
            .collect())
    }

    /// Bind the columns of `t` outside the key; false when a check fails.
    fn bind(c: &Clause, t: &[Value], env: &mut [Value]) -> bool {
        for (i, col) in c.cols.iter().enumerate() {
            if let Col::Bind(s) = col {
                if !c.key.contains(&i) {
                    env[*s] = t[i].clone();
                }
            }
        }
        c.cols.iter().zip(t).all(|(col, v)| match col {
            Col::Check(s) => env[*s] == *v,
            _ => true,
        })
    }

    fn steps(&mut self, i: usize, env: &mut Vec<Value>) {
        let (plan, view): (&'a Plan, &'a View<'a>) = (self.plan, self.view);
        let Some(step) = plan.steps.get(i) else {
            if let Some(t) = self.head(env) {
                self.out.push(t);
            }
            return;
        };
        match step {
            Step::Clause(c) => {
                let key = self.key(c, env);
                for n in view.group(c.rel, c.index, &key) {
                    if Self::bind(c, view.tuple(c.rel, n), env) {
                        self.steps(i + 1, env);
                    }
                }
            }
            Step::Join { a, b, reorderable } => {
                if !(view.settled(a.rel) && view.settled(b.rel)) {
                    // A recursive group: no join order to keep.
                    self.nested(a, b, i, env);
                    return;
                }
                let swap = *reorderable && view.len(a.rel, a.index) > view.len(b.rel, b.index);
                let (outer, inner) = if swap { (b, a) } else { (a, b) };
                for (key, group) in view.all(outer.rel, outer.index) {
                    for (&col, v) in outer.key.iter().zip(key.0) {
                        if let Col::Bind(s) | Col::Bound(s) = &outer.cols[col] {
                            env[*s] = v;
                        }
                    }
                    let inner_key = self.key(inner, env);
                    let matches = view.group(inner.rel, inner.index, &inner_key);
                    if matches.is_empty() {
                        continue;
                    }
                    for &n in &group {
                        if !Self::bind(outer, view.tuple(outer.rel, n), env) {
                            continue;
                        }
                        for &m in &matches {
                            if Self::bind(inner, view.tuple(inner.rel, m), env) {
                                self.steps(i + 1, env);
                            }
                        }
                    }
                }
            }
            Step::Test { op, lhs, rhs } => {
                if let (Some(l), Some(r)) = (self.ex(lhs, env), self.ex(rhs, env)) {
                    if compare(*op, &l, &r) {
                        self.steps(i + 1, env);
                    }
                }
            }
            Step::Let { var, ex } => {
                if let Some(v) = self.ex(ex, env) {
                    env[*var] = v;
                    self.steps(i + 1, env);
                }
            }
            Step::Agg {
                atom,
                func,
                over,
                var,
            } => {
                let key = self.key(atom, env);
                let mut scratch = env.clone();
                let mut values = Vec::new();
                let mut count: i64 = 0;
                for n in view.group(atom.rel, atom.index, &key) {
                    if Self::bind(atom, view.tuple(atom.rel, n), &mut scratch) {
                        count += 1;
                        if let Some((o, _)) = over {
                            values.push(scratch[*o].clone());
                        }
                    }
                }
                let result = match (func, over) {
                    (None, _) => (count == 0).then_some(Value::Number(0)),
                    (Some(AggFn::Count), _) | (_, None) => Some(Value::Number(count)),
                    (Some(AggFn::Sum), Some((_, true))) => {
                        Some(Value::Float(values.iter().map(Value::as_f64).sum::<f64>()))
                    }
                    (Some(AggFn::Sum), Some((_, false))) => {
                        Some(Value::Number(values.iter().fold(0i64, |a, v| match v {
                            Value::Number(n) => a.wrapping_add(*n),
                            _ => a,
                        })))
                    }
                    // As `Iterator::max` / `min`: the last of equal maxima,
                    // the first of equal minima.
                    (Some(AggFn::Max), _) => values.into_iter().max_by(value_cmp),
                    (Some(AggFn::Min), _) => values.into_iter().min_by(value_cmp),
                };
                if let Some(v) = result {
                    env[*var] = v;
                    self.steps(i + 1, env);
                }
            }
        }
    }

    /// The two atoms of a join one after the other: every tuple of `a`
    /// (its key columns are not bound yet), then `b` looked up.
    fn nested(&mut self, a: &Clause, b: &Clause, i: usize, env: &mut Vec<Value>) {
        let view = self.view;
        for t in &view.db.rels[a.rel].tuples {
            let fits = a.cols.iter().zip(t).all(|(col, v)| match col {
                Col::Bind(s) => {
                    env[*s] = v.clone();
                    true
                }
                Col::Check(s) => env[*s] == *v,
                _ => true,
            });
            if !fits {
                continue;
            }
            let kb = self.key(b, env);
            for m in view.group(b.rel, b.index, &kb) {
                if Self::bind(b, view.tuple(b.rel, m), env) {
                    self.steps(i + 1, env);
                }
            }
        }
    }

    fn ex(&self, e: &Ex, env: &[Value]) -> Option<Value> {
        Some(match e {
            Ex::Var(s) => env.get(*s)?.clone(),
            Ex::Const(v) => v.clone(),
            Ex::Neg(a) => match self.ex(a, env)? {
                Value::Number(n) => Value::Number(n.wrapping_neg()),
                v => Value::Float(-v.as_f64()),
            },
            Ex::Abs(a) => match self.ex(a, env)? {
                Value::Number(n) => Value::Number(n.wrapping_abs()),
                v => Value::Float(v.as_f64().abs()),
            },
            Ex::Bin(op, a, b) => {
                let (a, b) = (self.ex(a, env)?, self.ex(b, env)?);
                if let (Value::Number(a), Value::Number(b)) = (&a, &b) {
                    let (a, b) = (*a, *b);
                    return Some(Value::Number(match op {
                        BinOp::Add => a.wrapping_add(b),
                        BinOp::Sub => a.wrapping_sub(b),
                        BinOp::Mul => a.wrapping_mul(b),
                        BinOp::Div => a.checked_div(b).unwrap_or(0),
                    }));
                }
                let (a, b) = (a.as_f64(), b.as_f64());
                Value::Float(match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                })
            }
        })
    }

    fn head(&self, env: &[Value]) -> Option<Vec<Value>> {
        self.plan
            .args
            .iter()
            .map(|a| match a {
                HeadArg::Ex(e, ty) => self.ex(e, env).map(|v| widen(v, *ty)),
                HeadArg::Template(pieces) => {
                    let mut s = String::new();
                    for p in pieces {
                        match p {
                            Piece::Text(t) => s.push_str(t),
                            Piece::Hole(v, format) => s.push_str(&hole(env.get(*v)?, *format)),
                        }
                    }
                    Some(Value::str(&s))
                }
            })
            .collect()
    }
}

fn compare(op: CmpOp, l: &Value, r: &Value) -> bool {
    let ord = match (l, r) {
        (Value::Number(a), Value::Number(b)) => Some(a.cmp(b)),
        (Value::Str(a), Value::Str(b)) => {
            let eq = a == b;
            return match op {
                CmpOp::Eq => eq,
                CmpOp::Ne => !eq,
                _ => false,
            };
        }
        _ => {
            let (a, b) = (l.as_f64(), r.as_f64());
            // Equality is that of the columns (`F`), order that of f64.
            match op {
                CmpOp::Eq => return float_key(a) == float_key(b),
                CmpOp::Ne => return float_key(a) != float_key(b),
                _ => a.partial_cmp(&b),
            }
        }
    };
    let Some(ord) = ord else { return false };
    match op {
        CmpOp::Eq => ord == Ordering::Equal,
        CmpOp::Ne => ord != Ordering::Equal,
        CmpOp::Lt => ord == Ordering::Less,
        CmpOp::Le => ord != Ordering::Greater,
        CmpOp::Gt => ord == Ordering::Greater,
        CmpOp::Ge => ord != Ordering::Less,
    }
}

/// A hole of a template: a float with two decimals (`inf` for infinity),
/// or as Rust prints it (`plain`); anything else as it is.
fn hole(v: &Value, format: HoleFormat) -> String {
    match (v, format) {
        (Value::Float(f), HoleFormat::Plain) => f.to_string(),
        (Value::Float(f), HoleFormat::Default) => fmt2(*f),
        (Value::Number(n), _) => n.to_string(),
        (Value::Str(s), _) => s.to_string(),
    }
}

/// The generated code's `fmt2`.
fn fmt2(f: f64) -> String {
    if f.is_infinite() {
        "inf".into()
    } else {
        format!("{f:.2}")
    }
}
