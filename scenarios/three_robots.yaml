# Paper setting A with a third quadrotor: 3 robots, 2 tables, 2 colours (64 joint actions).
# `htamp scenario=three_robots`; 20 of 20 missions with measured uncertainty (docs/missions.md).
name: three_robots
workspace: {size: [3.0, 3.0, 3.0]}
tables:
  - {name: table_1, position: [-0.9, 0.0], size: [0.5, 1.2, 0.4], slots: 6}
  - {name: table_2, position: [0.9, 0.0],  size: [0.5, 1.2, 0.4], slots: 6}
objects:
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
  - {name: quad_3, start_table: table_1}
