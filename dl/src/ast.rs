//! The parsed rules file, before any check: what was written, where.

use crate::error::Pos;
use crate::Type;

/// A name as written, with its position.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Name {
    pub text: String,
    pub pos: Pos,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Item {
    Decl(Decl),
    /// `.input name`
    Input(Name),
    /// `.output name`
    Output(Name),
    /// A rule, or a fact (a rule without a body).
    Rule(Rule),
}

/// `.decl name(column: type, ...)`
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Decl {
    pub name: Name,
    pub columns: Vec<Column>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Column {
    pub name: Name,
    pub ty: Type,
}

/// `head :- body.` or the fact `head.`
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rule {
    pub head: Atom,
    pub body: Vec<Literal>,
}

/// `relation(arg, ...)`
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Atom {
    pub rel: Name,
    pub args: Vec<Expr>,
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Literal {
    Atom(Atom),
    /// `!atom`
    Not(Atom),
    /// `lhs op rhs`; `x = expr` with `x` not bound yet binds `x`.
    Compare {
        op: CmpOp,
        lhs: Expr,
        rhs: Expr,
        pos: Pos,
    },
    /// `var = count : { atom }`, `var = sum x : { atom }` (also max, min).
    Aggregate {
        var: Name,
        func: AggFn,
        /// The aggregated variable (none for count).
        over: Option<Name>,
        atom: Atom,
        pos: Pos,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CmpOp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

impl CmpOp {
    pub(crate) fn rust(self) -> &'static str {
        match self {
            CmpOp::Eq => "==",
            CmpOp::Ne => "!=",
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        }
    }
    pub(crate) fn text(self) -> &'static str {
        match self {
            CmpOp::Eq => "=",
            other => other.rust(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AggFn {
    Count,
    Sum,
    Max,
    Min,
}

impl AggFn {
    pub(crate) fn name(self) -> &'static str {
        match self {
            AggFn::Count => "count",
            AggFn::Sum => "sum",
            AggFn::Max => "max",
            AggFn::Min => "min",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
}

impl BinOp {
    pub(crate) fn rust(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Expr {
    Var(Name),
    /// `_`
    Wildcard(Pos),
    Int(i64, Pos),
    Float(f64, Pos),
    /// A string: a constant, or in a head a template with holes.
    Str(Template),
    /// `$name`
    Param(Name),
    Neg(Box<Expr>, Pos),
    Binary(BinOp, Box<Expr>, Box<Expr>, Pos),
    /// `abs(expr)`
    Abs(Box<Expr>, Pos),
}

impl Expr {
    pub(crate) fn pos(&self) -> Pos {
        match self {
            Expr::Var(n) | Expr::Param(n) => n.pos,
            Expr::Str(t) => t.pos,
            Expr::Wildcard(p)
            | Expr::Int(_, p)
            | Expr::Float(_, p)
            | Expr::Neg(_, p)
            | Expr::Binary(_, _, _, p)
            | Expr::Abs(_, p) => *p,
        }
    }
}

/// `"target det #{id} conf {c}"`: text and holes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Template {
    pub parts: Vec<Part>,
    pub pos: Pos,
}

impl Template {
    /// The text when it has no holes.
    pub(crate) fn constant(&self) -> Option<String> {
        let mut s = String::new();
        for p in &self.parts {
            match p {
                Part::Text(t) => s.push_str(t),
                Part::Hole { .. } => return None,
            }
        }
        Some(s)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Part {
    Text(String),
    /// `{var}` or `{var:plain}`.
    Hole {
        var: Name,
        format: HoleFormat,
    },
}

/// How a hole prints its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum HoleFormat {
    /// Floats with two decimals (`inf` for infinity), the rest as they are.
    Default,
    /// `{x:plain}`: a float as Rust prints it (`5`, `0.25`): the shortest
    /// text that reads back as the same number.
    Plain,
}
