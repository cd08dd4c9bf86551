//! geosem-dl: the rule language of rules/policy.dl, a Datalog in the style
//! of Souffle, checked in its own terms and compiled to an [ascent]
//! program. The engine's build script calls [`compile`]; the Rust it gets
//! back is an implementation detail nobody has to read.
//!
//! ```text
//! .decl det(id: number, class: symbol, confidence: float, area: area, x: float)
//! .input det
//! .decl target_glimpse(id: number, area: area, confidence: float)
//! .output target_glimpse
//! target_glimpse(id, a, c) :- det(id, cls, c, a, _), target_class(cls), c >= $glimpse_confidence.
//! candidate(90, "forward", "approach_target", c, "target det #{id} conf {c} ahead in {a}") :- ...
//! ```
//!
//! - Column types: `number` (an integer), `float`, `symbol` (a name),
//!   `text` (free text, explanations), and the engine's closed sets of
//!   names, which are symbols whose constants are checked: `action`,
//!   `outcome`, `plan`, `area`, `rule` (a rule name of a `candidate` head).
//! - `.input r`: the engine or a knowledge query fills `r`; `.output r`:
//!   the engine (or a test) reads it. The engine's own list of what it
//!   fills and reads ([`Contract`]) is checked against these.
//! - A body is read left to right: atoms, `!atom`, comparisons (`=`, `!=`,
//!   `<`, `<=`, `>`, `>=`), bindings (`x = expr`, for an `x` not bound yet)
//!   and aggregates (`n = count : { r(x, _) }`, `s = sum w : { r(_, w) }`,
//!   `max`, `min`). Arithmetic is `+ - * /` and `abs(..)`; where a number
//!   meets a float it is widened to a float. Evaluation keeps the order as
//!   written (`b * s / n` is `(b * s) / n`), so results are bit for bit
//!   those of the same formula in Rust.
//! - `$name` is the engine parameter `name`: a `param(name, value)` atom
//!   placed just before the first body item that uses it (after the last,
//!   when only the head uses it). No such parameter: the rule does not fire.
//! - A string in a head is a template: `{x}` prints variable `x` (floats
//!   with two decimals, `inf` for infinity), `{x:plain}` prints a float as
//!   Rust does (`5`, `0.25`). A template in a symbol or rule column makes a
//!   name (`"continue_{plan}"`; the rule names it makes read `continue_*`).
//! - A number divided by a number is a number (`7 / 2` is 3). Integer
//!   arithmetic wraps on overflow and a division by 0 gives 0: no input
//!   makes a decision panic.
//!
//! [ascent]: https://docs.rs/ascent

mod ast;
mod check;
mod error;
mod gen;
pub mod interp;
mod lex;
mod parse;
mod rule;
mod suggest;

pub use check::Relation;
pub use error::{CompileError, Diagnostic, Pos, Problem};
pub use gen::Compiled;

/// The type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Type {
    Number,
    Float,
    Symbol,
    Text,
    /// An action of the robot, or a plan the engine expands (`bypass`).
    Action,
    /// What became of the last action (`moved`, `blocked`, `start`).
    Outcome,
    /// A kind of plan (`bypass`, `backtrack`).
    Plan,
    /// A scene area of the view (`left`, `middle`, `right`).
    Area,
    /// The name of a rule: a name a `candidate` head gives.
    Rule,
}

impl Type {
    pub const ALL: [Type; 9] = [
        Type::Number,
        Type::Float,
        Type::Symbol,
        Type::Text,
        Type::Action,
        Type::Outcome,
        Type::Plan,
        Type::Area,
        Type::Rule,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Type::Number => "number",
            Type::Float => "float",
            Type::Symbol => "symbol",
            Type::Text => "text",
            Type::Action => "action",
            Type::Outcome => "outcome",
            Type::Plan => "plan",
            Type::Area => "area",
            Type::Rule => "rule",
        }
    }

    pub fn from_name(name: &str) -> Option<Type> {
        Type::ALL.into_iter().find(|t| t.name() == name)
    }

    /// "a float", "an action".
    pub fn article(self) -> String {
        let n = self.name();
        match self {
            Type::Action | Type::Outcome | Type::Area => format!("an {n}"),
            Type::Rule => "a rule name".into(),
            _ => format!("a {n}"),
        }
    }

    /// A name: a symbol, or one of the engine's sets of names.
    pub fn is_symbolic(self) -> bool {
        !matches!(self, Type::Number | Type::Float | Type::Text)
    }

    pub fn is_numeric(self) -> bool {
        matches!(self, Type::Number | Type::Float)
    }

    /// The Rust type of the column in the generated program (the names of
    /// engine/src/policy.rs).
    pub fn rust(self) -> &'static str {
        match self {
            Type::Number => "i64",
            Type::Float => "F",
            Type::Text => "Text",
            _ => "Sym",
        }
    }
}

/// What the engine expects of the rules: the names it knows, the relations
/// it fills and the relations it reads. The engine's build script gives it.
#[derive(Debug, Clone, Default)]
pub struct Contract {
    /// Action names (with the plans the engine expands, `bypass`, `backtrack`).
    pub actions: Vec<String>,
    pub outcomes: Vec<String>,
    pub plans: Vec<String>,
    pub areas: Vec<String>,
    /// The parameters `$name` may read.
    pub params: Vec<String>,
    /// Relations the engine fills, with their column types.
    pub fills: Vec<(String, Vec<Type>)>,
    /// Relations a knowledge query fills (any column types).
    pub queries: Vec<String>,
    /// Relations the engine reads, with their column types.
    pub reads: Vec<(String, Vec<Type>)>,
    /// How the rules say a candidate takes the next step of the plan being
    /// followed: its rule is named this prefix and the plan
    /// (`continue_bypass`), or the prefix and a hole (`continue_{plan}`,
    /// any plan). Every plan a head starts needs such a rule, and a rule
    /// named with the prefix must name a plan. Empty: the engine has no
    /// plans to follow.
    pub continue_prefix: String,
}

impl Contract {
    /// The names a constant of type `ty` must be one of (none: any name).
    fn names(&self, ty: Type) -> Option<&[String]> {
        match ty {
            Type::Action => Some(&self.actions),
            Type::Outcome => Some(&self.outcomes),
            Type::Plan => Some(&self.plans),
            Type::Area => Some(&self.areas),
            _ => None,
        }
    }
}

/// Compile the rules `source` (read from `file`, for messages) against the
/// engine's `contract`.
pub fn compile(file: &str, source: &str, contract: &Contract) -> Result<Compiled, CompileError> {
    let fail = |diagnostics: Vec<Diagnostic>| CompileError {
        file: file.to_string(),
        diagnostics,
    };
    let tokens = lex::lex(source).map_err(|d| fail(vec![d]))?;
    let items = parse::parse(&tokens).map_err(|d| fail(vec![d]))?;
    check::check(file, &items, contract).map_err(fail)
}

/// Check the rules `source` as [`compile`] does (the same errors), and make
/// them a program to interpret ([`interp::Program::run`]) instead of Rust.
pub fn interpret(
    file: &str,
    source: &str,
    contract: &Contract,
) -> Result<interp::Program, CompileError> {
    let fail = |diagnostics: Vec<Diagnostic>| CompileError {
        file: file.to_string(),
        diagnostics,
    };
    let tokens = lex::lex(source).map_err(|d| fail(vec![d]))?;
    let items = parse::parse(&tokens).map_err(|d| fail(vec![d]))?;
    let compiled = check::check(file, &items, contract).map_err(fail)?;
    Ok(interp::Program::new(
        &items,
        compiled.relations,
        compiled.rules,
    ))
}
