# Prioritized sweeping (Moore & Atkeson 1993) on a uniform grid, the paper's PS baseline
# (Fig. 3a). Coarse grid: 18 x 18 = 324 cells, a third of the medium grid's states.
defaults:
  - ps_schema

name: ps_coarse
cells_per_axis: 18    # 324 states in 2-D: medium / 3, cell width 0.056 (about half a puddle radius)
# Backups per real step (the experienced cell first). 50 keeps a step's sweep far below the cost
# of a controller call; on puddle 10 to 1000 give nearly the same curve (measured), so
# the baseline is not short of planning.
k_backups: 50
# Smallest |ΔV| (seconds of return) that promotes predecessors: 1e-5 is 0.001 % of the
# optimal return, small enough that every change that matters propagates.
theta: 1.0e-5
epsilon: 0.0          # optimism (V̂, untried actions) explores; random steps only waste time
