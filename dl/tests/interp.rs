//! The interpreter on small programs: what each construct derives, as the
//! generated ascent program derives it (engine/tests/interpreted.rs checks
//! the two against each other on the real rules).

use geosem_dl::interp::{InputError, Program, Value};
use geosem_dl::interpret;

#[path = "support/engine.rs"]
mod engine;
use engine::{contract, HEAD};

fn program(rules: &str) -> Program {
    interpret("p.dl", &format!("{HEAD}{rules}"), &contract()).unwrap_or_else(|e| panic!("{e}"))
}

fn s(x: &str) -> Value {
    Value::str(x)
}

fn det(id: i64, class: &str, c: f64, area: &str) -> Vec<Value> {
    vec![
        Value::Number(id),
        s(class),
        Value::Float(c),
        s(area),
        Value::Float(0.5),
    ]
}

/// Relation `name` after running `rules` over `inputs`, printed.
fn rows(rules: &str, inputs: &[(&str, Vec<Vec<Value>>)], name: &str) -> Vec<String> {
    let inputs: Vec<(String, Vec<Vec<Value>>)> = inputs
        .iter()
        .map(|(n, r)| (n.to_string(), r.clone()))
        .collect();
    let out = program(rules).run(&inputs).unwrap();
    out.rows(name)
        .unwrap()
        .iter()
        .map(|t| {
            let cols: Vec<String> = t.iter().map(|v| format!("{v:?}")).collect();
            cols.join(" ")
        })
        .collect()
}

#[test]
fn negation_keeps_what_a_lower_relation_does_not_hold() {
    let r = rows(
        ".decl seen(class: symbol)\n.decl unexplained(id: number)\n.output unexplained\n\
         seen(c) :- rel(c, _).\n\
         unexplained(id) :- det(id, c, _, _, _), !seen(c).\n",
        &[
            (
                "det",
                vec![det(0, "Cup", 0.9, "left"), det(1, "Bowl", 0.8, "middle")],
            ),
            ("rel", vec![vec![s("Cup"), Value::Float(0.5)]]),
        ],
        "unexplained",
    );
    assert_eq!(r, ["Number(1)"]);
}

#[test]
fn aggregates_count_sum_max_and_min_over_the_matched_tuples() {
    let rules = ".decl stats(n: number, s: float, hi: float, lo: float)\n.output stats\n\
        stats(n, s, hi, lo) :- n = count : { rel(_, _) }, s = sum p : { rel(_, p) },\n\
            hi = max p : { rel(_, p) }, lo = min p : { rel(_, p) }.\n\
        .decl per(class: symbol, n: number, s: float)\n.output per\n\
        per(c, n, s) :- det(_, c, _, _, _), n = count : { rel(c, _) }, s = sum p : { rel(c, p) }.\n";
    let rel = vec![
        vec![s("Cup"), Value::Float(0.25)],
        vec![s("Cup"), Value::Float(0.5)],
        vec![s("Bowl"), Value::Float(2.0)],
    ];
    let dets = vec![det(0, "Cup", 0.9, "left"), det(1, "Plate", 0.8, "left")];
    let inputs = [("det", dets), ("rel", rel)];
    assert_eq!(
        rows(rules, &inputs, "stats"),
        ["Number(3) Float(2.75) Float(2.0) Float(0.25)"]
    );
    // No tuple: a count of 0 and a sum of 0 (max and min give nothing).
    let mut per = rows(rules, &inputs, "per");
    per.sort();
    assert_eq!(
        per,
        [
            "Str(\"Cup\") Number(2) Float(0.75)",
            "Str(\"Plate\") Number(0) Float(-0.0)"
        ]
    );
    let none = rows(rules, &[("det", vec![])], "stats");
    assert!(
        none.is_empty(),
        "max of nothing: the rule does not fire: {none:?}"
    );
}

