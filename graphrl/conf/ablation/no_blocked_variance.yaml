# @package _global_
# The graph agent without one addition: a blocked move's target does not lower var_σ around it.
agent:
  name: graph-no_blocked_variance
  additions:
    blocked_variance: null
