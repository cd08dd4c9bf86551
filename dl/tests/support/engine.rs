//! The small engine the rule-language tests compile and interpret against
//! (dl/tests/compile.rs, dl/tests/interp.rs). Included by path.

use geosem_dl::{Contract, Type};

/// A small engine: two actions, two areas, two parameters; it fills `det`
/// and `param`, a query fills `rel`, and it reads `candidate`.
pub(crate) fn contract() -> Contract {
    use Type::*;
    let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect();
    Contract {
        actions: names(&["forward", "rotate_left"]),
        outcomes: names(&["moved", "blocked"]),
        plans: names(&["bypass"]),
        areas: names(&["left", "middle"]),
        params: names(&["turn", "found"]),
        fills: vec![
            ("det".into(), vec![Number, Symbol, Float, Area, Float]),
            ("param".into(), vec![Symbol, Float]),
        ],
        queries: names(&["rel"]),
        reads: vec![("candidate".into(), vec![Number, Action, Rule, Float, Text])],
        continue_prefix: String::new(),
    }
}

pub(crate) const HEAD: &str = "\
.decl det(id: number, class: symbol, confidence: float, area: area, x: float)
.input det
.decl param(name: symbol, value: float)
.input param
.decl rel(class: symbol, p: float)
.input rel
.decl candidate(priority: number, action: action, rule: rule, score: float, because: text)
.output candidate
candidate(5, \"forward\", \"base\", 0, \"x\") :- det(_, _, _, _, _).
";
