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
    linear_speed: 0.5               # m/s
    angular_speed: 1.5707963        # rad/s
    step_m: 0.25                    # one forward/backward step, m
    rotation_step: 0.7853982        # one rotation step, rad (45 or 90 degrees)
    settle_s: 0.2                   # wait after a motion before a frame is used, s
    max_steps: 500
    detector: colour-key            # colour-key (simulation) | onnx (real camera; build with --features geosem-ros/onnx)
    onnx_model: models/yolox-nano/yolox_nano.onnx
    onnx_class_map: ""
    camera_hfov_deg: 70.0
    sim_world: ""                   # colour-key: the simulator world whose camera to assume
    map_frame: odom
    loopback_only: true             # false: DDS on all interfaces (RViz on another host)

geosem_sim_bridge:
  ros__parameters:
    camera_topic: /camera/image_raw
    cmd_vel_topic: /cmd_vel
    outcome_topic: /geosem/outcome
    sim_status_topic: /geosem/sim/status
    camera_rate_hz: 10.0
    loopback_only: true
