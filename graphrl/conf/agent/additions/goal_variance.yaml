# var_σ of a candidate inside the goal from the goal nodes only: its value (0) is known,
# so non-goal nodes nearby say nothing about its novelty (docs/additions.md).
goal_variance: {}
