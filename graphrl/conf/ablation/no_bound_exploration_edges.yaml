# @package _global_
# The graph agent without one addition: an exploration edge is a target by §4.6's test alone (it shortens the path to its end), whatever its σ.
agent:
  name: graph-no_bound_exploration_edges
  additions:
    bound_exploration_edges: null
