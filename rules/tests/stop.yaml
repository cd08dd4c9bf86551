# The stop: a distance estimated from the class's typical size
# (ontology/sizes.ttl through object_size.rq; det_distance) is the only
# distance a stop reads.
cases:
  - name: a keyboard 2.34 m away behind a door post, the step toward it blocked -> no stop
    facts:
      target: Keyboard
      detections: [{class: Keyboard, confidence: 0.9, area: middle, x: 0.5, distance: 2.34}]
      free: {left: 3.0, middle: 0.2, right: 3.0}
      last: [forward, blocked]
    expect:
      relations:
        target_close: []
      absent:
        candidate: [["*", stop_found, "*", "*", "*"]]

  - name: a target with no distance estimate is never close, however near the floor under it -> no stop
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5}]
      free: {left: 3.0, middle: 0.5, right: 3.0}
      last: [forward, blocked]
    expect:
      relations:
        target_close: []
      absent:
        candidate: [["*", stop_found, "*", "*", "*"]]

  - name: blocked toward a target estimated within found_blocked -> stop, its estimate is the distance
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 1.3}]
      free: {left: 3.0, middle: 0.2, right: 3.0}
      last: [forward, blocked]
    expect:
      action: stop_found
      rule: target_found
      relations:
        target_close: [[0, middle, 1.3]]

  - name: every class the target can be has a typical size from the knowledge
    facts:
      target: Cup
    expect:
      contains:
        object_size: [[Cup, 0.081, 0.122, 0.081], [Mug, 0.091, 0.104, 0.091], [Keyboard, 0.44, 0.03, 0.14], [Towel, "*", "*", "*"]]
