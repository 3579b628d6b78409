# The classic puddle world (Boyan & Moore 1995; Sutton 1996) in continuous time,
# exactly as docs/tasks.md defines it.
defaults:
  - puddle_schema

start: [0.25, 0.6]
goal: {kind: halfplane, a: [1.0, 1.0], b: 1.9}
puddles:
  - {a: [0.10, 0.75], b: [0.45, 0.75], radius: 0.1}
  - {a: [0.45, 0.40], b: [0.45, 0.80], radius: 0.1}
penalty: 400.0
combine: max        # deepest puddle counts (RLPy); `sum` adds overlapping puddles (RL-Library)
v_max: 1.0
# Chosen: 20 s is ~17x the optimal time (~1.2 s), room for a whole exploratory episode
# without letting an early, lost episode eat a large part of the training budget.
oracle_grids: [501, 1001, 2001]   # the oracle's grids: the finest two agree to 0.1 %
max_episode_time: 20.0
# The local controller's δ (controller/straight.yaml): 0.5 % of the box. Line 20 makes an
# arrival within δ of a node that node, so δ is the finest the graph can place a state
# (against 0.01: better on 14 of 20 seeds at 900 s).
controller_delta: 0.005
