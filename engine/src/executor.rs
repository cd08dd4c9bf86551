//! The plan executor: turns the rules' winning candidate into an action.
//! A plain action is taken as it is; the pseudo-actions `bypass` and
//! `backtrack` start a multi-step plan ([`Plan`]) whose later steps the
//! `continue_*` rules take one per decision; any other rule ends it.

use crate::engine::EngineError;
use crate::facts::{Candidate, Evaluation};
use crate::map::{GeoSemMap, Plan};
use crate::names::{AREA_LEFT, AREA_RIGHT, CONTINUE_PREFIX, PLAN_BACKTRACK, PLAN_BYPASS};
use crate::planner::TravelledDistances;
use crate::types::Action;

/// The action of one decision, and the plan it is a step of.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Step {
    pub action: Action,
    /// The plan's kind ([`Plan::KINDS`]); none: a single action.
    pub plan: Option<String>,
}

/// The plan being followed.
#[derive(Debug, Default)]
pub(crate) struct PlanExecutor {
    plan: Option<Plan>,
    /// Decisions since the last backtrack was chosen.
    steps_since_backtrack: i64,
}

impl PlanExecutor {
    /// The plan cannot go on (a step was blocked, the robot is elsewhere).
    pub(crate) fn drop_plan(&mut self) {
        self.plan = None;
    }

    /// One more decision.
    pub(crate) fn count_step(&mut self) {
        self.steps_since_backtrack += 1;
    }

    pub(crate) fn steps_since_backtrack(&self) -> i64 {
        self.steps_since_backtrack
    }

    /// The `plan_step` fact: the plan's next action and its kind.
    pub(crate) fn plan_step(&self) -> Option<(String, String)> {
        let p = self.plan.as_ref()?;
        p.steps
            .front()
            .map(|a| (a.name().to_string(), p.kind.clone()))
    }

    /// The action for `winner`, chosen by `eval`: the next step of the plan
    /// for a `continue_*` rule, the first of a new plan for `bypass` and
    /// `backtrack` (its way found on `map` over `distances`), else the
    /// action the rule names.
    pub(crate) fn resolve(
        &mut self,
        winner: &Candidate,
        eval: &Evaluation,
        map: &GeoSemMap,
        distances: &TravelledDistances,
    ) -> Result<Step, EngineError> {
        if winner.rule.starts_with(CONTINUE_PREFIX) {
            if let Some(step) = self.continue_plan() {
                return Ok(step);
            }
        } else {
            // Only the continue_* rules follow a plan: any other winner (a
            // higher rule, the target or a restricted zone) overrides it.
            self.plan = None;
        }
        let plan = match winner.action.as_str() {
            PLAN_BYPASS => Some(bypass(eval, map)),
            PLAN_BACKTRACK => self.backtrack(eval, map, distances),
            name => {
                return match Action::from_name(name) {
                    Some(action) => Ok(Step { action, plan: None }),
                    None => Err(EngineError::UnknownAction {
                        rule: winner.rule.clone(),
                        action: name.to_string(),
                    }),
                }
            }
        };
        Ok(self.start(plan))
    }

    /// The next step of the plan (none: no plan, or it has no steps left,
    /// and it is dropped).
    fn continue_plan(&mut self) -> Option<Step> {
        let plan = self.plan.as_mut()?;
        let kind = plan.kind.clone();
        match plan.steps.pop_front() {
            Some(action) => {
                if plan.steps.is_empty() {
                    self.plan = None;
                }
                Some(Step {
                    action,
                    plan: Some(kind),
                })
            }
            None => {
                self.plan = None;
                None
            }
        }
    }

