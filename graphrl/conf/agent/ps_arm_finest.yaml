# Prioritized sweeping on the arm's joint space: 36^3 = 46,656 cells of 0.17 x 0.14 x 0.14
# rad, the finest grid Fig. 5 runs. Chosen as the finest a Fig. 5 sweep afforded with the
# Python sweep (about 1.5 min and 430 MB peak a run, 3000 s, seed 0; since the sweep is
# compiled, about 6 s and 400 MB); 48^3 ended no better on seeds 0-1 (19.3 %, 23.3 %
# against 19.4 %) at 4 min a run then (README, Figure 5).
defaults:
  - ps_coarse
  - _self_

name: ps_arm_finest
cells_per_axis: 36
