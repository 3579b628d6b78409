# Line 8's θexp_min times `factor` for candidates sampled at a node of the best path
# (docs/additions.md).
path_refinement:
  factor: 0.1
