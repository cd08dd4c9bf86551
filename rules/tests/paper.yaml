# The paper's two scenes (section V).
cases:
  - name: first scene, target close and seen in the last frames from three poses -> stop found
    facts:
      target: Orange
      detections:
        - {class: Orange, confidence: 0.9, area: middle, distance: 0.9, track: 1}
        - {class: Bowl, confidence: 0.8, area: middle, distance: 1.0}
      free: {left: 2.0, middle: 0.9, right: 2.0}
      sightings: [[0, 1, 0], [1, 1, 1], [2, 1, 2]]
    expect:
      action: stop_found
      rule: target_found
      relations:
        target_close: [[0, middle, 0.9]]

  - name: real-world case, bottle and table seen, chair a relative occlusion -> forward toward them
    facts:
      target: Cup
      detections:
        - {class: Bottle, confidence: 0.8, area: middle}
        - {class: DiningTable, confidence: 0.75, area: middle}
        - {class: Chair, confidence: 0.9, area: middle}
        - {class: Sofa, confidence: 0.6, area: right}
      free: {left: 1.5, middle: 2.0, right: 1.0}
    expect:
      action: forward
      rule: relational_objects
      contains:
        # the knowledge says what the paper says it does
        rel: [[colocated, Bottle, "*"], [on_top_of, DiningTable, "*"], [occluded_by, Chair, "*"]]
      relations:
        best_area: [[middle, "*"]]

  - name: real-world case, the chair is close ahead -> go around it (Manhattan block)
    facts:
      target: Cup
      detections:
        - {class: Bottle, confidence: 0.8, area: middle}
        - {class: DiningTable, confidence: 0.75, area: middle}
        - {class: Chair, confidence: 0.9, area: middle}
      free: {left: 1.5, middle: 0.3, right: 1.0}
    expect:
      action: bypass
      rule: bypass_obstacle
      contains:
        removed: [[middle, "*"]]
