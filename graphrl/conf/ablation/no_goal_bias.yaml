# @package _global_
# The graph agent without one addition: no goal state proposed once the goal is within one step.
agent:
  name: graph-no_goal_bias
  additions:
    goal_bias: null
