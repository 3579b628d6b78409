# The graph agent's exploration schedules for the arm: as `default`, with the step durations scaled to the
# joint space (at 1 rad/s the optimal route takes about 1.5 s, against 1.2 s on puddle, but
# in a box 78 times larger in volume).
defaults:
  - default
  - _self_

t_min: {start: 0.1, end: 0.02, episodes: 150}
t_max: {start: 0.3, end: 0.06, episodes: 150}
