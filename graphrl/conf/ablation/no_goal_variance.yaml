# @package _global_
# The graph agent without one addition: var_σ of a candidate in the goal from all nodes, not goal nodes only.
agent:
  name: graph-no_goal_variance
  additions:
    goal_variance: null
