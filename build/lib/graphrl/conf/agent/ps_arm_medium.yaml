# Prioritized sweeping on the arm's joint space: 18^3 = 5,832 cells of 0.35 x 0.28 x 0.28 rad.
defaults:
  - ps_coarse
  - _self_

name: ps_arm_medium
cells_per_axis: 18
