# The twin as a fleet: `pgswarm twin serve --agents N` serves locobot1..N over DDS on this
# machine; start one `pgswarm agent --hardware hardware/fleet_twin.yaml --robot locobotK` per
# robot. Same robots and safety numbers as fleet.yaml, loopback DDS, ROS time from /clock.
fleet: twin
scenario: brick_layering
layout: physical
robots:
  - {name: locobot1, namespace: locobot1, camera: cameras/locobot1.yaml}
  - {name: locobot2, namespace: locobot2, camera: cameras/locobot2.yaml}
  - {name: locobot3, namespace: locobot3, camera: cameras/locobot3.yaml}
  - {name: locobot4, namespace: locobot4, camera: cameras/locobot4.yaml}
arena:
  size: [2.4, 2.0]
  tag_map: arena_tags_twin.yaml  # the twin's tags, as `pgswarm twin serve` has them
network:
  domain_id: 42
  dds_config: dds/cyclonedds_loopback.xml
  token_topic: pgswarm/tokens
  estop_topic: pgswarm/estop
  tick_topic: pgswarm/tick
  use_sim_time: true
  area_counts_topic: pgswarm/area_counts   # the twin's area sensor (`twin serve` publishes it)
key_file: ~/.config/pgswarm/fleet.key
safety:
  control_period: 0.05
  watchdog: 0.5
  stale_after: 5.0            # the twin may pause (lock-step with slow agents)
  startup_timeout: 60.0
  gripper_pwm: 250
topic_map: null
topic_variants: []