#[test]
fn recursion_reaches_the_fixpoint() {
    let r = rows(
        ".decl edge(a: number, b: number)\n.decl path(a: number, b: number)\n.output path\n\
         edge(1, 2).\nedge(2, 3).\nedge(3, 4).\n\
         path(a, b) :- edge(a, b).\n\
         path(a, c) :- path(a, b), edge(b, c).\n",
        &[],
        "path",
    );
    let mut r = r;
    r.sort();
    assert_eq!(r.len(), 6, "{r:?}");
    assert!(r.contains(&"Number(1) Number(4)".to_string()), "{r:?}");
}

#[test]
fn templates_print_floats_with_two_decimals_or_plain_and_names_as_they_are() {
    let r = rows(
        ".decl said(because: text)\n.output said\n\
         said(\"det #{id} {c} in {a}, {c:plain}, {n}, {big}\") :-\n\
             det(id, _, c, a, _), n = count : { rel(_, _) }, big = c / 0.\n",
        &[("det", vec![det(3, "Cup", 0.25, "middle")])],
        "said",
    );
    assert_eq!(r, ["Str(\"det #3 0.25 in middle, 0.25, 0, inf\")"]);
}

#[test]
fn arithmetic_widens_to_floats_and_integer_division_by_zero_is_zero() {
    let r = rows(
        ".decl out(a: number, b: float, c: float)\n.output out\n\
         out(7 / 2 + id / 0, id / 2 * c, $turn - id) :- det(id, _, c, _, _).\n",
        &[
            ("det", vec![det(3, "Cup", 0.5, "left")]),
            ("param", vec![vec![s("turn"), Value::Float(1.0)]]),
        ],
        "out",
    );
    // 3 / 2 is 1 (numbers divide as numbers), then widened to meet 0.5.
    assert_eq!(r, ["Number(3) Float(0.5) Float(-2.0)"]);
}

#[test]
fn a_rule_whose_parameter_is_not_given_does_not_fire() {
    let rules = ".decl near(id: number)\n.output near\n\
        near(id) :- det(id, _, c, _, _), c >= $found.\n";
    let dets = vec![det(0, "Cup", 0.9, "left")];
    assert!(rows(rules, &[("det", dets.clone())], "near").is_empty());
    let found = vec![vec![s("found"), Value::Float(0.5)]];
    assert_eq!(
        rows(rules, &[("det", dets), ("param", found)], "near"),
        ["Number(0)"]
    );
}

#[test]
fn a_derived_tuple_is_kept_once_and_an_input_as_given() {
    let rules = ".decl class(c: symbol)\n.output class\nclass(c) :- det(_, c, _, _, _).\n";
    let dets = vec![det(0, "Cup", 0.9, "left"), det(1, "Cup", 0.8, "left")];
    let r = rows(rules, &[("det", dets)], "class");
    assert_eq!(r, ["Str(\"Cup\")"]);
}

#[test]
fn inputs_that_do_not_fit_the_rules_are_errors_not_panics() {
    let p = program("");
    let err = |name: &str, row: Vec<Value>| {
        p.run(&[(name.to_string(), vec![row])])
            .expect_err("does not fit")
    };
    assert!(matches!(
        err("nothing", vec![]),
        InputError::UnknownRelation(_)
    ));
    assert!(
        matches!(err("candidate", vec![]), InputError::UnknownRelation(_)),
        "a derived relation is no input"
    );
    assert!(matches!(
        err("rel", vec![s("Cup")]),
        InputError::Arity {
            expected: 2,
            found: 1,
            ..
        }
    ));
    let e = err("rel", vec![Value::Number(1), Value::Float(0.5)]);
    assert_eq!(
        e.to_string(),
        "relation `rel`, column `class`: the rules declare a symbol, the row gives a number"
    );
}

#[test]
fn a_file_that_does_not_compile_is_not_interpreted_and_says_where() {
    let e = interpret(
        "p.dl",
        &format!("{HEAD}nothing(x) :- det(x, _, _, _, _).\n"),
        &contract(),
    )
    .expect_err("an unknown relation");
    assert!(e.to_string().starts_with("p.dl:10:1: "), "{e}");
}
