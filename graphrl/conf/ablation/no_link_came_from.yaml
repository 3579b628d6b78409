# @package _global_
# The graph agent without one addition: a new node links only to nodes within neighbour_radius.
agent:
  name: graph-no_link_came_from
  additions:
    link_came_from: null
