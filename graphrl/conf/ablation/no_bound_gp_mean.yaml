# @package _global_
# The graph agent without one addition: the GP mean is neither capped at V̂ nor 0 inside the goal.
agent:
  name: graph-no_bound_gp_mean
  additions:
    bound_gp_mean: null
