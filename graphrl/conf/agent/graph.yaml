# The adaptive-state-graph agent: Algorithm 1 (graph_paper) with the additions beyond the
# paper composed under `agent.additions` (docs/additions.md says what each measured).
# Drop one with `agent.additions.<name>=null`; choose the set with `agent/additions=[...]`.
defaults:
  - graph_paper
  - additions:
    - goal_bias
    - shortcuts
    - goal_variance
    - blocked_variance
    - blocked_cones
    - goal_ends_exploration
    - link_came_from
    - bound_gp_mean
    - bound_exploration_edges
    - bound_edge_rewards
    - path_refinement
  - _self_

name: graph
epsilon: 0.0  # exploration is driven by Q; random edges measured worse (docs/additions.md)
