//! How an episode scores, one definition for every caller: `geosem run`
//! and the play page ([`crate::run_episode`]), the bench (its rows and
//! tables) and the ROS sim bridge (its status). All of it is ground truth,
//! read from the simulator only to score, never by a policy.
//!
//! - SPL (Anderson et al. 2018): success weighted by the shortest path
//!   over the path driven.
//! - SoftSPL: progress toward the goal (how much of the shortest path's
//!   distance is gone) weighted the same way, so a near miss scores.
//! - Distance to goal: the geodesic lattice distance left to a success
//!   pose, 0 at one.

use crate::Sim;

/// Where the robot stands toward its target now: what the end of an
/// episode and the ROS sim bridge's status report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standing {
    /// At a success pose ([`Sim::is_success_pose`]): an instance of the
    /// target in view within the success distance.
    pub at_goal: bool,
    /// Straight-line distance to the nearest instance of the target
    /// ([`Sim::distance_to_target`]); `None` when the world has none.
    pub distance_to_target: Option<f32>,
}

impl Standing {
    pub fn of(sim: &Sim, target: &str) -> Standing {
        Standing {
            at_goal: sim.is_success_pose(target),
            distance_to_target: sim.distance_to_target(target),
        }
    }
}

/// The geodesic distance (metres) from the robot to the nearest success
/// pose over its own lattice: 0 at one (`at_goal`), else the lattice path
/// ([`Sim::shortest_success_path`]), else (no success pose reachable from
/// here) the straight line to the target; `None` when the world has no
/// instance of it.
pub fn distance_to_goal(sim: &Sim, target: &str, at_goal: bool) -> Option<f64> {
    if at_goal {
        return Some(0.0);
    }
    sim.shortest_success_path(target)
        .or_else(|| sim.distance_to_target(target).map(f64::from))
}

/// Success weighted by path length: `shortest / max(path, shortest)` on
/// success, 0 otherwise; 1 on success when no shortest path is known.
pub fn spl(success: bool, shortest: Option<f64>, path_length: f64) -> f64 {
    match (success, shortest) {
        (true, Some(l)) => l / path_length.max(l).max(1e-9),
        (true, None) => 1.0,
        _ => 0.0,
    }
}

/// SoftSPL: the progress toward the goal, `1 - distance_to_goal /
/// shortest` clamped to `0..=1`, weighted like SPL by `shortest / max(path,
/// shortest)`. With no shortest path to measure progress by (unknown, or 0:
/// the start is a success pose) it is 1 on success and 0 otherwise; an
/// unknown distance to the goal is no progress.
pub fn soft_spl(
    success: bool,
    shortest: Option<f64>,
    distance_to_goal: Option<f64>,
    path_length: f64,
) -> f64 {
    let l = match shortest {
        Some(l) if l > 0.0 => l,
        _ => return if success { 1.0 } else { 0.0 },
    };
    let d = distance_to_goal.unwrap_or(l);
    let progress = (1.0 - d / l).clamp(0.0, 1.0);
    progress * l / path_length.max(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spl_of_a_failure_is_0() {
        assert_eq!(spl(false, Some(3.0), 3.0), 0.0);
        assert_eq!(spl(false, None, 0.0), 0.0);
    }

    #[test]
    fn spl_of_the_shortest_path_is_1() {
        assert_eq!(spl(true, Some(4.25), 4.25), 1.0);
    }

    #[test]
    fn spl_of_a_detour_is_shortest_over_driven() {
        assert!((spl(true, Some(2.0), 8.0) - 0.25).abs() < 1e-12);
        // A path shorter than the shortest (rounding) counts as the shortest.
        assert_eq!(spl(true, Some(2.0), 1.5), 1.0);
    }

    #[test]
    fn spl_of_a_success_with_no_known_shortest_path_is_1() {
        assert_eq!(spl(true, None, 7.0), 1.0);
        // Start at a success pose, nothing driven: no division by zero.
        assert!(spl(true, Some(0.0), 0.0).is_finite());
    }

    #[test]
    fn soft_spl_of_the_shortest_path_to_the_goal_is_1() {
        assert_eq!(soft_spl(true, Some(5.0), Some(0.0), 5.0), 1.0);
        // Progress counts without success: a stop short of the goal.
        assert_eq!(soft_spl(false, Some(5.0), Some(0.0), 5.0), 1.0);
    }

    #[test]
    fn soft_spl_is_the_share_of_the_distance_gone_weighted_by_efficiency() {
        // Half the way gone, on a path twice the shortest.
        let s = soft_spl(false, Some(4.0), Some(2.0), 8.0);
        assert!((s - 0.25).abs() < 1e-12, "{s}");
    }

    #[test]
    fn soft_spl_of_going_farther_away_is_0_not_negative() {
        assert_eq!(soft_spl(false, Some(4.0), Some(6.0), 3.0), 0.0);
    }

    #[test]
    fn soft_spl_without_a_shortest_path_is_success() {
        assert_eq!(soft_spl(true, Some(0.0), Some(0.0), 0.0), 1.0);
        assert_eq!(soft_spl(false, Some(0.0), Some(1.0), 2.0), 0.0);
        assert_eq!(soft_spl(false, None, Some(1.0), 2.0), 0.0);
        assert_eq!(soft_spl(true, None, None, 2.0), 1.0);
    }

    #[test]
    fn soft_spl_with_an_unknown_distance_to_goal_is_no_progress() {
        assert_eq!(soft_spl(false, Some(3.0), None, 3.0), 0.0);
    }
}
