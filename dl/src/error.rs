//! What is wrong with a rules file and where, in the language's terms.

use crate::Type;
use std::fmt;

/// A line and column of the rules file, both from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Pos {
    pub line: u32,
    pub col: u32,
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// One problem at one place.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{pos}: {problem}")]
pub struct Diagnostic {
    pub pos: Pos,
    pub problem: Problem,
}

impl Diagnostic {
    pub fn new(pos: Pos, problem: Problem) -> Diagnostic {
        Diagnostic { pos, problem }
    }
}

/// The rules file did not compile: every problem found, in file order,
/// each as `FILE:LINE:COL: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct CompileError {
    pub file: String,
    pub diagnostics: Vec<Diagnostic>,
}

impl fmt::Display for CompileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{}:{d}", self.file)?;
        }
        Ok(())
    }
}

/// ` (did you mean `x`?)` or nothing.
fn hint(s: &Option<String>) -> String {
    match s {
        Some(s) => format!(" (did you mean `{s}`?)"),
        None => String::new(),
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    // --- characters and syntax
    #[error("a `/*` comment is not closed")]
    UnterminatedComment,
    #[error("a string is not closed on its line")]
    UnterminatedString,
    #[error("unknown escape `\\{0}` in a string (known: \\\" \\\\ \\n \\t)")]
    BadEscape(char),
    #[error("`{0}` is not a number a rule can hold")]
    BadNumber(String),
    #[error("unexpected character `{0}`")]
    BadCharacter(char),
    #[error("expected {expected}, found {found}")]
    Syntax { expected: String, found: String },
    #[error("unknown directive `.{0}` (known: .decl, .input, .output)")]
    UnknownDirective(String),
    #[error("unknown type `{0}`: a column is a number, float, symbol or text, or one of the engine's names: action, outcome, plan, area, rule")]
    UnknownType(String),
    #[error("`==`: equality is written `=`")]
    DoubleEquals,
    #[error("unknown function `{0}`: the only function is `abs`; a relation belongs in the body as an atom")]
    UnknownFunction(String),
    #[error(
        "a hole in a string is `{{name}}` or `{{name:plain}}`; write `{{{{` and `}}}}` for braces"
    )]
    BadHole,
    #[error("unknown hole format `:{0}` (known: `:plain`)")]
    UnknownHoleFormat(String),

    // --- declarations
    #[error("relation `{name}` is declared twice (first at line {first})")]
    DeclaredTwice { name: String, first: u32 },
    #[error("relation `{0}` has no columns: give it one")]
    NoColumns(String),
    #[error("relation `{relation}` has two columns named `{column}`")]
    DuplicateColumn { relation: String, column: String },
    #[error("`{0}` cannot name a relation: it is a keyword of the Rust the rules compile to")]
    ReservedName(String),
    #[error("`.{directive} {relation}` is written twice")]
    DirectiveTwice { directive: String, relation: String },

    // --- names
    #[error("unknown relation `{name}`{}", hint(.suggestion))]
    UnknownRelation {
        name: String,
        suggestion: Option<String>,
    },
    #[error("unknown {} `{name}`{}; the {}s: {}", .ty.name(), hint(.suggestion), .ty.name(), .known.join(", "))]
    UnknownName {
        ty: Type,
        name: String,
        suggestion: Option<String>,
        known: Vec<String>,
    },
    #[error("unknown parameter `${name}`{}: the parameters are those of rules/params.yaml", hint(.suggestion))]
    UnknownParam {
        name: String,
        suggestion: Option<String>,
    },
    #[error("`${0}` reads relation `param(name: symbol, value: float)`, which is not declared so")]
    NoParamRelation(String),

    // --- atoms, types, variables
    #[error("relation `{relation}` has {expected} columns ({columns}), this gives {found}")]
    Arity {
        relation: String,
        expected: usize,
        found: usize,
        columns: String,
    },
    #[error("{place} is {}, got {found}", .expected.article())]
    TypeMismatch {
        place: String,
        expected: Type,
        found: String,
    },
    #[error("variable `{var}` is {} here, but {} where it was bound", .now.article(), .first.article())]
    VariableType { var: String, first: Type, now: Type },
    #[error("cannot compare {lhs} with {rhs}")]
    CompareTypes { lhs: String, rhs: String },
    #[error("`{op}` orders numbers and floats; this is {}", .ty.article())]
    OrderType { op: String, ty: Type },
    #[error("arithmetic works on numbers and floats; this is {}", .ty.article())]
    ArithmeticType { ty: Type },
    #[error("variable `{0}` is not bound here: a positive atom before it in the body must bind it (the body is read left to right)")]
    Unbound(String),
    #[error("variable `{0}` of the head is not bound by the body")]
    HeadUnbound(String),
    #[error("variable `{0}` occurs only once in this rule: write `_` if any value will do")]
    Singleton(String),
    #[error("an argument of an atom in the body is a variable, `_` or a constant; compute it in a comparison or a binding (`x = ...`) instead")]
    BodyArgument,
    #[error("`_` stands for any value in an atom of the body only")]
    Wildcard,
    #[error("a string with holes makes text in a rule head; here it can only be a constant")]
    TemplateHere,
    #[error("{place} is {}: a string with holes makes text or a symbol only", .ty.article())]
    TemplateType { place: String, ty: Type },
    #[error("`:plain` prints a float; `{var}` is {}", .ty.article())]
    PlainNotFloat { var: String, ty: Type },
    #[error("`{0}` is bound already: an aggregate binds a new variable")]
    AggregateBound(String),
    #[error("the aggregated variable `{var}` does not appear in `{relation}(..)`")]
    AggregateVariable { var: String, relation: String },
    #[error("`{func}` works on numbers and floats; `{var}` is {}", .ty.article())]
    AggregateType { func: String, var: String, ty: Type },

    // --- the program as a whole
    #[error(
        "relation `{0}` is `.input` (filled by the engine or the knowledge): no rule derives it"
    )]
    DerivesInput(String),
    #[error("relation `{0}` is declared, but no rule or fact derives it and it is not `.input`")]
    NeverDerived(String),
    #[error("nothing reads relation `{0}`: no rule uses it and it is not `.output`")]
    Unread(String),
    #[error("`.input {0}`: nothing fills it (neither the engine, engine/src/facts.rs, nor a query rules/queries/{0}.rq)")]
    NotFilled(String),
    #[error("the engine fills relation `{relation}` (engine/src/facts.rs): declare `.decl {relation}({columns})` and `.input {relation}`")]
    EngineFills { relation: String, columns: String },
    #[error(
        "the query rules/queries/{0}.rq fills relation `{0}`: declare it and mark it `.input`"
    )]
    QueryFills(String),
    #[error("the engine reads relation `{relation}` (engine/src/engine.rs, facts.rs): declare `.decl {relation}({columns})` and `.output {relation}`")]
    EngineReads { relation: String, columns: String },
    #[error("the engine has relation `{relation}` as ({engine}); declared here as ({here})")]
    EngineColumns {
        relation: String,
        engine: String,
        here: String,
    },
    #[error("`{relation}` depends on `{head}`, so a rule for `{head}` cannot use it under `!` or in an aggregate")]
    NotStratified { relation: String, head: String },

    // --- the engine's plans
    /// `rule` is the prefix and `plan`.
    #[error("rule `{rule}`: a rule named `{}<plan>` takes the next step of that plan, and `{plan}` is no plan{}; the plans: {}", .rule.strip_suffix(.plan.as_str()).unwrap_or_default(), hint(.suggestion), .known.join(", "))]
    ContinuesNoPlan {
        rule: String,
        plan: String,
        suggestion: Option<String>,
        known: Vec<String>,
    },
    #[error("plan `{plan}` starts here, but no rule takes its next steps: the engine follows a plan while a rule named `{prefix}{plan}` (or `{prefix}{{plan}}`) wins, and drops it otherwise")]
    PlanNotContinued { plan: String, prefix: String },
}
