# edgescene scene file: the paper's setting, an indoor hall of 12 × 22 m (paper §4: 20 cameras,
# 8 persons). Format: docs/simulation.md "Scene file". Units: metres; z up; floor z = 0; the hall is
# [0, size.x] × [0, size.y] × [0, size.z]. Classes: core/semantic_classes.hpp names.
hall:
  size: [12, 22, 4]
# People walk on these lanes (lines parallel to y at each x, parallel to x at each y).
lanes:
  x: [1.5, 6.0, 10.5]
  y: [1.5, 7.5, 14.5, 20.5]
# A table entry makes a 1.6 × 0.8 m table (top and two leg panels), a screen on it and four chairs
# named <name>_chair_0..3 (two on each long side, facing the table).
tables:
  - {name: t1, center: [3.75, 4.5]}
  - {name: t2, center: [8.25, 4.5]}
  - {name: t3, center: [3.75, 11.0]}
  - {name: t4, center: [8.25, 11.0]}
  - {name: t5, center: [3.75, 17.5]}
  - {name: t6, center: [8.25, 17.5]}
objects:
  # shelves along the walls (taxonomy: shelf -> table)
  - {name: shelf_1, class: table, min: [0.05, 3.0, 0.0], max: [0.45, 6.0, 2.0]}
  - {name: shelf_2, class: table, min: [0.05, 16.0, 0.0], max: [0.45, 19.0, 2.0]}
  - {name: shelf_3, class: table, min: [11.55, 9.0, 0.0], max: [11.95, 12.5, 1.8]}
  # a large screen on the far wall
  - {name: wall_screen, class: computer, min: [4.0, 21.9, 1.0], max: [8.0, 21.97, 2.2]}
  # doors and windows in the walls (part of the building: they go into the prior map)
  - {name: door_1, class: door, min: [0.0, 10.0, 0.0], max: [0.05, 11.5, 2.1]}
  - {name: door_2, class: door, min: [5.3, 0.0, 0.0], max: [6.7, 0.05, 2.1]}
  - {name: door_3, class: door, min: [1.0, 21.95, 0.0], max: [2.2, 22.0, 2.1]}
  - {name: window_1, class: window, min: [11.95, 2.0, 1.0], max: [12.0, 6.0, 2.5]}
  - {name: window_2, class: window, min: [11.95, 16.0, 1.0], max: [12.0, 20.0, 2.5]}
  # small things
  - {name: bin_1, class: trashbin, min: [11.2, 0.4, 0.0], max: [11.55, 0.75, 0.6]}
  - {name: boxes_1, class: box, min: [0.5, 20.9, 0.0], max: [1.0, 21.4, 0.5]}
  - {name: lamp_1, class: lamp, min: [11.3, 21.3, 0.0], max: [11.6, 21.6, 1.7]}
# One chair is carried away during the run; the map must clear its old place.
moves:
  - {object: t3_chair_0, at_s: 10.0, by: [-0.9, -1.3, 0.0]}
