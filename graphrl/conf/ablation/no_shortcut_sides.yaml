# @package _global_
# The graph agent without one addition: the triangle's fallback draws all inside it, none on its path sides.
agent:
  name: graph-no_shortcut_sides
  additions:
    shortcuts:
      region: segment_or_triangle
