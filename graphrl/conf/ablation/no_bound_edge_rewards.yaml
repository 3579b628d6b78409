# @package _global_
# The graph agent without one addition: an observed edge reward is kept as observed, even above r̂ (a move that stopped within δ of its end node counts as reaching it).
agent:
  name: graph-no_bound_edge_rewards
  additions:
    bound_edge_rewards: null
