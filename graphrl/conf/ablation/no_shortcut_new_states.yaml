# @package _global_
# The graph agent without one addition: a shortcut candidate may lie within δ of a node (its visit then ends at that node).
agent:
  name: graph-no_shortcut_new_states
  additions:
    shortcuts:
      new_states: false
