//! The rule language end to end: what compiles to what, and every check's
//! message at its line and column.

use geosem_dl::{compile, Contract, Type};

#[path = "support/engine.rs"]
mod engine;
use engine::{contract, HEAD};

/// HEAD plus `rules`, compiled; the line numbers of `rules` start at 10.
fn program(rules: &str) -> Result<geosem_dl::Compiled, String> {
    compile("p.dl", &format!("{HEAD}{rules}"), &contract()).map_err(|e| e.to_string())
}

fn error(rules: &str) -> String {
    match program(rules) {
        Ok(c) => panic!("compiled:\n{}", c.program),
        Err(e) => e,
    }
}

fn code(rules: &str) -> String {
    match program(rules) {
        Ok(c) => c.program,
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn a_small_program_compiles_to_its_relations_rules_and_ascent_text() {
    let c = program(
        ".decl seen(id: number, c: float)\n\
         seen(id, c) :- det(id, _, c, \"middle\", _), c >= $found.\n\
         candidate(90, \"forward\", \"go\", c, \"det #{id} conf {c}\") :- seen(id, c).\n\
         candidate(5, \"rotate_left\", \"turn\", 0, \"nothing else\") :- det(_, _, _, _, _).\n",
    )
    .unwrap();
    let names: Vec<(&str, usize)> = c
        .relations
        .iter()
        .map(|r| (r.name.as_str(), r.columns.len()))
        .collect();
    assert_eq!(
        names,
        [
            ("det", 5),
            ("param", 2),
            ("rel", 2),
            ("candidate", 5),
            ("seen", 2)
        ]
    );
    assert_eq!(c.rules, ["base", "go", "turn"]);
    let p = &c.program;
    assert!(p.contains("relation det(i64, Sym, F, Sym, F);"), "{p}");
    assert!(
        p.contains("seen(id_, c_) <--\n    det(id_, _, c_, \"middle\", _),\n    param(\"found\", __param_found),\n    if c_.0 >= __param_found.0;"),
        "{p}"
    );
    assert!(
        p.contains(
            "candidate(5, \"rotate_left\", \"turn\", F(0.0), String::from(\"nothing else\"))"
        ),
        "{p}"
    );
    assert!(p.contains("// p.dl:11\n"), "each rule names its line: {p}");
    let ascent = c.ascent("Policy");
    assert!(ascent.starts_with("ascent::ascent! {\npub struct Policy;\n"));
    let acc = c.accessors("Policy");
    assert!(
        acc.contains("(\"seen\", 2),") && acc.contains("\"go\","),
        "{acc}"
    );
}

#[test]
fn arithmetic_keeps_the_written_order_and_widens_numbers_to_floats() {
    let p = code(
        ".decl rp(class: symbol, rp: float)\n\
         .output rp\n\
         rp(c, $turn * s / n) :- rel(c, _), s = sum p : { rel(c, p) }, n = count : { rel(c, _) }.\n",
    );
    assert!(
        p.contains("rp(c_, F(((__param_turn.0 * s_.0) / ((n_ as i64) as f64)))) <--\n    rel(c_, _),\n    agg s_ = sum(p_) in rel(c_, p_),\n    agg n_ = count() in rel(c_, _),\n    param(\"turn\", __param_turn);"),
        "a parameter only the head reads is read last: {p}"
    );
    let p = code(
        ".decl side(x: float)\n.output side\n\
         side(x) :- det(_, _, _, _, x), abs(x - 0.5) <= $turn, x < 1 - $turn.\n",
    );
    assert!(
        p.contains("if f64::abs((x_.0 - 0.5)) <= __param_turn.0,\n    if x_.0 < ((1 as f64) - __param_turn.0);"),
        "{p}"
    );
}

#[test]
fn a_template_prints_floats_with_two_decimals_or_plain_and_the_rest_as_they_are() {
    let p = code(
        "candidate(1, \"forward\", \"r_{cls}\", c, \"#{id} {cls} at {c}, {c:plain}, {n} in {a} {{x}}\") :-\n\
         det(id, cls, c, a, _), n = count : { rel(cls, _) }.\n",
    );
    assert!(
        p.contains("intern(&format!(\"r_{}\", cls_))"),
        "a template in a rule column makes a name: {p}"
    );
    assert!(
        p.contains(
            "format!(\"#{} {} at {}, {}, {} in {} {{x}}\", id_, cls_, fmt2(*c_), c_.0, n_, a_)"
        ),
        "{p}"
    );
    let c = program("candidate(1, \"forward\", \"r_{cls}\", c, \"x\") :- det(_, cls, c, _, _).\n")
        .unwrap();
    assert_eq!(c.rules, ["base", "r_*"]);
}

#[test]
fn a_syntax_error_names_its_line_column_and_what_was_expected() {
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(_, _, _, _, _)\nx"),
        "p.dl:11:1: expected `.` at the end of the rule (or `,` and more of its body), found `x`"
    );
    assert_eq!(
        error(".dekl x(a: number)\n"),
        "p.dl:10:1: unknown directive `.dekl` (known: .decl, .input, .output)"
    );
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", 0, \"x) :- det(_, _, _, _, _).\n"),
        "p.dl:10:33: a string is not closed on its line"
    );
    assert_eq!(
        error(".decl x(a: integer)\n"),
        "p.dl:10:12: unknown type `integer`: a column is a number, float, symbol or text, or one of the engine's names: action, outcome, plan, area, rule"
    );
    assert!(error("x(a) :- det(a, _, _, _, _), a == 1.\n").starts_with("p.dl:10:31: `==`"));
    assert!(error("x(a) :- det(a, _, _, _, _), a = f(1).\n")
        .starts_with("p.dl:10:33: unknown function `f`"));
    assert!(
        error("candidate(1, \"forward\", \"r\", 0, \"{c\") :- det(_, _, c, _, _).\n")
            .starts_with("p.dl:10:34: a hole in a string")
    );
}

