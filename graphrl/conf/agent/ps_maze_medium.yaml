# Prioritized sweeping on a uniform grid for the maze (puddle_maze), the paper's Fig. 3(a)
# world. Medium grid: 28 x 28 = 784 cells, a third of the fine grid's states (fine / 3.06).
defaults:
  - ps_schema

name: ps_maze_medium
cells_per_axis: 28    # 784 states in 2-D, cell width 0.036
# Backups per real step (the experienced cell first). 50 keeps a step's sweep far below the cost
# of a controller call; on puddle 10 to 1000 give nearly the same curve (measured), so
# the baseline is not short of planning.
k_backups: 50
# Smallest |ΔV| (seconds of return) that promotes predecessors: 1e-5 is 0.001 % of the
# optimal return, small enough that every change that matters propagates.
theta: 1.0e-5
epsilon: 0.0          # optimism (V̂, untried actions) explores; random steps only waste time
