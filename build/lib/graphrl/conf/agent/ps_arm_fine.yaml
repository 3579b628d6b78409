# Prioritized sweeping on the arm's joint space: 27^3 = 19,683 cells of 0.23 x 0.19 x 0.19
# rad, about the width of the gap between the obstacles as seen from the shoulder.
defaults:
  - ps_coarse
  - _self_

name: ps_arm_fine
cells_per_axis: 27
