// The engine's side of rules/policy.dl: the names it knows, the relations
// it fills (engine/src/facts.rs) and the relations it reads by name
// (engine/src/engine.rs, facts.rs). The rule compiler (geosem-dl) checks
// the rules against it, so a rule that breaks it fails in the rules'
// terms, at its line, before rustc sees the generated program.
// Included (not a module) by engine/build.rs and engine/tests/policy_check.rs,
// which checks the name lists against the engine's own. The names the
// engine matches itself (plans, areas, `continue_`) are names.rs's, which
// the engine includes too.

include!("names.rs");

/// `Action::from_name`'s actions, and the plans the engine expands.
const ACTIONS: [&str; 8] = [
    "forward",
    "backward",
    "rotate_left",
    "rotate_right",
    "stop_found",
    "stop_not_found",
    PLAN_BYPASS,
    PLAN_BACKTRACK,
];
/// `Outcome::name`: what became of the last action.
const OUTCOMES: [&str; 3] = ["start", "moved", "blocked"];
/// The parameters: the names rules/params.yaml gives a value (its entries
/// are the lines that start with a name and a colon; the engine's loader,
/// engine/src/params.rs, checks the rest of the file at run time).
fn param_names(params_yaml: &str) -> Vec<String> {
    params_yaml
        .lines()
        .filter_map(|l| l.strip_suffix(':'))
        .filter(|name| {
            !name.is_empty() && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        })
        .map(str::to_string)
        .collect()
}

/// The engine's contract, with `queries` the relations a knowledge query
/// file fills (rules/queries/<name>.rq) and `params` the parameters of
/// rules/params.yaml ([`param_names`]).
fn contract(queries: Vec<String>, params: Vec<String>) -> geosem_dl::Contract {
    use geosem_dl::Type::{Action as A, Area, Float as F, Number as N, Outcome, Plan, Rule};
    use geosem_dl::Type::{Symbol as S, Text};
    let rel = |name: &str, cols: &[geosem_dl::Type]| (name.to_string(), cols.to_vec());
    let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect();
    geosem_dl::Contract {
        actions: names(&ACTIONS),
        outcomes: names(&OUTCOMES),
        plans: names(&PLANS),
        areas: names(&AREAS),
        params,
        // engine/src/facts.rs, evaluate_prepared
        fills: vec![
            rel("target", &[S]),
            rel("det", &[N, S, F, Area, F]),
            rel("novelty", &[N, F]),
            rel("det_distance", &[N, F]),
            rel("det_track", &[N, N]),
            rel("det_at_top", &[N]),
            rel("area", &[Area, N, A]),
            rel("free", &[Area, F]),
            rel("last", &[A, Outcome]),
            rel("param", &[S, F]),
            rel("scan", &[N, N, N]),
            rel("plan_step", &[A, Plan]),
            rel("target_memory", &[A]),
            rel("recent_landmark", &[F]),
            rel("steps_since_backtrack", &[N]),
            rel("backtrack_candidate", &[N, N, N, F, N]),
            rel("best_heading", &[A, F]),
            rel("ahead_visited", &[N]),
            rel("frontier", &[N]),
            rel("approach_path", &[A, F]),
            rel("last_rule", &[Rule]),
            rel("spins", &[N]),
            rel("state_visits", &[N]),
            rel("lost_above", &[F]),
            rel("hidden_nearer", &[N, F]),
            rel("recent_sighting", &[N, N, N]),
            rel("recent_frame", &[N, N]),
            rel("explore_step", &[A, F]),
        ],
        queries,
        // engine/src/facts.rs (candidate, Evaluation::scalar) and
        // engine/src/engine.rs (eval.program.<name>, eval.scalar("<name>"))
        reads: vec![
            rel("candidate", &[N, A, Rule, F, Text]),
            rel("target_glimpse", &[N, Area, F]),
            rel("best_area", &[Area, F]),
            rel("rp", &[S, F]),
            rel("zone_low", &[S, F]),
            rel("believed_zone", &[S, F]),
            rel("zone_relation", &[S, F]),
            rel("semantic", &[F]),
            rel("landmark", &[F]),
            rel("free", &[Area, F]),
            rel("best_backtrack", &[N, N, N, F]),
            rel("backtrack_candidate", &[N, N, N, F, N]),
        ],
        // engine/src/executor.rs: the rules that follow a plan
        continue_prefix: CONTINUE_PREFIX.to_string(),
    }
}