#[test]
fn an_unknown_relation_is_named_with_the_nearest_declared_one() {
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- dett(_, _, _, _, _).\n"),
        "p.dl:10:41: unknown relation `dett` (did you mean `det`?)"
    );
}

#[test]
fn a_wrong_arity_names_the_columns() {
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(_, _, _).\n"),
        "p.dl:10:41: relation `det` has 5 columns (id: number, class: symbol, confidence: float, area: area, x: float), this gives 3"
    );
}

#[test]
fn a_type_mismatch_is_said_in_the_languages_words() {
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(_, _, \"x\", _, _).\n"),
        "p.dl:10:51: column `confidence` of det is a float, got symbol \"x\""
    );
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", c, \"x\") :- det(_, c, _, _, _).\n"),
        "p.dl:10:30: column `score` of candidate is a float, got `c`, a symbol"
    );
    assert!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(_, c, _, _, _), c < 2.\n")
            .contains("cannot compare `c`, a symbol with number 2")
    );
    assert!(
        error(".decl a(x: area)\n.output a\na(x) :- det(_, x, _, _, _).\n")
            .contains("column `x` of a is an area, got `x`, a symbol")
    );
}

#[test]
fn an_unknown_action_area_outcome_or_rule_name_is_an_error_with_the_nearest() {
    assert_eq!(
        error("candidate(1, \"forwrd\", \"r\", 0, \"x\") :- det(_, _, _, _, _).\n"),
        "p.dl:10:14: unknown action `forwrd` (did you mean `forward`?); the actions: forward, rotate_left"
    );
    assert!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(_, _, _, \"midle\", _).\n")
            .starts_with("p.dl:10:54: unknown area `midle` (did you mean `middle`?)")
    );
    assert!(
        error(".decl z(a: area)\n.output z\nz(a) :- det(_, _, _, a, _), a != \"rigth\".\n")
            .starts_with("p.dl:12:29: unknown area `rigth`")
    );
    assert!(error(
        ".decl l(r: rule)\n.output l\nl(\"go\") :- det(_, _, _, _, _).\n\
         candidate(1, \"forward\", \"go\", 0, \"x\") :- l(\"og\").\n"
    )
    .starts_with("p.dl:13:44: unknown rule `og`"));
}

