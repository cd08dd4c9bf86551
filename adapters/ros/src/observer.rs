//! [`GoalObserver`]: what watches the node's goals from outside ROS, such
//! as the browser viewer (geosem-ros-sim's `WebViewer`, the page `geosem
//! watch` serves). The node calls it on its control thread; it knows
//! nothing of how the goal is shown, so this crate depends on no viewer.

use crate::brain::{Brain, BrainDecision};
use geosem_engine::RgbImage;

/// Told when a goal begins, after each decision, and when the goal ends.
/// Calls come from the node's control thread between motions: an observer
/// that blocks delays the robot.
pub trait GoalObserver: Send {
    /// A goal for `target` starts (at most `max_steps` actions).
    fn begin(&mut self, target: &str, max_steps: u32);
    /// Decision `step` (1-based) of the running goal, taken by `brain` on
    /// `image`, `time` seconds after the goal started.
    fn step(
        &mut self,
        step: u32,
        decision: &BrainDecision,
        brain: &dyn Brain,
        image: &RgbImage,
        time: f64,
    );
    /// The goal ended: found or not, after `steps` actions and `time`
    /// seconds; `reason` is the result's reason.
    fn finish(&mut self, found: bool, steps: u32, time: f64, reason: &str);
}
