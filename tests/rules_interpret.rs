//! `geosem rules test --interpret`: the rules file run by the interpreter
//! gives the report the compiled rules give (an edited file is interpreted
//! without the flag; engine/tests/interpreted.rs tests that on edited text).

#[path = "support/cli.rs"]
mod cli;
use cli::geosem;

/// The report without the times of the cases.
fn untimed(report: &str) -> String {
    report
        .lines()
        .map(|l| match l.rfind("  (") {
            Some(i) if l.ends_with(" us)") => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_interpreted_rules_give_the_report_and_coverage_of_the_compiled_ones() {
    let (code, compiled, _) = geosem(&["rules", "test", "--coverage"]);
    assert_eq!(code, 0, "{compiled}");
    let (code, interpreted, err) = geosem(&["rules", "test", "--coverage", "--interpret"]);
    assert_eq!(code, 0, "{interpreted}{err}");
    assert!(interpreted.contains(" passed, 0 failed"), "{interpreted}");
    assert_eq!(untimed(&compiled), untimed(&interpreted));
    assert!(
        !err.contains("changed since"),
        "the file is the one built from: no notice: {err}"
    );
}