#[test]
fn an_unknown_parameter_is_named_with_the_nearest() {
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", c, \"x\") :- det(_, _, c, _, _), c > $fuond.\n"),
        "p.dl:10:65: unknown parameter `$fuond` (did you mean `$found`?): the parameters are those of rules/params.yaml"
    );
}

#[test]
fn a_variable_must_be_bound_before_it_is_used_and_a_head_variable_by_the_body() {
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", c, \"x\") :- c > 0.5, det(_, _, c, _, _).\n"),
        "p.dl:10:41: variable `c` is not bound here: a positive atom before it in the body must bind it (the body is read left to right)"
    );
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", 0, \"x {d}\") :- det(_, _, _, _, _).\n"),
        "p.dl:10:37: variable `d` of the head is not bound by the body"
    );
    assert!(error(
        "candidate(1, \"forward\", \"r\", 0, \"x\") :- det(i, _, _, _, _), !det(j, _, _, _, _), i = j.\n"
    )
    .contains("p.dl:10:66: variable `j` is not bound here"));
}

#[test]
fn a_variable_written_once_is_an_error() {
    assert_eq!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(i, _, _, _, _).\n"),
        "p.dl:10:45: variable `i` occurs only once in this rule: write `_` if any value will do"
    );
    program("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(_i, _, _, _, _).\n")
        .expect("a name starting with `_` may occur once");
}

#[test]
fn an_aggregate_names_a_variable_of_its_atom_and_adds_numbers_only() {
    assert!(
        error(".decl s(v: float)\n.output s\ns(v) :- v = sum w : { rel(_, p) }.\n")
            .contains("the aggregated variable `w` does not appear in `rel(..)`")
    );
    assert!(
        error(".decl s(v: float)\n.output s\ns(v) :- v = max w : { rel(w, _) }.\n")
            .contains("`max` works on numbers and floats; `w` is a symbol")
    );
}

#[test]
fn what_nothing_derives_or_nothing_reads_is_an_error() {
    assert_eq!(
        error(".decl lost(x: number)\n"),
        "p.dl:10:7: relation `lost` is declared, but no rule or fact derives it and it is not `.input`"
    );
    assert_eq!(
        error(".decl kept(x: number)\nkept(1).\n"),
        "p.dl:10:7: nothing reads relation `kept`: no rule uses it and it is not `.output`"
    );
    assert_eq!(
        error("det(1, \"a\", 0.5, \"left\", 0.5).\n"),
        "p.dl:10:1: relation `det` is `.input` (filled by the engine or the knowledge): no rule derives it"
    );
}

#[test]
fn the_engines_relations_must_be_declared_as_it_fills_and_reads_them() {
    let src = HEAD.replace(".output candidate\n", "");
    let e = compile("p.dl", &src, &contract()).unwrap_err().to_string();
    assert!(
        e.contains("p.dl:7:7: the engine reads relation `candidate`"),
        "{e}"
    );
    let src = HEAD.replace("confidence: float", "confidence: number");
    let e = compile("p.dl", &src, &contract()).unwrap_err().to_string();
    assert!(
        e.contains("p.dl:1:7: the engine has relation `det` as (number, symbol, float, area, float); declared here as (number, symbol, number, area, float)"),
        "{e}"
    );
    let src = format!("{HEAD}.decl extra(x: number)\n.input extra\n");
    let e = compile("p.dl", &src, &contract()).unwrap_err().to_string();
    assert!(
        e.contains("p.dl:10:7: `.input extra`: nothing fills it"),
        "{e}"
    );
    let src = HEAD.replace(".input rel\n", "");
    let e = compile("p.dl", &src, &contract()).unwrap_err().to_string();
    assert!(
        e.contains("the query rules/queries/rel.rq fills relation `rel`"),
        "{e}"
    );
}

