# OMPL's BIT* given the hidden world (cost rate and obstacles): a KNOWN-MAP PLANNER, NOT A
# LEARNER, the reference of what planning with the map buys. Needs the optional
# package ompl (pip install 'graphrl[ompl]'). Its x-axis is planning wall time: the best
# path after each of `planning_times` is replayed in the true world by the same evaluation
# as every agent's greedy policy (graphrl/planners_known_map/).
defaults:
  - ompl_schema

name: ompl_bitstar
planner: bitstar
# cumulative seconds of planning (wall time on this machine): 1, 10 and 60 s
planning_times: [1, 10, 60]
