# Brick Layering (Schader & Luke): move bricks from the field into four rows against the north
# wall, red nearest the wall (area1), then yellow, green and white (area4, nearest the field).
# Frames and units: pgswarm/scenario.py (origin at the arena centre, +y toward the target wall, m).
name: brick_layering
summary: >-
  Four rows of Duplo bricks against one wall, filled farthest-first: area1 red, area2 yellow,
  area3 green, area4 white. An area can be filled or emptied only while every area in front of it
  (nearer the field) is empty.
planning:
  domain: domain.pddl
  problem: problem.pddl

# M_act and M_pred (the executive owns and validates this section).
mappings: {}

default_layout: physical
layouts:
  # The paper's physical runs: 16 bricks (4 per area), up to 4 LoCoBots, a small crowded arena.
  physical:
    arena: {size: [2.4, 2.0]}
    wall_height: 0.30
    field: {center: [0.0, -0.35], size: [2.0, 1.0]}
    areas:            # listed from the wall outward: area1 is farthest from the field
      area1: {center: [0.0, 0.970], size: [0.40, 0.04], capacity: 4}
      area2: {center: [0.0, 0.925], size: [0.40, 0.04], capacity: 4}
      area3: {center: [0.0, 0.880], size: [0.40, 0.04], capacity: 4}
      area4: {center: [0.0, 0.835], size: [0.40, 0.04], capacity: 4}
    bricks: {red: 4, yellow: 4, green: 4, white: 4}
    robots: 4
    tags:             # tag36h11, one per side as in the paper; position on the inner wall face
      - {id: 0, position: [-0.70, 1.00, 0.15], facing: [0, -1], size: 0.12}
      - {id: 1, position: [1.20, 0.00, 0.15], facing: [-1, 0], size: 0.12}
      - {id: 2, position: [0.00, -1.00, 0.15], facing: [0, 1], size: 0.12}
      - {id: 3, position: [-1.20, 0.00, 0.15], facing: [1, 0], size: 0.12}
    sensor: {position: [0.45, 0.80], range: 0.6}

  # The paper's simulation runs: 256 bricks (64 per area), 4 to 64 agents.
  large:
    arena: {size: [10.0, 8.0]}
    wall_height: 0.30
    field: {center: [0.0, -1.0], size: [9.0, 5.0]}
    areas:
      area1: {center: [0.0, 3.970], size: [4.80, 0.04], capacity: 64}
      area2: {center: [0.0, 3.925], size: [4.80, 0.04], capacity: 64}
      area3: {center: [0.0, 3.880], size: [4.80, 0.04], capacity: 64}
      area4: {center: [0.0, 3.835], size: [4.80, 0.04], capacity: 64}
    bricks: {red: 64, yellow: 64, green: 64, white: 64}
    robots: 32
    tags:
      - {id: 0, position: [-3.50, 4.00, 0.15], facing: [0, -1], size: 0.20}
      - {id: 1, position: [5.00, 0.00, 0.15], facing: [-1, 0], size: 0.20}
      - {id: 2, position: [0.00, -4.00, 0.15], facing: [0, 1], size: 0.20}
      - {id: 3, position: [-5.00, 0.00, 0.15], facing: [1, 0], size: 0.20}
    sensor: {position: [2.8, 3.6], range: 1.5}
