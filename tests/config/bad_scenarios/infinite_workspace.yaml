# expect-key: workspace.size.0
# expect-message: must be a finite number
name: paper_setting_a
description: Two quadrotors swap three red and three yellow objects; delivery paths cross mid-aisle.
workspace: {size: [.inf, .inf, .inf]}
tables:
  - {name: table_1, position: [-0.9, 0.0], size: [0.5, 1.2, 0.4], slots: 6}
  - {name: table_2, position: [0.9, 0.0],  size: [0.5, 1.2, 0.4], slots: 6}
objects:            # one entry per object
  - {name: r1, color: red, table: table_1, slot: 0}
  - {name: r2, color: red, table: table_1, slot: 1}
  - {name: r3, color: red, table: table_1, slot: 2}
  - {name: y1, color: yellow, table: table_2, slot: 0}
  - {name: y2, color: yellow, table: table_2, slot: 1}
  - {name: y3, color: yellow, table: table_2, slot: 2}
goals: {red: table_2, yellow: table_1}
robots:
  - {name: quad_1, start_table: table_1}
  - {name: quad_2, start_table: table_2}

