# @package _global_
# The graph agent without one addition: one θexp_min for every candidate, on the best path or not (§4.2).
agent:
  name: graph-no_path_refinement
  additions:
    path_refinement: null
