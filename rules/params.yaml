# The thresholds and weights of the policy: every value the rules read by
# name (param(name, value) in rules/policy.dl) or the engine reads itself.
# This file is the only place they are written.
#
# Each entry: value, unit, range [lowest, highest] (a value outside is an
# error that names this file and line) and what it does. `geosem run`,
# `geosem bench`, `geosem rules test` and the ROS node read it at run time
# (inside the checkout this file; else the copy built in; `--params FILE`
# names another one): a change needs no build. A fixture case may override
# any of them (`params:` in rules/tests/*.yaml).

# ------------------------------------------------------------ the target
found_confidence:
  value: 0.5
  unit: confidence
  range: [0, 1]
  doc: A target detection at least this confident is seen well (target_seen).
glimpse_confidence:
  value: 0.3
  unit: confidence
  range: [0, 1]
  doc: A target detection at least this confident is a glimpse, approached and counted toward the stop.
found_estimate:
  value: 1.2
  unit: m
  range: [0, 10]
  doc: A target whose distance (box size, fused over its sightings) is estimated this near is close enough to stop.
found_blocked:
  value: 1.4
  unit: m
  range: [0, 10]
  doc: Close enough to stop when the step toward the target was blocked, or a step nearer lost it over the top of the view.
confirm_k:
  value: 3
  unit: frames
  range: [1, 100]
  doc: The stop is confirmed over the stream when the target's track was seen in at least this many of the last confirm_n frames.
confirm_n:
  value: 5
  unit: frames
  range: [1, 100]
  doc: The frames the stop's confirmation counts (at most those of the last window_s seconds of event time).
confirm_poses:
  value: 2
  unit: poses
  range: [1, 100]
  doc: The confirming sightings come from at least this many poses (cell and heading), or from one pose the robot left and came back to.

# ------------------------------------------------------------ turning
turn_threshold:
  value: 0.32
  unit: image widths
  range: [0, 0.5]
  doc: Turn toward something only when it is more than this off the image centre, else go ahead. Runs set it from the rotation step and the camera (half a turn, at most 0.45); fixture cases read this value.
max_spins:
  value: 12
  unit: rotations
  range: [1, 1000]
  doc: Rotations on the spot after which the rules stop turning toward things.
loop_visits:
  value: 4
  unit: decisions
  range: [1, 1000]
  doc: Decisions at one place and heading after which the rules that react to the view (approach a glimpse, turn back to it, head for related objects) give way to the ways on the floor grid.

# ------------------------------------------------------------ free space
obstacle_near:
  value: 0.45
  unit: m
  range: [0, 10]
  doc: An obstacle with less free floor than this in its area removes the area.
clearance:
  value: 0.5
  unit: m
  range: [0, 10]
  doc: Free floor ahead needed to step forward; also the free floor that makes a visited heading worth coming back to (the backtrack frontier).

# ------------------------------------------------------------ zones
zone_low:
  value: 0.2
  unit: probability
  range: [0, 1]
  doc: A believed zone where P(target located at it) is below this is a zone of low relation; the rules look for the way out.
zone_unknown:
  value: 0.5
  unit: probability
  range: [0, 1]
  doc: The zone factor of the landmark score when no zone is believed.

# ------------------------------------------------------------ scores
alpha:
  value: 1
  unit: weight
  range: [0, 100]
  doc: The landmark score's weight (Algorithm 1's alpha).
beta:
  value: 1
  unit: weight
  range: [0, 100]
  doc: The graph-density weight of the relation probability RP (Algorithm 1's beta).
landmark_drop:
  value: 0.5
  unit: ratio
  range: [0, 1]
  doc: The landmark score is low when it falls below this times the best of the recent path (then the robot backtracks).
landmark_window:
  value: 6
  unit: decisions
  range: [0, 1000]
  doc: Decisions since the last backtrack before a low landmark score counts.
landmark_min:
  value: 0.1
  unit: score
  range: [0, 100]
  doc: A recent best landmark score below this is no landmark (a fall from it is noise).
novelty_min:
  value: 0.5
  unit: ratio
  range: [0, 1]
  doc: A passage or a related object toward ground visited less than this part new is not headed for again.

# ------------------------------------------------------------ exploration
frontier_worth_s:
  value: 40
  unit: s
  range: [0, 10000]
  doc: Seconds of driving that unseen floor next to something worth going to (worth 1, the way out of a zone of low relation or an object related to the target) is worth. 0 takes the nearest frontier.
