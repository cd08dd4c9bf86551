# The floor grid and the distance estimate: the branches that use the
# per-column floor boundary (explore_step, approach_path) and the box-size
# distance (det_distance), and the guards against turning on the spot.
cases:
  - name: target glimpsed with low confidence but estimated near -> stop found
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.4, area: middle, distance: 1.0, track: 1}]
      free: {left: 3.0, middle: 3.0, right: 3.0}
      sightings: [[0, 1, 0], [1, 1, 1], [2, 1, 2]]
    expect:
      action: stop_found
      rule: target_found

  - name: target seen well but estimated far (the floor boundary is near) -> approach, no stop
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.8, area: middle, distance: 2.5}]
      free: {left: 0.8, middle: 0.8, right: 0.8}
    expect:
      action: forward
      rule: approach_target
      relations:
        target_close: []

  - name: blocked toward a target estimated far -> not found, a way around on the grid
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.8, area: middle, distance: 2.5}]
      last: [forward, blocked]
      approach: [rotate_left, 4.0]
    expect:
      action: rotate_left
      rule: approach_target_path
      relations:
        target_close: []

  - name: target seen before and out of view, its place estimated -> the way to a view of it
    facts:
      target: Cup
      detections: [{class: Sofa, confidence: 0.8, area: middle}]
      target_memory: rotate_right
      approach: [forward, 3.0]
    expect:
      action: forward
      rule: approach_target_path

  - name: nothing relational, a way to unseen floor -> explore it, no rotation scan
    facts:
      target: Cup
      detections: [{class: Toilet, confidence: 0.8, area: middle}]
      scan: [1, 8, 0]
      explore: [rotate_right, 2.5]
    knowledge:
      rows: {rel: []}
    expect:
      action: rotate_right
      rule: explore_frontier

  - name: a way to unseen floor replaces the landmark backtrack
    facts:
      target: Cup
      detections: [{class: Toilet, confidence: 0.8, area: middle}]
      recent_landmark: 0.8
      steps_since_backtrack: 10
      backtrack_candidates: [[0, 0, 2, 0.6, 5]]
      explore: [forward, 2.0]
    knowledge:
      rows: {rel: []}
    expect:
      action: forward
      rule: explore_frontier

  - name: relational objects to the left right after a right turn -> no turn back (explore)
    facts:
      target: Cup
      detections: [{class: DiningTable, confidence: 0.9, area: left, x: 0.1}]
      last: [rotate_right, moved]
      explore: [rotate_right, 2.0]
    expect:
      action: rotate_right
      rule: explore_frontier

  - name: turned on the spot too long -> no turn toward the glimpse, explore instead
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.4, area: left, x: 0.1}]
      spins: 20
      explore: [forward, 2.0]
    expect:
      action: forward
      rule: explore_frontier

  - name: the memory does not undo the turn toward a glimpse that was lost
    facts:
      target: Cup
      detections: [{class: Sofa, confidence: 0.8, area: middle}]
      target_memory: rotate_right
      last: [rotate_left, moved]
      last_rule: approach_target
      explore: [forward, 2.0]
    expect:
      action: forward
      rule: explore_frontier

  - name: a glimpse at the edge does not undo the turn onto the way around to the target
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.5, area: left, x: 0.1}]
      last: [rotate_right, moved]
      last_rule: approach_target_path
      approach: [forward, 1.5]
    expect:
      action: forward
      rule: approach_target_path

  - name: the same glimpse after a turn of another rule -> turn to it
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.5, area: left, x: 0.1}]
      last: [rotate_right, moved]
      last_rule: explore_frontier
      approach: [forward, 1.5]
    expect:
      action: rotate_left
      rule: approach_target

  - name: the last step forward lost the target over the top of the view, 1.3 m away -> back up to see it
    facts:
      target: Cup
      detections: [{class: CounterTop, confidence: 0.9, area: middle}]
      last: [forward, moved]
      lost_above: 1.3
      approach: [forward, 1.0]
    expect:
      action: backward
      rule: back_to_view

  - name: lost over the top of the view but estimated far -> no backing up, the way to a view
    facts:
      target: Cup
      detections: [{class: CounterTop, confidence: 0.9, area: middle}]
      last: [forward, moved]
      lost_above: 1.8
      approach: [forward, 1.0]
    expect:
      action: forward
      rule: approach_target_path

  - name: backed up to where the target left the top of the view, 1.3 m away -> stop found
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.45, area: middle, x: 0.5, distance: 1.3, track: 1}]
      sightings: [[0, 1, 0], [1, 1, 1], [2, 1, 2]]
      last: [backward, moved]
      last_rule: back_to_view
    expect:
      action: stop_found
      rule: target_found

  - name: estimated 1.3 m away but not after backing up to it -> approach, no stop
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.45, area: middle, x: 0.5, distance: 1.3}]
      last: [forward, moved]
    expect:
      action: forward
      rule: approach_target
      relations:
        target_close: []

  - name: a glimpse of the target off to the left -> turn to it
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.44, area: left, x: 0.1}]
      explore: [forward, 3.0]
      state_visits: 1
    expect:
      action: rotate_left
      rule: approach_target

  - name: the same glimpse, back here for the 4th time -> going round in a circle, the grid way instead
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.44, area: left, x: 0.1}]
      explore: [forward, 3.0]
      state_visits: 4
    expect:
      action: forward
      rule: explore_frontier
      relations:
        looping: [[4]]

  - name: related objects ahead, back here for the 4th time -> the grid way instead
    facts:
      target: Cup
      detections: [{class: DiningTable, confidence: 0.9, area: middle, x: 0.5}]
      free: {middle: 2.0}
      explore: [rotate_left, 2.0]
      state_visits: 5
    expect:
      action: rotate_left
      rule: explore_frontier
