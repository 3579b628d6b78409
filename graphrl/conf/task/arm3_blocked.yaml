# arm3 with its passage blocked: the gap in the bar is filled by a third
# obstacle, so the arm has to swing its hand around the top-left obstacle's far (left) end.
# Everything else is arm3's. docs/tasks.md asks that the blocked route cost at least 5 % more.
defaults:
  - arm3
  - _self_

obstacles:
  - {lo: [-0.5, 0.63], hi: [-0.25, 0.7]}     # top-left obstacle
  - {lo: [0.0, 0.63], hi: [1.3, 0.7]}        # top-right obstacle
  - {lo: [-0.25, 0.63], hi: [0.0, 0.7]}      # fills the gap between them
# The blocked route's corridor box (its best path's bounding box, padded by 0.2 rad) is
# about 13 times the open route's: at h = 0.01 it is 221 x 285 x 282 nodes (315 s here),
# so arm3's finest spacing (0.005 rad, about 140 M nodes) would not fit this machine's
# memory. Chosen: the same ratio √2, one step coarser
oracle_corridor: [0.02, 0.014142, 0.01]
