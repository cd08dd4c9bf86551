# geosem ROS 2 parameters (ROS 2 parameter-file format).
#   geosem ros --params adapters/ros/params/geosem.yaml
#   geosem ros sim-bridge --world paper-cup --params adapters/ros/params/geosem.yaml
geosem:
  ros__parameters:
    target: ""                      # non-empty: start looking at once, without a goal
    camera_topic: /camera/image_raw # sensor_msgs/Image, rgb8 or bgr8
    image_reliability: reliable     # best_effort for SensorDataQoS cameras
    cmd_vel_topic: /cmd_vel         # geometry_msgs/Twist
    map_topic: /geosem/map          # visualization_msgs/MarkerArray (latched)
    status_topic: /geosem/status    # std_msgs/String, JSON (latched)
    outcome_topic: /geosem/outcome  # std_msgs/String "moved" / "blocked", from the base (optional)
    action_name: /find_object       # geosem_interfaces/action/FindObject
    odom_topic: /odom               # nav_msgs/Odometry: each step ends when measured ("": timed steps, open loop)
    odom_timeout_s: 2.0             # no odometry progress this long: the step is blocked, s
    odom_frame: odom
    base_frame: base_link
    tf_topic: /tf                   # the node publishes map_frame -> odom_frame here
    diagnostics_topic: /diagnostics # diagnostic_msgs/DiagnosticArray: frames, latencies
    camera_timeout_s: 5.0           # a goal and no camera frame this long: a warning (log, status, diagnostics)
    linear_speed: 0.5               # m/s
    angular_speed: 1.5707963        # rad/s
    step_m: 0.25                    # one forward/backward step, m
    rotation_step: 0.7853982        # one rotation step, rad (45 or 90 degrees)
    settle_s: 0.2                   # wait after a motion before a frame is used, s
    outcome_timeout_s: 0.0          # > 0: wait up to this long for the base's moved/blocked report (the sim bridge sends one)
    max_steps: 500
    detector: colour-key            # colour-key (simulation) | onnx (real camera; in `geosem ros` by default)
    onnx_model: ""                  # detector: onnx: YOLOX / YOLOv8 .onnx file, e.g. /opt/models/yolox_nano.onnx
    onnx_classes: ""                # class names, one per line ("": model metadata or *classes.txt beside the model)
    onnx_class_map: ""              # model label -> ontology class YAML ("": the built-in COCO map)
    onnx_score_threshold: 0.3
    onnx_threads: 1                 # ONNX Runtime intra-op threads (0: ONNX Runtime chooses)
    onnx_fallback_model: ""         # optional second model, run when the first finds nothing
    camera_hfov_deg: 70.0
    free_space: unknown             # detector: onnx: unknown (every area open) | appearance (the floor from the camera's image) | onnx (a segmentation model's floor labels)
    free_space_model: ""            # free_space: onnx: the ADE20K-style segmentation model file
    free_space_floor_labels: [3, 28] # free_space: onnx: the floor labels, 0-based (ADE20K floor, rug)
    camera_height_m: 0.8            # free_space: appearance | onnx: the camera above the floor, m
    camera_pitch_deg: -20.0         # free_space: appearance | onnx: degrees, negative looking down
    sim_world: ""                   # colour-key: the simulator world whose camera to assume
    map_frame: geosem_map           # the GeoSem map: the robot's pose at the goal's start
    loopback_only: true             # false: DDS on all interfaces (RViz on another host)
    serve_port: 0                   # > 0: the browser viewer of the node's episodes on this port (geosem watch's page)
    serve_bind: 127.0.0.1           # the viewer's address; another one makes it reachable from the network
    params_file: ""                 # the rules' thresholds and weights (rules/params.yaml's format, read at start-up; an error names its line); "": the checkout's rules/params.yaml, else the built-in one

geosem_sim_bridge:
  ros__parameters:
    camera_topic: /camera/image_raw
    cmd_vel_topic: /cmd_vel
    outcome_topic: /geosem/outcome
    sim_status_topic: /geosem/sim/status
    camera_rate_hz: 10.0
    odom_topic: /odom
    tf_topic: /tf
    odom_frame: odom
    base_frame: base_link
    slip: 0.0                       # the base moves this fraction slower than commanded
    actuation: ""                   # actuation noise as `geosem run --actuation` (stall=0.05,odometry=0.02); "": the world's
    loopback_only: true
