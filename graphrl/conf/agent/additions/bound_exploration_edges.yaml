# An exploration edge is a θσ target only if its σ beats the best return found so far
# (docs/additions.md).
bound_exploration_edges: {}
