# Two Walls: Brick Layering's rows split over two opposite walls so that every plan step has two
# parallel actions (two swarm groups): north1 red + south1 green, then north2 yellow + south2 white.
# Frames and units: pgswarm/scenario.py.
name: two_walls
summary: >-
  Two target walls, each with two rows filled wall-first. Every plan step holds one action per
  wall, so the swarm splits into two groups.
planning:
  domain: domain.pddl
  problem: problem.pddl

# M_act and M_pred (the executive owns and validates this section).
mappings: {}

default_layout: physical
layouts:
  physical:
    arena: {size: [2.4, 2.4]}
    wall_height: 0.30
    field: {center: [0.0, 0.0], size: [2.0, 1.6]}
    areas:
      north1: {center: [0.0, 1.170], size: [0.40, 0.04], capacity: 4}
      north2: {center: [0.0, 1.125], size: [0.40, 0.04], capacity: 4}
      south1: {center: [0.0, -1.170], size: [0.40, 0.04], capacity: 4}
      south2: {center: [0.0, -1.125], size: [0.40, 0.04], capacity: 4}
    bricks: {red: 4, yellow: 4, green: 4, white: 4}
    robots: 4
    tags:
      - {id: 0, position: [-0.70, 1.20, 0.15], facing: [0, -1], size: 0.12}
      - {id: 1, position: [1.20, 0.00, 0.15], facing: [-1, 0], size: 0.12}
      - {id: 2, position: [0.70, -1.20, 0.15], facing: [0, 1], size: 0.12}
      - {id: 3, position: [-1.20, 0.00, 0.15], facing: [1, 0], size: 0.12}
  large:
    arena: {size: [10.0, 10.0]}
    wall_height: 0.30
    field: {center: [0.0, 0.0], size: [9.0, 7.0]}
    areas:
      north1: {center: [0.0, 4.970], size: [4.80, 0.04], capacity: 64}
      north2: {center: [0.0, 4.925], size: [4.80, 0.04], capacity: 64}
      south1: {center: [0.0, -4.970], size: [4.80, 0.04], capacity: 64}
      south2: {center: [0.0, -4.925], size: [4.80, 0.04], capacity: 64}
    bricks: {red: 64, yellow: 64, green: 64, white: 64}
    robots: 32
    tags:
      - {id: 0, position: [-3.50, 5.00, 0.15], facing: [0, -1], size: 0.20}
      - {id: 1, position: [5.00, 0.00, 0.15], facing: [-1, 0], size: 0.20}
      - {id: 2, position: [3.50, -5.00, 0.15], facing: [0, 1], size: 0.20}
      - {id: 3, position: [-5.00, 0.00, 0.15], facing: [1, 0], size: 0.20}