#[test]
fn negation_through_recursion_is_refused() {
    assert!(error(
        ".decl a(x: number)\n.output a\na(1) :- det(_, _, _, _, _), !a(1).\n"
    )
    .contains("p.dl:12:30: `a` depends on `a`, so a rule for `a` cannot use it under `!` or in an aggregate"));
}

#[test]
fn a_template_is_for_heads_and_plain_is_for_floats() {
    assert!(
        error("candidate(1, \"forward\", \"r\", 0, \"x\") :- det(_, \"{c}\", _, _, _).\n")
            .contains("p.dl:10:48: a string with holes makes text in a rule head")
    );
    assert!(
        error("candidate(1, \"forward\", \"r\", 0, \"{i:plain}\") :- det(i, _, _, _, _).\n")
            .contains("`:plain` prints a float; `i` is a number")
    );
}

#[test]
fn every_problem_is_reported_in_file_order() {
    let e = error(
        "candidate(1, \"forwrd\", \"r\", 0, \"x\") :- det(_, _, _, _, _).\n\
         candidate(1, \"forward\", \"r\", 0, \"x\") :- dett(_, _, _, _, _).\n",
    );
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 2, "{e}");
    assert!(
        lines[0].starts_with("p.dl:10:14:") && lines[1].starts_with("p.dl:11:41:"),
        "{e}"
    );
}

#[test]
fn a_rule_with_an_error_still_counts_as_reading_its_relations() {
    let e = error(
        ".decl seen(id: number)\nseen(i) :- det(i, _, _, _, _).\n\
         candidate(1, \"forwrd\", \"r\", 0, \"x\") :- seen(_).\n",
    );
    assert_eq!(
        e,
        "p.dl:12:14: unknown action `forwrd` (did you mean `forward`?); the actions: forward, rotate_left",
        "no second error saying nothing reads `seen`"
    );
}

#[test]
fn a_relation_declared_twice_is_refused_at_the_second() {
    assert_eq!(
        error(".decl det(id: number)\n"),
        "p.dl:10:7: relation `det` is declared twice (first at line 1)"
    );
}

#[test]
fn any_edit_of_a_rules_file_is_an_error_or_a_program_never_a_panic() {
    let small = format!(
        "{HEAD}.decl s(c: symbol, v: float)\n.output s\n\
         s(c, $turn * v / n) :- rel(c, _), v = sum p : {{ rel(c, p) }}, n = count : rel(c, _), v > 0.\n\
         candidate(1, \"forward\", \"r_{{c}}\", v, \"{{c}} {{v:plain}} {{{{x}}}}\") :- s(c, v), !det(_, c, _, \"left\", _), abs(v - 1) < 2.\n"
    );
    let shipped = include_str!("../../rules/policy.dl");
    let mut outcomes = (0, 0);
    // Each character deleted, doubled, or replaced by a character of the
    // language, and the file cut there: every character of a small file,
    // every 211th of the shipped rules.
    for (text, step) in [(small.as_str(), 1), (shipped, 211)] {
        let chars: Vec<char> = text.chars().collect();
        for i in (0..chars.len()).step_by(step) {
            let with = |mid: &[char]| -> String {
                chars[..i]
                    .iter()
                    .chain(mid)
                    .chain(&chars[i + 1..])
                    .collect()
            };
            let other = "(){}.,:-!$\"_0".chars().nth(i % 13).unwrap_or('x');
            let edits = [
                with(&[]),
                with(&[chars[i], chars[i]]),
                with(&[other]),
                chars[..i].iter().collect(),
            ];
            for edit in edits {
                match compile("p.dl", &edit, &contract()) {
                    Ok(_) => outcomes.0 += 1,
                    Err(e) => {
                        assert!(!e.diagnostics.is_empty());
                        outcomes.1 += 1;
                    }
                }
            }
        }
    }
    assert!(outcomes.0 > 0 && outcomes.1 > 0, "{outcomes:?}");
}

