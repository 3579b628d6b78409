# An observed edge reward is capped at r̂ of the edge's own ends: line 20 snaps an arrival
# within δ to the node (docs/additions.md).
bound_edge_rewards: {}
