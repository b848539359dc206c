# The twin's AprilTag map (tag36h11): the tags of `pgswarm twin serve` (layout 'physical' of
# brick_layering), written by pgswarm.sim.tags.write_tag_map. hardware/fleet_twin.yaml reads it;
# tests/hardware/test_arena_map.py checks it against the twin's arena (1 mm, 0.1 deg). Do not edit:
# the lab's measured map is arena_tags.yaml (hardware/fleet.yaml).
family: tag36h11
layout: physical
frame: 'world: origin at the arena centre on the floor, x right, y toward the north (target) wall, z up
  [m]. Tag frame: x right and y up as seen facing the tag, z out of the tag face into the arena; size
  is the black square''s edge.'
corner_order: [top-left, top-right, bottom-right, bottom-left]
corner_order_note: as seen facing the tag (OpenCV ArUco order)
tags:
- id: 0
  size: 0.12
  center: [-0.7, 1.0, 0.15]
  normal: [0.0, -1.0, 0.0]
  quat_wxyz: [0.707106781, 0.707106781, 0.0, 0.0]
  corners:
  - [-0.76, 1.0, 0.21]
  - [-0.64, 1.0, 0.21]
  - [-0.64, 1.0, 0.09]
  - [-0.76, 1.0, 0.09]
- id: 1
  size: 0.12
  center: [1.2, 0.0, 0.15]
  normal: [-1.0, 0.0, 0.0]
  quat_wxyz: [-0.5, -0.5, 0.5, 0.5]
  corners:
  - [1.2, 0.06, 0.21]
  - [1.2, -0.06, 0.21]
  - [1.2, -0.06, 0.09]
  - [1.2, 0.06, 0.09]
- id: 2
  size: 0.12
  center: [0.0, -1.0, 0.15]
  normal: [0.0, 1.0, 0.0]
  quat_wxyz: [0.0, 0.0, 0.707106781, 0.707106781]
  corners:
  - [0.06, -1.0, 0.21]
  - [-0.06, -1.0, 0.21]
  - [-0.06, -1.0, 0.09]
  - [0.06, -1.0, 0.09]
- id: 3
  size: 0.12
  center: [-1.2, 0.0, 0.15]
  normal: [1.0, 0.0, 0.0]
  quat_wxyz: [0.5, 0.5, 0.5, 0.5]
  corners:
  - [-1.2, -0.06, 0.21]
  - [-1.2, 0.06, 0.21]
  - [-1.2, 0.06, 0.09]
  - [-1.2, -0.06, 0.09]
