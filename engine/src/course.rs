//! The episode's course so far, as the rules read it: the last action and
//! the rule that chose it, rotations in a row, decisions taken (in all and
//! per place and heading), and the semantic landmark scores of the recent
//! path.

use crate::grid::State;
use crate::types::{Action, Outcome};
use std::collections::{HashMap, VecDeque};

/// The best semantic score seen at one location of the recent path.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Landmark {
    at: (i32, i32),
    semantic: f64,
}

/// Counters of one episode.
#[derive(Debug, Default)]
pub(crate) struct Course {
    last_action: Option<Action>,
    last_rule: Option<String>,
    /// Rotations in a row since the last move.
    spins: i64,
    /// Decisions so far.
    steps: u64,
    /// Semantic landmark scores of the recent path (one per new location).
    history: VecDeque<Landmark>,
    /// Decisions taken so far at each place and heading.
    state_visits: HashMap<State, i64>,
}

impl Course {
    pub(crate) fn last_action(&self) -> Option<Action> {
        self.last_action
    }

    pub(crate) fn last_rule(&self) -> Option<&str> {
        self.last_rule.as_deref()
    }

    pub(crate) fn spins(&self) -> i64 {
        self.spins
    }

    pub(crate) fn steps(&self) -> u64 {
        self.steps
    }

    /// The last action ended with `outcome`: a turn adds a spin, a move
    /// ends the spinning, and a new decision begins.
    pub(crate) fn begin_decision(&mut self, outcome: Outcome) {
        match (self.last_action, outcome) {
            (Some(Action::RotateLeft | Action::RotateRight), _) => self.spins += 1,
            (Some(Action::Forward | Action::Backward), Outcome::Moved) => self.spins = 0,
            _ => {}
        }
    }

    /// Count one more decision.
    pub(crate) fn count_step(&mut self) {
        self.steps += 1;
    }

    /// The decision taken: `action`, chosen by `rule`.
    pub(crate) fn decided(&mut self, action: Action, rule: &str) {
        self.last_action = Some(action);
        self.last_rule = Some(rule.to_string());
    }

    /// Count a decision at `state`.
    pub(crate) fn visit(&mut self, state: State) {
        *self.state_visits.entry(state).or_insert(0) += 1;
    }

    /// Decisions taken at `state` so far.
    pub(crate) fn visits(&self, state: State) -> i64 {
        self.state_visits.get(&state).copied().unwrap_or(0)
    }

    /// The semantic score of a view at `at`: a new location joins the
    /// recent path (at most `keep` locations), the same one keeps its best.
    pub(crate) fn record_semantic(&mut self, at: (i32, i32), semantic: f64, keep: usize) {
        if self.history.back().map(|l| l.at) != Some(at) {
            self.history.push_back(Landmark { at, semantic });
            while self.history.len() > keep {
                self.history.pop_front();
            }
        } else if let Some(last) = self.history.back_mut() {
            last.semantic = last.semantic.max(semantic);
        }
    }

    /// The best semantic score of the recent path away from `here`.
    pub(crate) fn recent_landmark(&self, here: (i32, i32)) -> Option<f64> {
        self.history
            .iter()
            .filter(|l| l.at != here)
            .map(|l| l.semantic)
            .fold(None, |m: Option<f64>, s| Some(m.map_or(s, |m| m.max(s))))
    }

    /// The `last` fact: the last action and its outcome.
    pub(crate) fn last_fact(&self, outcome: Outcome) -> Option<(String, String)> {
        self.last_action
            .map(|a| (a.name().to_string(), outcome.name().to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_count_as_spins_until_a_move() {
        let mut c = Course::default();
        c.decided(Action::RotateLeft, "scan");
        c.begin_decision(Outcome::Moved);
        c.begin_decision(Outcome::Moved);
        assert_eq!(c.spins(), 2);
        c.decided(Action::Forward, "explore");
        c.begin_decision(Outcome::Blocked);
        assert_eq!(c.spins(), 2, "a blocked step is no move");
        c.begin_decision(Outcome::Moved);
        assert_eq!(c.spins(), 0);
    }

    #[test]
    fn the_recent_landmark_leaves_out_the_current_location() {
        let mut c = Course::default();
        assert_eq!(c.recent_landmark((0, 0)), None);
        c.record_semantic((0, 0), 0.2, 12);
        c.record_semantic((0, 0), 0.6, 12);
        c.record_semantic((0, 0), 0.4, 12);
        c.record_semantic((1, 0), 0.9, 12);
        assert_eq!(c.recent_landmark((1, 0)), Some(0.6));
        assert_eq!(c.recent_landmark((2, 0)), Some(0.9));
    }

    #[test]
    fn the_recent_path_keeps_only_the_last_locations() {
        let mut c = Course::default();
        for x in 0..5 {
            c.record_semantic((x, 0), x as f64, 3);
        }
        // (0, 0) and (1, 0) fell out; (2, 0) is the oldest left.
        assert_eq!(c.recent_landmark((4, 0)), Some(3.0));
        c.record_semantic((5, 0), 0.0, 3);
        c.record_semantic((6, 0), 0.0, 3);
        assert_eq!(c.recent_landmark((6, 0)), Some(4.0));
    }

    #[test]
    fn visits_are_counted_per_place_and_heading() {
        let mut c = Course::default();
        c.visit((0, 0, 0));
        c.visit((0, 0, 0));
        c.visit((0, 0, 1));
        assert_eq!(c.visits((0, 0, 0)), 2);
        assert_eq!(c.visits((0, 0, 1)), 1);
        assert_eq!(c.visits((1, 0, 0)), 0);
    }

    #[test]
    fn the_last_fact_names_the_action_and_its_outcome() {
        let mut c = Course::default();
        assert_eq!(c.last_fact(Outcome::Start), None);
        c.decided(Action::Forward, "explore");
        assert_eq!(
            c.last_fact(Outcome::Blocked),
            Some(("forward".into(), "blocked".into()))
        );
        assert_eq!(c.last_rule(), Some("explore"));
    }
}
