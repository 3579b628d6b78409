# @package _global_
# The graph agent without one addition: V^exp and exploration edges run out of goal nodes too.
agent:
  name: graph-no_goal_ends_exploration
  additions:
    goal_ends_exploration: null
