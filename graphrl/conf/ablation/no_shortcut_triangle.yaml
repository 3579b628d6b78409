# @package _global_
# The graph agent without one addition: shortcut candidates only on the segment from p_{i+1} to its chord.
agent:
  name: graph-no_shortcut_triangle
  additions:
    shortcuts:
      region: segment
