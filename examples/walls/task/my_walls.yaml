# A 2-D world with rectangular walls and a cost map, written in Python (../walls.py).
#   graphrl train --config-dir examples/walls task=my_walls
# `_target_` names the task class by import path; every other key is one of its fields.
_target_: walls.WallsTask

start: [0.1, 0.1]
goal: {kind: disk, center: [0.9, 0.9], radius: 0.06}
walls:                                   # two walls: the route snakes between them
  - {lo: [0.30, 0.00], hi: [0.36, 0.65]}
  - {lo: [0.62, 0.35], hi: [0.68, 1.00]}
cost_map:                                # cost rate per cell (4 x 4), bottom row first
  - [1.0, 1.0, 1.0, 1.0]
  - [1.0, 3.0, 1.0, 1.0]
  - [1.0, 3.0, 5.0, 1.0]
  - [1.0, 1.0, 5.0, 1.0]
v_max: 1.0
max_episode_time: 30.0
oracle_grids: [201, 401, 801]
