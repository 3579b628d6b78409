# @package _global_
# The graph agent without one addition: a move blocked at once does not prune the moves in its cone.
agent:
  name: graph-no_blocked_cones
  additions:
    blocked_cones: null
