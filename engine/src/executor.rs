//! The plan executor: turns the rules' winning candidate into an action.
//! A plain action is taken as it is; the pseudo-actions `bypass` and
//! `backtrack` start a multi-step plan ([`Plan`]) whose later steps the
//! `continue_*` rules take one per decision; any other rule ends it.

use crate::engine::EngineError;
use crate::facts::{Candidate, Evaluation};
use crate::map::{GeoSemMap, Plan};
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
    pub fn drop_plan(&mut self) {
        self.plan = None;
    }

    /// One more decision.
    pub fn count_step(&mut self) {
        self.steps_since_backtrack += 1;
    }

    pub fn steps_since_backtrack(&self) -> i64 {
        self.steps_since_backtrack
    }

    /// The `plan_step` fact: the plan's next action and its kind.
    pub fn plan_step(&self) -> Option<(String, String)> {
        let p = self.plan.as_ref()?;
        p.steps
            .front()
            .map(|a| (a.name().to_string(), p.kind.clone()))
    }

    /// The action for `winner`, chosen by `eval`: the next step of the plan
    /// for a `continue_*` rule, the first of a new plan for `bypass` and
    /// `backtrack` (its way found on `map` over `distances`), else the
    /// action the rule names.
    pub fn resolve(
        &mut self,
        winner: &Candidate,
        eval: &Evaluation,
        map: &GeoSemMap,
        distances: &TravelledDistances,
    ) -> Result<Step, EngineError> {
        if winner.rule.starts_with("continue_") {
            if let Some(step) = self.continue_plan() {
                return Ok(step);
            }
        } else {
            // Only the continue_* rules follow a plan: any other winner (a
            // higher rule, the target or a restricted zone) overrides it.
            self.plan = None;
        }
        let plan = match winner.action.as_str() {
            "bypass" => Some(bypass(eval, map)),
            "backtrack" => self.backtrack(eval, map, distances),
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
    map.bypass_plan(free_of("left") >= free_of("right"))
}

