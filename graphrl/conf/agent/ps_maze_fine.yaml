# Prioritized sweeping on a uniform grid for the maze (puddle_maze), the paper's Fig. 3(a)
# world. Fine grid: 49 x 49 = 2401 cells, 3.93 x the graph agent's median final node
# count on the maze (611 nodes, 10 seeds, experiment=fig3a), as the paper's fine grid has
# about four times its graph's ~730 nodes.
defaults:
  - ps_schema

name: ps_maze_fine
cells_per_axis: 49    # 2401 states in 2-D, cell width 0.02
# Backups per real step (the experienced cell first). 50 keeps a step's sweep far below the cost
# of a controller call; on puddle 10 to 1000 give nearly the same curve (measured), so
# the baseline is not short of planning.
k_backups: 50
# Smallest |ΔV| (seconds of return) that promotes predecessors: 1e-5 is 0.001 % of the
# optimal return, small enough that every change that matters propagates.
theta: 1.0e-5
epsilon: 0.0          # optimism (V̂, untried actions) explores; random steps only waste time
