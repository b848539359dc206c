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
mappings:
  # PDDL object -> world name (what behaviours and the sensor call the bricks).
  objects: {red-brick: red, yellow-brick: yellow, green-brick: green, white-brick: white}
  # M_act: action schema -> behaviour, parameters, completion criterion.
  actions:
    fill-north1:
      behavior: collect
      params: {item: "?item", source: field, destination: north1}
      complete_when: "count(fill-north1 ?item) >= size(north1)"
    empty-north1:
      behavior: collect
      params: {item: "?item", source: north1, destination: field}
      complete_when: "count(empty-north1 ?item) >= size(north1)"
    fill-north2:
      behavior: collect
      params: {item: "?item", source: field, destination: north2}
      complete_when: "count(fill-north2 ?item) >= size(north2)"
    empty-north2:
      behavior: collect
      params: {item: "?item", source: north2, destination: field}
      complete_when: "count(empty-north2 ?item) >= size(north2)"
    fill-south1:
      behavior: collect
      params: {item: "?item", source: field, destination: south1}
      complete_when: "count(fill-south1 ?item) >= size(south1)"
    empty-south1:
      behavior: collect
      params: {item: "?item", source: south1, destination: field}
      complete_when: "count(empty-south1 ?item) >= size(south1)"
    fill-south2:
      behavior: collect
      params: {item: "?item", source: field, destination: south2}
      complete_when: "count(fill-south2 ?item) >= size(south2)"
    empty-south2:
      behavior: collect
      params: {item: "?item", source: south2, destination: field}
      complete_when: "count(empty-south2 ?item) >= size(south2)"
  # M_pred: predicate -> expression over this epoch's token counts, the plan's initial
  # state (init) and fresh external sensor reports. A predicate keeps its initial value
  # until the action that changes it is complete (hysteresis), so a half-filled area
  # does not trigger a replan; see pgswarm/executive/README.md.
  predicates:
    north1-empty: >-
      if(init(north1-empty), count(fill-north1 *) - count(empty-north1 *) < size(north1),
             size(north1) + count(fill-north1 *) - count(empty-north1 *) <= 0)
    north1-contains: >-
      if(init(north1-contains ?item),
             size(north1) + count(fill-north1 ?item) - count(empty-north1 ?item) > 0,
             count(fill-north1 ?item) - count(empty-north1 ?item) >= size(north1))
    north2-empty: >-
      if(init(north2-empty), count(fill-north2 *) - count(empty-north2 *) < size(north2),
             size(north2) + count(fill-north2 *) - count(empty-north2 *) <= 0)
    north2-contains: >-
      if(init(north2-contains ?item),
             size(north2) + count(fill-north2 ?item) - count(empty-north2 ?item) > 0,
             count(fill-north2 ?item) - count(empty-north2 ?item) >= size(north2))
    south1-empty: >-
      if(init(south1-empty), count(fill-south1 *) - count(empty-south1 *) < size(south1),
             size(south1) + count(fill-south1 *) - count(empty-south1 *) <= 0)
    south1-contains: >-
      if(init(south1-contains ?item),
             size(south1) + count(fill-south1 ?item) - count(empty-south1 ?item) > 0,
             count(fill-south1 ?item) - count(empty-south1 ?item) >= size(south1))
    south2-empty: >-
      if(init(south2-empty), count(fill-south2 *) - count(empty-south2 *) < size(south2),
             size(south2) + count(fill-south2 *) - count(empty-south2 *) <= 0)
    south2-contains: >-
      if(init(south2-contains ?item),
             size(south2) + count(fill-south2 ?item) - count(empty-south2 ?item) > 0,
             count(fill-south2 ?item) - count(empty-south2 ?item) >= size(south2))

default_layout: physical
layouts:
  physical:
    arena: {size: [2.4, 2.4]}
    wall_height: 0.30
    field: {center: [0.0, 0.0], size: [2.0, 1.6]}
    areas:
      north1: {center: [0.0, 1.155], size: [0.40, 0.07], capacity: 4}
      north2: {center: [0.0, 1.080], size: [0.40, 0.07], capacity: 4}
      south1: {center: [0.0, -1.155], size: [0.40, 0.07], capacity: 4}
      south2: {center: [0.0, -1.080], size: [0.40, 0.07], capacity: 4}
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
