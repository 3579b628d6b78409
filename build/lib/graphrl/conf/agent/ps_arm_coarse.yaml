# Prioritized sweeping on the arm's 3-D joint space (paper Fig. 5): 12^3 = 1,728 cells,
# 0.52 x 0.42 x 0.42 rad each (about a 0.25 m sweep of the tip).
defaults:
  - ps_coarse
  - _self_

name: ps_arm_coarse
cells_per_axis: 12
