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
mappings:
  # PDDL object -> world name (what behaviours and the sensor call the bricks).
  objects: {red-brick: red, yellow-brick: yellow, green-brick: green, white-brick: white}
  # M_act: action schema -> behaviour, parameters, completion criterion.
  actions:
    fill-area1:
      behavior: collect
      params: {item: "?item", source: field, destination: area1}
      complete_when: "count(fill-area1 ?item) >= size(area1)"
    empty-area1:
      behavior: collect
      params: {item: "?item", source: area1, destination: field}
      complete_when: "count(empty-area1 ?item) >= size(area1)"
    fill-area2:
      behavior: collect
      params: {item: "?item", source: field, destination: area2}
      complete_when: "count(fill-area2 ?item) >= size(area2)"
    empty-area2:
      behavior: collect
      params: {item: "?item", source: area2, destination: field}
      complete_when: "count(empty-area2 ?item) >= size(area2)"
    fill-area3:
      behavior: collect
      params: {item: "?item", source: field, destination: area3}
      complete_when: "count(fill-area3 ?item) >= size(area3)"
    empty-area3:
      behavior: collect
      params: {item: "?item", source: area3, destination: field}
      complete_when: "count(empty-area3 ?item) >= size(area3)"
    fill-area4:
      behavior: collect
      params: {item: "?item", source: field, destination: area4}
      complete_when: "count(fill-area4 ?item) >= size(area4)"
    empty-area4:
      behavior: collect
      params: {item: "?item", source: area4, destination: field}
      complete_when: "count(empty-area4 ?item) >= size(area4)"
  # M_pred: predicate -> expression over this epoch's token counts, the plan's initial
  # state (init) and fresh sensor reports. A predicate keeps its initial value until
  # the action that changes it is complete (hysteresis), so a half-filled area does not
  # trigger a replan; see pgswarm/executive/README.md. Viewed (a robot's own whole view
  # of a finished row; viewed() implies sensed()), an area contains a colour only with a
  # full row of it and is empty (fillable) while no colour fills it: a finished row found
  # a brick short is refilled.
  predicates:
    area1-empty: >-
      if(sensed(area1),
           if(viewed(area1),
             sensor(area1, red-brick) < size(area1) and sensor(area1, yellow-brick) < size(area1)
               and sensor(area1, green-brick) < size(area1) and sensor(area1, white-brick) < size(area1),
             if(init(area1-empty), sensor(area1) < size(area1), sensor(area1) == 0)),
           if(init(area1-empty), count(fill-area1 *) - count(empty-area1 *) < size(area1),
             size(area1) + count(fill-area1 *) - count(empty-area1 *) <= 0))
    area1-contains: >-
      if(sensed(area1),
           if(init(area1-contains ?item) and not viewed(area1), sensor(area1, ?item) > 0,
              sensor(area1, ?item) >= size(area1)),
           if(init(area1-contains ?item),
             size(area1) + count(fill-area1 ?item) - count(empty-area1 ?item) > 0,
             count(fill-area1 ?item) - count(empty-area1 ?item) >= size(area1)))
    area2-empty: >-
      if(sensed(area2),
           if(viewed(area2),
             sensor(area2, red-brick) < size(area2) and sensor(area2, yellow-brick) < size(area2)
               and sensor(area2, green-brick) < size(area2) and sensor(area2, white-brick) < size(area2),
             if(init(area2-empty), sensor(area2) < size(area2), sensor(area2) == 0)),
           if(init(area2-empty), count(fill-area2 *) - count(empty-area2 *) < size(area2),
             size(area2) + count(fill-area2 *) - count(empty-area2 *) <= 0))
    area2-contains: >-
      if(sensed(area2),
           if(init(area2-contains ?item) and not viewed(area2), sensor(area2, ?item) > 0,
              sensor(area2, ?item) >= size(area2)),
           if(init(area2-contains ?item),
             size(area2) + count(fill-area2 ?item) - count(empty-area2 ?item) > 0,
             count(fill-area2 ?item) - count(empty-area2 ?item) >= size(area2)))
    area3-empty: >-
      if(sensed(area3),
           if(viewed(area3),
             sensor(area3, red-brick) < size(area3) and sensor(area3, yellow-brick) < size(area3)
               and sensor(area3, green-brick) < size(area3) and sensor(area3, white-brick) < size(area3),
             if(init(area3-empty), sensor(area3) < size(area3), sensor(area3) == 0)),
           if(init(area3-empty), count(fill-area3 *) - count(empty-area3 *) < size(area3),
             size(area3) + count(fill-area3 *) - count(empty-area3 *) <= 0))
    area3-contains: >-
      if(sensed(area3),
           if(init(area3-contains ?item) and not viewed(area3), sensor(area3, ?item) > 0,
              sensor(area3, ?item) >= size(area3)),
           if(init(area3-contains ?item),
             size(area3) + count(fill-area3 ?item) - count(empty-area3 ?item) > 0,
             count(fill-area3 ?item) - count(empty-area3 ?item) >= size(area3)))
    area4-empty: >-
      if(sensed(area4),
           if(viewed(area4),
             sensor(area4, red-brick) < size(area4) and sensor(area4, yellow-brick) < size(area4)
               and sensor(area4, green-brick) < size(area4) and sensor(area4, white-brick) < size(area4),
             if(init(area4-empty), sensor(area4) < size(area4), sensor(area4) == 0)),
           if(init(area4-empty), count(fill-area4 *) - count(empty-area4 *) < size(area4),
             size(area4) + count(fill-area4 *) - count(empty-area4 *) <= 0))
    area4-contains: >-
      if(sensed(area4),
           if(init(area4-contains ?item) and not viewed(area4), sensor(area4, ?item) > 0,
              sensor(area4, ?item) >= size(area4)),
           if(init(area4-contains ?item),
             size(area4) + count(fill-area4 ?item) - count(empty-area4 ?item) > 0,
             count(fill-area4 ?item) - count(empty-area4 ?item) >= size(area4)))

default_layout: physical
layouts:
  # The paper's physical runs: 16 bricks (4 per area), up to 4 LoCoBots, a small crowded arena.
  physical:
    arena: {size: [2.4, 2.0]}
    wall_height: 0.30
    field: {center: [0.0, -0.35], size: [2.0, 1.0]}
    # Listed from the wall outward: area1 is farthest from the field. A LoCoBot facing the wall
    # grasps a brick across its 31.8 mm side, so it lays bricks long axis toward the wall:
    # rows are 70 mm deep (63.6 mm brick + play) on a 75 mm pitch.
    areas:
      area1: {center: [0.0, 0.955], size: [0.40, 0.07], capacity: 4}
      area2: {center: [0.0, 0.880], size: [0.40, 0.07], capacity: 4}
      area3: {center: [0.0, 0.805], size: [0.40, 0.07], capacity: 4}
      area4: {center: [0.0, 0.730], size: [0.40, 0.07], capacity: 4}
    bricks: {red: 4, yellow: 4, green: 4, white: 4}
    robots: 4
    tags:             # tag36h11, one per side as in the paper; position on the inner wall face
      - {id: 0, position: [-0.70, 1.00, 0.15], facing: [0, -1], size: 0.12}
      - {id: 1, position: [1.20, 0.00, 0.15], facing: [-1, 0], size: 0.12}
      - {id: 2, position: [0.00, -1.00, 0.15], facing: [0, 1], size: 0.12}
      - {id: 3, position: [-1.20, 0.00, 0.15], facing: [1, 0], size: 0.12}
    sensor: {position: [0.0, 0.6], range: 0.8}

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
    sensor: {position: [0.0, 3.2], range: 2.5}
