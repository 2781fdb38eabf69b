# Three tables, three colours, two robots (36 joint actions): converging moves to table_3 meet
# over neighbouring slots, which measured uncertainty puts at risk. `htamp scenario=three_tables`.
name: three_tables
workspace: {size: [3.0, 3.0, 3.0]}
tables:
  - {name: table_1, position: [-0.9, -0.3], size: [0.5, 1.2, 0.4], slots: 4}
  - {name: table_2, position: [0.9, -0.3],  size: [0.5, 1.2, 0.4], slots: 4}
  - {name: table_3, position: [0.0, 1.1],   size: [1.2, 0.5, 0.4], slots: 4}
objects:
  - {name: r1, color: red, table: table_1, slot: 0}
  - {name: r2, color: red, table: table_1, slot: 1}
  - {name: y1, color: yellow, table: table_2, slot: 0}
  - {name: y2, color: yellow, table: table_2, slot: 1}
  - {name: b1, color: blue, table: table_1, slot: 2}
  - {name: b2, color: blue, table: table_2, slot: 2}
goals: {red: table_2, yellow: table_3, blue: table_3}
robots:
  - {name: quad_1, start_table: table_1}
  - {name: quad_2, start_table: table_2}
