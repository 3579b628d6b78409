# @package _global_
# The graph agent without one addition: no chord candidates on the best path (only the paper's random steps).
agent:
  name: graph-no_shortcuts
  additions:
    shortcuts: null
