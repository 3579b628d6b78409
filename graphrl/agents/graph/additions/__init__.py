"""Additions beyond Algorithm 1: each a component behind the hooks of `hooks.Addition`,
composed under `agent.additions.<name>`; with none composed the agent is the paper's.

* goal_bias.GoalBias                  (goal_bias)               §4.1
* shortcuts.ShortcutCandidates        (shortcuts)               §4.1
* goal_nodes.GoalVariance             (goal_variance)           §4.2
* blocked.DeadEndVariance             (blocked_variance)        §4.2
* blocked.BlockedCones                (blocked_cones)           §4.1, §4.3
* graph_links.GoalEndsExploration     (goal_ends_exploration)   §4.4, §4.6
* graph_links.LinkCameFrom            (link_came_from)          §4.6
* bounds.BoundGPMean                  (bound_gp_mean)           §4.2
* bounds.BoundExplorationEdges        (bound_exploration_edges) §4.6
* bounds.BoundEdgeRewards             (bound_edge_rewards)      §4.6
* path_refinement.PathRefinement      (path_refinement)         §4.2

`registry.ADDITIONS` maps each name to its class; docs/additions.md says what each
measured.
"""
