# arm3 with its passage blocked (README, arm3): the gap in the bar is filled by a third
# obstacle, so the arm has to swing its hand around the top-left obstacle's far (left) end.
# Everything else is arm3's. The spec asks that the blocked route cost at least 5 % more.
defaults:
  - arm3
  - _self_

obstacles:
  - {lo: [-0.5, 0.63], hi: [-0.25, 0.7]}     # top-left obstacle
  - {lo: [0.0, 0.63], hi: [1.3, 0.7]}        # top-right obstacle
  - {lo: [-0.25, 0.63], hi: [0.0, 0.7]}      # fills the gap between them
