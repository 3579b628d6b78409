# The classic puddle world (Boyan & Moore 1995; Sutton 1996) in continuous time,
# exactly as ../shared/spec/tasks.md defines it.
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
oracle_grids: [501, 1001, 2001]   # the oracle's grids: the finest two agree to 0.1 % (README)
max_episode_time: 20.0
# The local controller's δ (controller/straight.yaml): 0.5 % of the box. Line 20 makes an
# arrival within δ of a node that node, so δ is the finest the graph can place a state.
# Against 0.01 (10 seeds, 900 s, with agent.shortcut_spacing at 0.01 either way): the
# graph agent's median final gap 0.53 -> 0.49 % (seeds 0-9), 0.52 -> 0.51 % (seeds
# 10-19), better on 14 of 20 seeds and worse on 4 (README, "A finer δ").
controller_delta: 0.005