    /// Among the best backtrack candidates, the way back to the nearest.
    fn backtrack(
        &mut self,
        eval: &Evaluation,
        map: &GeoSemMap,
        distances: &TravelledDistances,
    ) -> Option<Plan> {
        let best = eval
            .program
            .best_backtrack
            .iter()
            .filter_map(|(x, y, h, _)| {
                eval.program
                    .backtrack_candidate
                    .iter()
                    .find(|c| c.0 == *x && c.1 == *y && c.2 == *h)
                    .map(|c| (c.4, *x, *y, *h))
            })
            .min();
        self.steps_since_backtrack = 0;
        let goal = best.map(|(_, x, y, _)| (x as i32, y as i32));
        let dist = distances.lengths(map, goal.as_ref().map(std::slice::from_ref));
        best.and_then(|(_, x, y, h)| {
            map.backtrack_plan_with((x as i32, y as i32), h as u8, Some(&dist))
        })
    }

    /// The first step of `plan`, keeping the rest to follow.
    fn start(&mut self, plan: Option<Plan>) -> Step {
        match plan {
            Some(mut p) => {
                let kind = Some(p.kind.clone());
                match p.steps.pop_front() {
                    Some(action) => {
                        if !p.steps.is_empty() {
                            self.plan = Some(p);
                        }
                        Step { action, plan: kind }
                    }
                    None => Step {
                        action: Action::RotateLeft,
                        plan: kind,
                    },
                }
            }
            // No way back along the travelled path: turn and look again.
            None => Step {
                action: Action::RotateLeft,
                plan: None,
            },
        }
    }
}

