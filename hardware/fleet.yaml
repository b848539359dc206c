# The lab's LoCoBot fleet: robots, arena, network, key and safety numbers.
# Read by `pgswarm agent --hardware hardware/fleet.yaml --robot locobotN` (one agent per robot,
# on that robot's computer). Relative paths are relative to this file. See hardware/README.md.
fleet: lab
scenario: brick_layering      # a shipped scenario's name (pgswarm/assets/scenarios/) or a folder
layout: physical              # the scenario layout that matches the real arena
robots:                       # name = the agent id; namespace = the Interbotix robot_name
  - {name: locobot1, namespace: locobot1, camera: cameras/locobot1.yaml}
  - {name: locobot2, namespace: locobot2, camera: cameras/locobot2.yaml}
  - {name: locobot3, namespace: locobot3, camera: cameras/locobot3.yaml}
  - {name: locobot4, namespace: locobot4, camera: cameras/locobot4.yaml}
arena:
  size: [2.4, 2.0]            # inner wall faces, x by y [m] (the layout's arena)
  tag_map: arena_tags.yaml    # measured tag corners in the world frame [m]
network:
  domain_id: 14               # ROS_DOMAIN_ID of every robot and the operator
  dds_config: dds/cyclonedds_lab.xml
  token_topic: pgswarm/tokens # authenticated success tokens (std_msgs/UInt8MultiArray)
  estop_topic: pgswarm/estop  # std_msgs/Bool: true halts every robot within a control period
  tick_topic: pgswarm/tick    # agents' tick reports (the twin's lock-step; unused on robots)
  use_sim_time: false         # real robots: ROS time is the wall clock
  area_counts_topic: null     # no external area sensor: `pgswarm run --world hardware` cannot verify the goal
# The fleet's shared HMAC key. NEVER inside a repository: make it once with
#   pgswarm agent --make-key ~/.config/pgswarm/fleet.key
# and copy it (scp, mode 600) to every robot.
key_file: ~/.config/pgswarm/fleet.key
safety:
  control_period: 0.05        # agent tick [s]
  watchdog: 0.5               # zero twist after the agent stalls this long [s]
  stale_after: 1.0            # a sensor silent this long is an error [s]
  startup_timeout: 30.0       # wait for the driver's first messages [s]
  max_linear: 0.3             # base speed clamp [m/s] (LoCoBot limit 0.46)
  max_angular: 1.5            # [rad/s] (limit 1.9)
  gripper_pwm: 250            # Interbotix gripper PWM (open +, close -)
topic_map: null               # null: the shipped pgswarm/hardware/topic_map.yaml
topic_variants: []            # e.g. [kobuki] for a Kobuki base, [realsense_nested]
