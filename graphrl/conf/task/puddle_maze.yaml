# The maze-like puddle world of the paper's Fig. 2 (layout chosen here; the paper gives none).
# Same box, dynamics and cost form as `puddle`. Five capsule puddles make a serpentine: the
# route from the lower-left start has to go right under W1, back left between W1 and W2,
# and right again under W3, then slip through the gap under W5 into the small goal disk.
# The straight start-goal segment crosses W1, W2 and W5.
defaults:
  - puddle_schema

start: [0.1, 0.1]
goal: {kind: disk, center: [0.9, 0.9], radius: 0.05}   # small, near the upper-right corner
puddles:
  - {a: [0.00, 0.30], b: [0.62, 0.30], radius: 0.07}   # W1: gap on the right
  - {a: [0.38, 0.58], b: [1.00, 0.58], radius: 0.07}   # W2: gap on the left
  - {a: [0.00, 0.82], b: [0.55, 0.82], radius: 0.07}   # W3: roof of the upper corridor
  - {a: [0.45, 0.00], b: [0.45, 0.08], radius: 0.06}   # W4: a stub in the lower corridor
  - {a: [0.75, 0.80], b: [0.75, 1.00], radius: 0.07}   # W5: leaves a narrow gap above W2
penalty: 400.0
combine: max
v_max: 1.0
# Chosen: the optimal route takes about 2 s; 30 s lets a whole exploratory episode wind
# through the maze without one lost episode eating much of the budget.
oracle_grids: [501, 1001, 2001]   # the oracle's grids: the finest two agree to 0.1 %
max_episode_time: 30.0
# The local controller's δ (controller/straight.yaml), as on `puddle`: 0.5 % of the box
# (against 0.01, 10 seeds at 900 s: better on 5, worse on 1).
controller_delta: 0.005