/// The Manhattan block around an obstacle, on the side with more free space
/// (left on a tie).
fn bypass(eval: &Evaluation, map: &GeoSemMap) -> Plan {
    let free_of = |name: &str| {
        eval.program
            .free
            .iter()
            .find(|(a, _)| *a == name)
            .map(|(_, d)| d.0)
            .unwrap_or(0.0)
    };
    map.bypass_plan(free_of(AREA_LEFT) >= free_of(AREA_RIGHT))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::{intern, PolicyProgram, F};
    use crate::types::Outcome;

    fn winner(rule: &str, action: &str, priority: i64) -> Candidate {
        Candidate {
            priority,
            action: action.into(),
            rule: rule.into(),
            score: 0.0,
            because: String::new(),
        }
    }

    fn eval_with(program: PolicyProgram) -> Evaluation {
        Evaluation {
            program,
            candidates: Vec::new(),
            interpreted: None,
        }
    }

    /// More free space on the right than on the left.
    fn right_is_freer() -> Evaluation {
        let mut program = PolicyProgram::default();
        program.free.push((intern("left"), F(0.5)));
        program.free.push((intern("right"), F(2.0)));
        eval_with(program)
    }

    #[test]
    fn a_bypass_plan_is_followed_by_the_continue_rule_step_by_step() {
        let map = GeoSemMap::new(8, 0.25);
        let distances = TravelledDistances::default();
        let expected: Vec<Action> = map.bypass_plan(false).steps.into_iter().collect();
        assert!(expected.len() > 2);
        let mut ex = PlanExecutor::default();
        let eval = right_is_freer();
        let first = ex
            .resolve(
                &winner("bypass_obstacle", "bypass", 60),
                &eval,
                &map,
                &distances,
            )
            .unwrap();
        let mut taken = vec![first.action];
        assert_eq!(first.plan.as_deref(), Some(Plan::BYPASS));
        while let Some((next, kind)) = ex.plan_step() {
            assert_eq!(kind, Plan::BYPASS);
            let step = ex
                .resolve(
                    &winner("continue_bypass", &next, 95),
                    &eval,
                    &map,
                    &distances,
                )
                .unwrap();
            assert_eq!(step.plan.as_deref(), Some(Plan::BYPASS));
            taken.push(step.action);
        }
        assert_eq!(taken, expected);
    }

    #[test]
    fn a_higher_rule_ends_the_plan_and_its_own_action_is_taken() {
        let map = GeoSemMap::new(8, 0.25);
        let distances = TravelledDistances::default();
        let mut ex = PlanExecutor::default();
        let eval = right_is_freer();
        ex.resolve(
            &winner("bypass_obstacle", "bypass", 60),
            &eval,
            &map,
            &distances,
        )
        .unwrap();
        assert!(ex.plan_step().is_some());
        let step = ex
            .resolve(
                &winner("found_target", "stop_found", 100),
                &eval,
                &map,
                &distances,
            )
            .unwrap();
        assert_eq!(
            step,
            Step {
                action: Action::Stop(crate::types::StopReason::Found),
                plan: None
            }
        );
        assert_eq!(ex.plan_step(), None);
    }

    #[test]
    fn a_continue_rule_without_a_plan_takes_the_action_it_names() {
        let map = GeoSemMap::new(8, 0.25);
        let mut ex = PlanExecutor::default();
        let step = ex
            .resolve(
                &winner("continue_backtrack", "forward", 70),
                &right_is_freer(),
                &map,
                &TravelledDistances::default(),
            )
            .unwrap();
        assert_eq!(
            step,
            Step {
                action: Action::Forward,
                plan: None
            }
        );
    }

    #[test]
    fn a_name_that_is_neither_an_action_nor_a_plan_is_an_error() {
        let map = GeoSemMap::new(8, 0.25);
        let mut ex = PlanExecutor::default();
        let err = ex
            .resolve(
                &winner("odd_rule", "fly", 50),
                &right_is_freer(),
                &map,
                &TravelledDistances::default(),
            )
            .unwrap_err();
        assert!(
            matches!(&err, EngineError::UnknownAction { rule, action } if rule == "odd_rule" && action == "fly"),
            "{err}"
        );
    }

    #[test]
    fn a_backtrack_goes_back_to_the_nearest_best_candidate_and_resets_the_count() {
        let mut map = GeoSemMap::new(8, 0.25);
        map.apply(Action::Forward, Outcome::Moved);
        map.apply(Action::Forward, Outcome::Moved);
        let mut program = PolicyProgram::default();
        for (x, len) in [(0, 2), (1, 1)] {
            program.best_backtrack.push((x, 0, 4, F(0.5)));
            program.backtrack_candidate.push((x, 0, 4, F(0.5), len));
        }
        let eval = eval_with(program);
        let mut ex = PlanExecutor::default();
        ex.count_step();
        ex.count_step();
        assert_eq!(ex.steps_since_backtrack(), 2);
        let distances = TravelledDistances::default();
        let step = ex
            .resolve(
                &winner("backtrack", "backtrack", 40),
                &eval,
                &map,
                &distances,
            )
            .unwrap();
        assert_eq!(ex.steps_since_backtrack(), 0);
        let expected = map.backtrack_plan((1, 0), 4).unwrap();
        assert_eq!(step.action, expected.steps[0]);
        assert_eq!(step.plan.as_deref(), Some(Plan::BACKTRACK));
        let rest: Vec<Action> = std::iter::from_fn(|| {
            let (next, _) = ex.plan_step()?;
            let s = ex
                .resolve(
                    &winner("continue_backtrack", &next, 70),
                    &eval,
                    &map,
                    &distances,
                )
                .ok()?;
            Some(s.action)
        })
        .collect();
        assert_eq!(
            rest,
            expected.steps.iter().skip(1).copied().collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_backtrack_with_no_candidate_turns_and_looks_again() {
        let map = GeoSemMap::new(8, 0.25);
        let mut ex = PlanExecutor::default();
        let step = ex
            .resolve(
                &winner("backtrack", "backtrack", 40),
                &eval_with(PolicyProgram::default()),
                &map,
                &TravelledDistances::default(),
            )
            .unwrap();
        assert_eq!(
            step,
            Step {
                action: Action::RotateLeft,
                plan: None
            }
        );
        assert_eq!(ex.plan_step(), None);
    }

    #[test]
    fn a_dropped_plan_is_not_continued() {
        let map = GeoSemMap::new(8, 0.25);
        let distances = TravelledDistances::default();
        let mut ex = PlanExecutor::default();
        let eval = right_is_freer();
        ex.resolve(
            &winner("bypass_obstacle", "bypass", 60),
            &eval,
            &map,
            &distances,
        )
        .unwrap();
        ex.drop_plan();
        assert_eq!(ex.plan_step(), None);
    }
}
