# Prioritized sweeping on the arm's joint space: 36^3 = 46,656 cells of 0.17 x 0.14 x 0.14
# rad, the finest grid Fig. 5 runs (about 6 s and 400 MB a run, 3000 s); 48^3 ended no
# better on seeds 0-1 (19.3 %, 23.3 % against 19.4 %).
defaults:
  - ps_coarse
  - _self_

name: ps_arm_finest
cells_per_axis: 36