/// The small engine with two plans it expands and follows through rules
/// named `continue_<plan>`.
fn planning() -> Contract {
    let mut c = contract();
    c.actions
        .extend(["bypass".to_string(), "backtrack".to_string()]);
    c.plans = vec!["bypass".into(), "backtrack".into()];
    c.fills
        .push(("plan_step".into(), vec![Type::Action, Type::Plan]));
    c.continue_prefix = "continue_".into();
    c
}

const PLANNING: &str = "\
.decl plan_step(action: action, plan: plan)
.input plan_step
candidate(60, \"bypass\", \"go_around\", 0, \"blocked\") :- det(_, _, _, \"middle\", _).
candidate(40, \"backtrack\", \"go_back\", 0, \"stuck\") :- det(_, _, _, \"left\", _).
";

/// HEAD, PLANNING and `rules` against [`planning`]; `rules` start at line 14.
fn plans(rules: &str) -> Result<geosem_dl::Compiled, String> {
    compile("p.dl", &format!("{HEAD}{PLANNING}{rules}"), &planning()).map_err(|e| e.to_string())
}

#[test]
fn every_plan_a_rule_starts_has_a_rule_that_continues_it() {
    let both = "candidate(95, act, \"continue_bypass\", 0, \"bypass\") :- plan_step(act, \"bypass\").\n\
                candidate(70, act, \"continue_backtrack\", 0, \"back\") :- plan_step(act, \"backtrack\").\n";
    assert!(plans(both).is_ok(), "{:?}", plans(both).err());
    // One template rule takes any plan's steps.
    let any = "candidate(70, act, \"continue_{p}\", 0, \"step of {p}\") :- plan_step(act, p).\n";
    assert!(plans(any).is_ok(), "{:?}", plans(any).err());
    // Without one for backtrack: refused where backtrack is started.
    let e = plans(both.lines().next().unwrap()).unwrap_err();
    assert_eq!(
        e,
        "p.dl:13:15: plan `backtrack` starts here, but no rule takes its next steps: the engine \
         follows a plan while a rule named `continue_backtrack` (or `continue_{plan}`) wins, and drops it otherwise"
    );
}

#[test]
fn a_template_that_rules_a_plan_out_does_not_continue_it() {
    let e = plans(
        "candidate(70, act, \"continue_{p}\", 0, \"step of {p}\") :- plan_step(act, p), p != \"bypass\".\n",
    )
    .unwrap_err();
    assert!(
        e.starts_with("p.dl:12:15: plan `bypass` starts here, but no rule takes its next steps"),
        "{e}"
    );
}

#[test]
fn a_continue_rule_that_names_no_plan_is_refused_with_the_nearest() {
    let e = plans(
        "candidate(95, act, \"continue_bypas\", 0, \"bypass\") :- plan_step(act, \"bypass\").\n\
         candidate(70, act, \"continue_{p}\", 0, \"step of {p}\") :- plan_step(act, p).\n",
    )
    .unwrap_err();
    assert_eq!(
        e,
        "p.dl:14:20: rule `continue_bypas`: a rule named `continue_<plan>` takes the next step of \
         that plan, and `bypas` is no plan (did you mean `continue_bypass`?); the plans: bypass, backtrack"
    );
}

#[test]
fn without_a_continue_prefix_rule_names_are_free() {
    let mut c = planning();
    c.continue_prefix = String::new();
    let text = format!("{HEAD}{PLANNING}candidate(1, \"forward\", \"continue_on\", 0, \"x\") :- det(_, _, _, _, _).\n");
    assert!(compile("p.dl", &text, &c).is_ok());
}
