# Algorithm 1 as the paper writes it: the graph agent with every addition beyond the paper
# switched off (README, "Choices and additions", lists each with its switch), and line 13's
# "stochastically (e.g. ε-greedy)" with ε > 0. Everything else (β, the GP, the radius, the
# schedules of N_t, t_min, t_max, θexp_min, θσ) as in `graph`.
defaults:
  - graph
  - _self_

name: graph_paper
# ε of line 13, chosen by a sweep over {0, 0.05, 0.1, 0.2}, 5 seeds each on puddle_maze and
# puddle (experiment=graph_paper_epsilon, docs/fig3_maze.md): on puddle 0.05 had the lowest
# median final gap by far (2.75 % against 4.72 / 5.65 / 4.90 %) and the only one with every
# seed within 5 %; on the maze it was second to 0.1 (5.52 % against 4.49 %, overlapping).
epsilon: 0.05
goal_bias: false            # §4.1 samples candidates only by random steps
goal_bias_repeat: every_step
shortcut_candidates: 0      # ... and no chord candidates on the best path
shortcut_new_states: false
shortcut_region: segment
shortcut_detours: false
shortcut_final_spacing: null
shortcut_goal_chord: never
blocked_cones: false        # Algorithm 1: a blocked move only replaces its edge (line 17)
blocked_variance: false
blocked_short: false
contact_cones: false
goal_variance: false        # §4.2: var_σ from the GP over all nodes
goal_ends_exploration: false  # V^exp and the exploration edges treat goal nodes like any node
link_came_from: false       # §4.6: edges only to and from nodes in the neighbourhood
bound_gp_mean: false        # §4.2: the GP posterior mean as it is
bound_exploration_edges: false  # §4.6: an edge that shortens the path to its end is a target
eligible_sigma_max: false   # §4.3: σ_max over all of Q
bound_edge_rewards: false   # §4.6 update_edge: the observed reward as it is
path_refinement: 1.0        # §4.2: one θexp_min for every candidate
new_states_only: false      # §4.2: the variance test alone decides what is novel
heuristic_weight: 1.0       # §4.2: σ from V̂ itself
rescore_targets: false      # §4.3: a candidate is scored once
