# Prioritized sweeping (Moore & Atkeson 1993) on a uniform grid, the paper's PS baseline
# (Fig. 3a). Medium grid: 31 x 31 = 961 cells, a third of the fine grid's states.
defaults:
  - ps_schema

name: ps_medium
cells_per_axis: 31    # 961 states in 2-D: fine / 3, cell width 0.032 (a third of a puddle radius)
# Backups per real step (the experienced cell first). 50 keeps a step's sweep far below the cost
# of a controller call; on puddle 10 to 1000 give nearly the same curve (measured), so
# the baseline is not short of planning.
k_backups: 50
# Smallest |ΔV| (seconds of return) that promotes predecessors: 1e-5 is 0.001 % of the
# optimal return, small enough that every change that matters propagates.
theta: 1.0e-5
epsilon: 0.0          # optimism (V̂, untried actions) explores; random steps only waste time
