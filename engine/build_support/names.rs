// The names the engine itself matches in what the rules derive: the plans
// it expands, the areas it reads and how a rule says it takes a plan's
// next step. One definition: engine/build.rs checks rules/policy.dl against
// them (build_support/contract.rs) and the engine's code uses them
// (engine/src/names.rs), so a rules file that renames one fails the build
// at its line instead of silently changing what the engine does.
// Included (not a module), without dependencies.

/// The Manhattan block around an obstacle: a plan, and the pseudo-action a
/// rule proposes to start it.
pub(crate) const PLAN_BYPASS: &str = "bypass";
/// The way back to a promising visited place: a plan, and its pseudo-action.
pub(crate) const PLAN_BACKTRACK: &str = "backtrack";
/// Every plan: what `plan_step` facts carry.
pub(crate) const PLANS: [&str; 2] = [PLAN_BYPASS, PLAN_BACKTRACK];
/// The way ahead: its free floor is how far the robot sees it can drive.
pub(crate) const AREA_MIDDLE: &str = "middle";
/// The sides a bypass chooses between (the one with more free floor).
pub(crate) const AREA_LEFT: &str = "left";
pub(crate) const AREA_RIGHT: &str = "right";
/// The areas of the default layout, left to right (a configured layout
/// must keep [`AREA_MIDDLE`]).
pub(crate) const AREAS: [&str; 3] = [AREA_LEFT, AREA_MIDDLE, AREA_RIGHT];
/// A winning candidate of a rule named this and a plan (`continue_bypass`,
/// or `continue_{plan}`) takes the next step of the plan being followed;
/// any other winner ends the plan.
pub(crate) const CONTINUE_PREFIX: &str = "continue_";
