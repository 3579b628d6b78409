# Greedy search on uniformly sampled nodes, the paper's "Uniform" baseline (Fig. 3a):
# 500 nodes drawn once in the box (+ start and goal nodes), joined within a radius by the
# local controller, optimistic edge rewards replaced by observed ones after every step.
defaults:
  - uniform_schema

name: uniform_500
n_nodes: 500          # the paper's smaller uniform graph
# Join nodes closer than this: sqrt(18 / (pi * n)) gives ~18 neighbours per node in the
# unit square, well above the connectivity threshold of a random geometric graph, and
# enough directions that straight stretches of the best path are not forced to zigzag.
radius: 0.107
