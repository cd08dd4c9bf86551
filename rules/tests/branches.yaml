# Every branch of Algorithm 1, one case or more each.
cases:
  - name: target glimpsed far away -> approach it
    facts:
      target: Cup
      detections: [{class: Mug, confidence: 0.7, area: left}]
      free: {left: 4.0, middle: 3.0, right: 3.0}
    expect:
      action: rotate_left
      rule: approach_target
      relations:
        target_close: []

  - name: target below found confidence is only glimpsed, not found
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.35, area: middle}]
      free: {left: 1.0, middle: 0.8, right: 1.0}
    expect:
      action: forward
      rule: approach_target
      relations:
        target_seen: []

  - name: a Mug counts as a Cup (class hierarchy)
    facts:
      target: Cup
      detections: [{class: Mug, confidence: 0.9, area: middle, distance: 0.8, track: 1}]
      free: {middle: 0.8}
      sightings: [[0, 1, 0], [1, 1, 1], [2, 1, 2]]
    expect:
      action: stop_found
      contains:
        target_class: [[Mug]]

  - name: target lost from view at this location -> turn back to it
    facts:
      target: Cup
      target_memory: rotate_right
      detections: [{class: Sofa, confidence: 0.8, area: middle}]
    expect:
      action: rotate_right
      rule: target_memory

  - name: low landmark score -> backtrack to the best candidate point
    facts:
      target: Cup
      detections: [{class: Toilet, confidence: 0.8, area: middle}]
      recent_landmark: 0.8
      steps_since_backtrack: 10
      backtrack_candidates: [[0, 0, 2, 0.6, 5], [3, 1, 4, 0.2, 2]]
    knowledge:
      rows: {rel: []}
    expect:
      action: backtrack
      rule: landmark_low_backtrack
      relations:
        best_backtrack: [[0, 0, 2, 0.6]]

  - name: landmark not low right after a backtrack (window) -> no backtrack
    facts:
      target: Cup
      detections: [{class: Toilet, confidence: 0.8, area: middle}]
      recent_landmark: 0.8
      steps_since_backtrack: 2
      backtrack_candidates: [[0, 0, 2, 0.6, 5]]
    knowledge:
      rows: {rel: []}
    expect:
      relations:
        landmark_low: []

  - name: restricted object removes its area, even with a relational object in it
    facts:
      target: Cup
      detections:
        - {class: SecuritySign, confidence: 0.9, area: right}
        - {class: Desk, confidence: 0.9, area: right}
        - {class: Bottle, confidence: 0.5, area: left}
    expect:
      action: rotate_left
      rule: relational_objects
      contains:
        removed: [[right, "restricted SecuritySign"]]
      absent:
        open_area: [[right]]

  - name: believed zone restricted -> leave
    facts:
      target: Cup
      detections:
        - {class: Monitor, confidence: 0.9, area: middle}
    knowledge:
      rows:
        located_at: [[Monitor, SecurityRoom, 0.95], [Monitor, Office, 0.5]]
    expect:
      rule: leave_restricted
      relations:
        believed_zone: [[SecurityRoom, 0.855]]

  - name: a restricted marker seen from outside does not make the zone restricted
    facts:
      target: Cup
      detections:
        - {class: SecuritySign, confidence: 0.9, area: middle}
    expect:
      relations:
        believed_zone: []

  - name: obstacle close in an area removes it
    facts:
      target: Cup
      detections:
        - {class: Chair, confidence: 0.9, area: middle}
        - {class: Bottle, confidence: 0.9, area: right}
      free: {left: 2.0, middle: 0.3, right: 2.0}
    expect:
      # the centroid (0.70) is ahead, where the chair is: go around it
      action: bypass
      rule: bypass_obstacle
      contains:
        removed: [[middle, "obstacle Chair at 0.30 m"]]
      absent:
        open_area: [[middle]]

  - name: zone relation low and a door in view -> go to the door
    facts:
      target: Orange
      detections:
        - {class: Desk, confidence: 0.9, area: middle}
        - {class: Laptop, confidence: 0.8, area: middle}
        - {class: Door, confidence: 0.7, area: right}
    expect:
      action: rotate_right
      rule: zone_low_passage
      contains:
        zone_low: [[Office, 0]]

  - name: zone relation low, the door ahead but the step to it was blocked -> around the obstacle
    facts:
      target: Orange
      detections:
        - {class: Desk, confidence: 0.9, area: left}
        - {class: Door, confidence: 0.7, area: middle}
      last: [forward, blocked]
    expect:
      action: bypass
      rule: zone_low_passage_bypass

  - name: zone relation low, the door ahead and the last step moved -> straight on, no bypass
    facts:
      target: Orange
      detections:
        - {class: Desk, confidence: 0.9, area: left}
        - {class: Door, confidence: 0.7, area: middle}
      last: [forward, moved]
    expect:
      action: forward
      rule: zone_low_passage
      absent:
        candidate: [["*", bypass, zone_low_passage_bypass, "*", "*"]]

  - name: zone relation high -> the door is not chosen, relational objects are
    facts:
      target: Orange
      detections:
        - {class: Fridge, confidence: 0.9, area: left}
        - {class: CounterTop, confidence: 0.8, area: left}
        - {class: Door, confidence: 0.7, area: right}
    expect:
      action: rotate_left
      rule: relational_objects
      relations:
        zone_low: []

  - name: relational objects in two areas -> the area with the highest RP x confidence
    facts:
      target: Cup
      detections:
        - {class: Bottle, confidence: 0.9, area: left, x: 0.1}
        - {class: DiningTable, confidence: 0.8, area: right, x: 0.9}
        - {class: Chair, confidence: 0.4, area: right, x: 0.9}
    knowledge:
      rows:
        rel: [[colocated, Bottle, 0.1], [on_top_of, DiningTable, 0.9], [occluded_by, Chair, 0.6]]
    expect:
      action: rotate_right
      relations:
        # right: 0.9 x 0.8 + 0.6 x 0.4 = 0.96 beats left: 0.1 x 0.9 = 0.09;
        # the centroid (0.09 x 0.1 + 0.96 x 0.9) / 1.05 = 0.83 is past the
        # turn threshold 0.32 from the centre
        area_score: [[left, 0.09], [right, 0.96]]
        best_area: [[right, 0.96]]
        centroid: [[0.831]]

  - name: relational objects near the centre -> forward, a turn would overshoot
    facts:
      target: Cup
      detections:
        - {class: Bottle, confidence: 0.9, area: right, x: 0.7}
    expect:
      action: forward
      rule: relational_objects
      relations:
        rel_direction: [[forward]]

  - name: RP is beta times the mean of the distinct relations (beta = 2)
    facts:
      target: Cup
      detections: [{class: Bottle, confidence: 1.0, area: middle}]
    knowledge:
      rows:
        rel: [[colocated, Bottle, 0.6], [occluded_by, Bottle, 0.2]]
    params: {beta: 2.0}
    expect:
      relations:
        rp: [[Bottle, 0.8]]

  - name: landmark score follows the paper's formula
    facts:
      target: Cup
      scan: [2, 8, 0]
      detections:
        - {class: Bottle, confidence: 1.0, area: middle}
        - {class: Sofa, confidence: 1.0, area: left}
    knowledge:
      rows:
        rel: [[colocated, Bottle, 0.6]]
        located_at: [[Sofa, LivingRoom, 0.8]]
        target_zone: [[LivingRoom, 0.5]]
    params: {alpha: 2.0}
    expect:
      relations:
        # (0.6 + 0) / 2 objects x 0.5 zone = 0.15; x alpha 2 x 2/8 = 0.075
        semantic: [[0.15]]
        landmark: [[0.075]]

  - name: nothing relational, no door, scan not full -> rotation scan
    facts:
      target: Cup
      scan: [3, 8, 0]
      detections: [{class: Toilet, confidence: 0.9, area: middle}]
    knowledge:
      rows: {rel: []}
    expect:
      action: rotate_left
      rule: rotation_scan

  - name: scan full, a good heading remembered -> turn to it
    facts:
      target: Cup
      scan: [8, 8, 1]
      best_heading: [rotate_right, 0.7]
    expect:
      action: rotate_right
      rule: scan_best_heading

  - name: nothing relational, scanned nearby, free space ahead -> forward
    facts:
      target: Cup
      scan: [1, 8, 1]
      free: {left: 1.0, middle: 2.5, right: 1.0}
    expect:
      action: forward
      rule: free_space

  - name: free space only to the right -> turn right
    facts:
      target: Cup
      scan: [1, 8, 1]
      free: {left: 0.2, middle: 0.2, right: 2.0}
    expect:
      action: rotate_right
      rule: free_space

  - name: else the last step
    facts:
      target: Cup
      scan: [1, 8, 1]
      last: [rotate_left, moved]
      free: {left: 0.2, middle: 0.2, right: 0.2}
    expect:
      rule: last_step
      action: rotate_left

  - name: scan full and no frontier left -> stop, target not found
    facts:
      target: Cup
      scan: [8, 8, 1]
      frontier: 0
      last: [rotate_left, blocked]
      free: {left: 0.2, middle: 0.2, right: 0.2}
    expect:
      action: stop_not_found
      rule: target_not_found

  - name: nothing else applies (scan full, frontier left, no free floor, no last step) -> the default turn
    facts:
      target: Cup
      scan: [8, 8, 1]
      frontier: 3
      free: {left: 0.2, middle: 0.2, right: 0.2}
    expect:
      action: rotate_left
      rule: default_turn

  - name: the last step moved -> repeated, the default turn does not win
    facts:
      target: Cup
      scan: [8, 8, 1]
      frontier: 3
      last: [forward, moved]
      free: {left: 0.2, middle: 0.2, right: 0.2}
    expect:
      rule: last_step
      contains:
        candidate: [["*", rotate_left, default_turn, "*", "*"]]

  - name: a plan of the floor grid's backtrack in progress is continued
    facts:
      target: Cup
      plan_step: [rotate_right, backtrack]
    expect:
      action: rotate_right
      rule: continue_backtrack

  - name: a plan in progress is continued
    facts:
      target: Cup
      plan_step: [forward, bypass]
      detections: [{class: Bottle, confidence: 0.9, area: left}]
    expect:
      action: forward
      rule: continue_bypass
