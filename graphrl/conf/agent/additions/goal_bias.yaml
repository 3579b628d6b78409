# Propose the nearest goal state once the goal is within one step (docs/additions.md).
goal_bias: {}
