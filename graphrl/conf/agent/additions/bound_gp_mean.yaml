# The GP mean of a candidate is capped at V̂ and is 0 inside the goal (docs/additions.md).
bound_gp_mean: {}
