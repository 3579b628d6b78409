# An episode ends at a goal node, so V^exp has no edge out of one and no exploration edge
# starts at one (docs/additions.md).
goal_ends_exploration: {}
