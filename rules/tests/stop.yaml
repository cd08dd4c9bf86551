# The stop: a distance estimated from the class's typical size
# (ontology/sizes.ttl through object_size.rq; det_distance) is the only
# distance a stop reads, and the target is confirmed over the stream first.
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
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 1.3, track: 1}]
      sightings: [[0, 1, 0], [1, 1, 0], [2, 1, 1]]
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

  # ---- the stop is confirmed over the stream (recent_sighting, det_track;
  # params confirm_k 3 of confirm_n 5 frames, confirm_poses 2)
  - name: a single-frame sighting of the target, close, does not stop -> approach it
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 0.8, track: 4}]
      sightings: [[0, 4, 0]]
    expect:
      action: forward
      rule: approach_target
      relations:
        target_close: [[0, middle, 0.8]]
        confirmed: []
        track_hits: [[4, 1]]

  - name: a confused detection (another object called a cup) once in five frames -> no stop
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 0.3, track: 9}]
      sightings: [[0, 9, 0], [1, 2, 1], [2, 2, 2], [3, 2, 3]]
    expect:
      relations:
        confirmed: []
      absent:
        candidate: [["*", stop_found, "*", "*", "*"]]

  - name: seen in 3 of the last 5 frames from 3 poses, one track -> confirmed, stop found
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 0.8, track: 4}]
      sightings: [[0, 4, 0], [2, 4, 1], [4, 4, 2]]
    expect:
      action: stop_found
      rule: target_found
      relations:
        confirmed: [[0]]
        track_hits: [[4, 3]]
        track_poses: [[4, 3]]

  - name: seen in 3 frames but all from one pose (the robot did not move) -> not confirmed
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 0.8, track: 4}]
      sightings: [[0, 4, 0], [1, 4, 0], [2, 4, 0]]
      last: [forward, blocked]
    expect:
      relations:
        confirmed: []
        track_poses: [[4, 1]]
      absent:
        candidate: [["*", stop_found, "*", "*", "*"]]

  - name: the same poses with confirm_poses 1 -> confirmed (the parameter decides)
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 0.8, track: 4}]
      sightings: [[0, 4, 0], [1, 4, 0], [2, 4, 0]]
      last: [forward, blocked]
    params: {confirm_poses: 1}
    expect:
      action: stop_found
      relations:
        confirmed: [[0]]

  - name: three sightings but the older two are beyond the last confirm_n frames -> not confirmed
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 0.8, track: 4}]
      sightings: [[0, 4, 0], [5, 4, 1], [6, 4, 2]]
    expect:
      relations:
        confirmed: []
        track_hits: [[4, 1]]

  - name: sightings of another track do not confirm this one (a consistent position is one track)
    facts:
      target: Cup
      detections: [{class: Cup, confidence: 0.9, area: middle, x: 0.5, distance: 0.8, track: 4}]
      sightings: [[0, 4, 0], [1, 5, 1], [2, 5, 2], [3, 5, 3]]
    expect:
      relations:
        confirmed: []
        track_hits: [[4, 1]]

  - name: blocked at the furniture, close and seen in 3 frames from one pose only -> a step back for another view, no stop
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.7, area: middle, x: 0.5, distance: 1.3, track: 1}]
      sightings: [[0, 1, 0], [1, 1, 0], [4, 1, 0]]
      free: {left: 3.0, middle: 0.2, right: 3.0}
      last: [forward, blocked]
    expect:
      action: backward
      rule: confirm_from_another_pose
      absent:
        candidate: [["*", stop_found, "*", "*", "*"]]

  - name: seen from one pose, missed from the step back, seen from it again -> confirmed by the return, stop
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.7, area: middle, x: 0.5, distance: 0.8, track: 1}]
      sightings: [[0, 1, 0], [2, 1, 0], [4, 1, 0]]
      frames: [[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]]
      free: {left: 3.0, middle: 0.2, right: 3.0}
      last: [forward, moved]
    expect:
      action: stop_found
      rule: target_found
      relations:
        confirmed_by_return: [[0]]
        confirmed_by_poses: []

  - name: seen in 3 frames from one pose without leaving it -> not confirmed by a return, a step back
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.7, area: middle, x: 0.5, distance: 1.3, track: 1}]
      sightings: [[0, 1, 0], [2, 1, 0], [4, 1, 0]]
      frames: [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]
      free: {left: 3.0, middle: 0.2, right: 3.0}
      last: [forward, blocked]
    expect:
      action: backward
      rule: confirm_from_another_pose
      relations:
        returned_to: []
      absent:
        candidate: [["*", stop_found, "*", "*", "*"]]

  - name: the view from elsewhere came before the sightings, not between them -> no return
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.7, area: middle, x: 0.5, distance: 1.3, track: 1}]
      sightings: [[0, 1, 0], [1, 1, 0], [2, 1, 0]]
      frames: [[0, 0], [1, 0], [2, 0], [3, 1], [4, 1]]
      free: {left: 3.0, middle: 0.2, right: 3.0}
      last: [forward, blocked]
    expect:
      rule: confirm_from_another_pose
      relations:
        returned_to: []

  - name: seen from one pose only and the step back was blocked -> no second step back
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.7, area: middle, x: 0.5, distance: 1.1, track: 1}]
      sightings: [[0, 1, 0], [1, 1, 0], [2, 1, 0]]
      free: {left: 3.0, middle: 1.0, right: 3.0}
      last: [backward, blocked]
    expect:
      absent:
        candidate: [["*", backward, confirm_from_another_pose, "*", "*"], ["*", stop_found, "*", "*", "*"]]

  # ---- seen from one place only: a step nearer loses it (its box at the top
  # of the view, or its track lost over the top before, hidden_nearer)
  - name: close, in 1 of the last 5 frames, the box at the top of the view -> a step back, not forward
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.4, area: middle, x: 0.5, distance: 0.95, track: 3, at_top: true}]
      sightings: [[0, 3, 0]]
    expect:
      action: backward
      rule: confirm_from_farther
      relations:
        nearer_loses: [[0]]

  - name: close, in 1 of the last 5 frames, the box inside the view -> approach it, no step back
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.4, area: middle, x: 0.5, distance: 0.95, track: 3}]
      sightings: [[0, 3, 0]]
    expect:
      action: forward
      rule: approach_target
      relations:
        nearer_loses: []

  - name: close and confirmed, the box at the top of the view -> stop, no step back
    facts:
      target: Mug
      detections: [{class: Mug, confidence: 0.4, area: middle, x: 0.5, distance: 0.95, track: 3, at_top: true}]
      sightings: [[0, 3, 0], [1, 3, 1], [2, 3, 2]]
    expect:
      action: stop_found
      rule: target_found

  - name: a track lost over the top from nearer, now 1.35 m away and confirmed -> close, stop
    facts:
      target: Apple
      detections: [{class: Apple, confidence: 0.45, area: middle, x: 0.6, distance: 1.35, track: 2}]
      sightings: [[0, 2, 0], [1, 2, 1], [2, 2, 0]]
      hidden_nearer: [[2, 1.1]]
    expect:
      action: stop_found
      rule: target_found
      relations:
        target_close: [[0, middle, 1.35]]

  - name: 1.35 m away and confirmed, never lost from nearer -> not close, approach it
    facts:
      target: Apple
      detections: [{class: Apple, confidence: 0.45, area: middle, x: 0.6, distance: 1.35, track: 2}]
      sightings: [[0, 2, 0], [1, 2, 1], [2, 2, 0]]
    expect:
      action: forward
      rule: approach_target
      relations:
        target_close: []

  - name: blocked toward a small target seen with low confidence (a remote, 0.46) -> close, stop when confirmed
    facts:
      target: RemoteControl
      detections: [{class: RemoteControl, confidence: 0.46, area: middle, x: 0.6, distance: 1.3, track: 5}]
      sightings: [[0, 5, 0], [1, 5, 1], [2, 5, 1]]
      free: {left: 3.0, middle: 0.2, right: 3.0}
      last: [forward, blocked]
    expect:
      action: stop_found
      rule: target_found
