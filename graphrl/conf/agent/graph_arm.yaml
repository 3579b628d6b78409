# The graph agent with its lengths scaled to the arm's joint space (radians; the joint box
# is 2π x 5 x 5, against the puddle world's 1 x 1). Everything else as in `graph`.
# `task=arm3` selects it (graphrl/conf/task/arm3.yaml).
defaults:
  - graph
  - override schedule: arm
  - _self_

name: graph_arm
# β: three times the puddle value: the cost varies over tenths of a radian (the CoM moves
# slowly with the joints), and the obstacles are excluded by contact, not smeared by the GP.
beta: 0.15
# a little more than the longest early step (0.3 rad, conf/schedule/arm.yaml)
neighbour_radius: 0.35
# a move stopped dead at an obstacle also rules out the moves within 45° of it from the
# nodes within 0.05 rad (5 δ): without this the agent spends most of its time pressing
# into the same obstacle from neighbouring nodes (measured: 2,640 blocked moves in 900 s)
dead_end_radius: 0.05
dead_end_angle: 45.0
# the two additions of 2026-12-17 (bound_exploration_edges, shortcut_new_states) are on, as
# in `graph`: over Fig. 5's 10 seeds the median gap 6.50 -> 6.17 %, better on 7 (README, Fig. 5)
# bound_edge_rewards is on, as in `graph` (graph.yaml says why): on the arm 4.6-6.9 % of the
# visited edges had been recorded above r̂. Over Fig. 5's 10 seeds: 10/10 reach the goal
# (was 9/10), median gap 6.17 -> 4.09 %, median first goal 705 -> 343 s (README, Fig. 5)
# path_refinement is off here (`graph` has it at 0.1): over Fig. 5's 10 seeds it measured
# worse on the arm, where half of the worst seeds' gap is the route, not the placement
# (README, Fig. 5)
path_refinement: 1.0
# shortcut_region stays `segment` here: with segment_or_triangle 6 of Fig. 5's seeds 0-6
# ended worse (median 5.27 % against 4.04 %; seed 1 25.80 % against 10.13 %; README)
shortcut_region: segment
shortcut_detours: false
# the goal chord (on in `graph`) was measured in the puddle worlds only
shortcut_goal_chord: never
# contact_cones on here (off in `graph`, where nothing stops a move part way: puddle seed 0
# is bit-identical with it): a move stopped by contact rules out, from the nodes near its
# start, the moves into its cone that would go past the stop. Without it 22 % of seed 0's
# time to its first goal went to moves pressing into a contact state reached before.
# 20 seeds (0-19), 3000 s: median gap 6.38 -> 2.70 %, worst 28.61 -> 5.40 %, better on 15
# (Wilcoxon p = 0.002); median first goal 549 -> 275 s, not separable (p = 0.25). README,
# Figure 5, "Contact cones"
contact_cones: true
contact_cone_angle: 45.0
# goal_bias_repeat stays every_step (as in `graph`): with `once`, over Fig. 5's 10 seeds
# and the blocked cones' fallback fix of 2026-12-20, the median gap 2.92 -> 7.64 %
# (without the fix 6.31 -> 5.70 %; README, Figure 5). With `until_repeated` (no retry from
# the exact state a missed move started from), 20 seeds: 6.38 -> 6.12 %, first goal 549 ->
# 688 s, better on 9 seeds and worse on 7: not separable from the seeds' spread (README)
goal_bias_repeat: every_step
# shortcut_spacing stays `graph`'s 0.01: on the arm that is δ (0.01 rad), as measured
# (and shortcut_final_spacing, δ, is then the same: it changes nothing on the arm)
