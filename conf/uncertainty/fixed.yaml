# Fixed transportation failures; a scenario may set its own under `uncertainty:`.
kind: fixed
p_pick: 0.9
p_drop: 0.95
p_move: 0.95
p_collision: 0.3
