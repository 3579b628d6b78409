# @package _global_
# The graph agent without one addition: ε-greedy with graph_paper's ε instead of ε = 0 (line 13 as written).
agent:
  name: graph-epsilon
  epsilon: 0.05
