# The adaptive-state-graph agent (Neumann, Pfeiffer & Maass 2007, Algorithm 1).
# The schedules of N_t, t_min, t_max, θexp_min and θσ are `agent.schedule`, chosen from
# the agent/schedule group.
defaults:
  - graph_schema
  - schedule: default
  - _self_

name: graph
# β: kernel bandwidth of the exploration GP. Values of nodes inform candidates up to ~2β
# away; 0.05 is half the puddle radius, so the GP does not smear a puddle's cost
# over the free space next to it.
beta: 0.05
gp_neighbours: 10     # local GP on the 10 nearest nodes (kd-tree), not on all nodes
gp_noise: 0.001       # keeps the Gram matrix well conditioned for nodes closer than β
epsilon: 0.0          # ε-greedy: off; exploration is driven by Q (random edges measured worse)
# Edges to and from all nodes within this radius (plus the node it came from): a little
# more than the longest early sampling step, so a new node links back into the graph.
neighbour_radius: 0.12
goal_bias: true       # propose the nearest goal state once the goal is within one step
# ... from a node at every step there (every_step), or only the first time (once), or until
# a move from it to the goal missed (until_missed), or not again from the exact state a
# missed one started from (until_repeated). On the arm none measured better (README, Figure 5)
goal_bias_repeat: every_step
# A move stopped dead (no motion at all) rules out the moves within dead_end_angle of it
# from nodes within dead_end_radius. In the puddle worlds only the box's walls stop a move
# dead; the values are the arm's (agent/graph_arm.yaml says why), 0.05 is 5 δ.
dead_end_radius: 0.05
dead_end_angle: 45.0
blocked_cones: true       # the cone rule above (off: Algorithm 1's blocked moves teach nothing)
blocked_variance: true    # ... and the blocked move's target lowers var_σ around it
# A move stopped short of its target (by contact, part way) is blocked too, from the state
# where it stopped. Off here: in the puddle worlds nothing stops a move part way (the box's
# walls are kept out by admissible targets), and under velocity noise an arrival can miss
# by more than δ. On the arm it measured worse (README, Fig. 5): off there too.
blocked_short: false
# Addition (contact_cones): a move stopped part way by contact also joins the blocked cones,
# for the moves from nearby nodes that would go past where it stopped (shorter ones stay).
# Off: measured on the arm only (README, Figure 5).
contact_cones: false
contact_cone_angle: 45.0  # the cone's half-angle, as dead_end_angle
# A candidate inside the goal has a known value (0), so var_σ measures its density among
# goal nodes only: non-goal nodes nearby say nothing about reaching the goal there.
goal_variance: true
# An episode ends at a goal node, so V^exp has no edge out of one and no exploration edge
# starts at one (without this a seed stalled exploring through the goal; README).
goal_ends_exploration: true
# A new node also links to and from the node it was reached from, however far (§4.6 links
# only "all nodes in a certain neighborhood"): without it a node reached by a long step can
# have no way back into the graph.
link_came_from: true
# The GP mean of a candidate is capped at V̂ (its weights can extrapolate above the
# optimistic bound) and is 0 inside the goal (§4.2 uses the GP posterior as it is).
bound_gp_mean: true
# An exploration edge (§4.6) is a target only if its σ, an optimistic return through it,
# beats the best return found so far: otherwise it cannot improve the policy. §4.6's own
# test (it shortens the path to its end) also admits edges among the nodes inside a
# puddle, where every path is long: late on the maze, 78 % of exploration-edge steps ended
# in a puddle (benchmarks/exploration_time.py). With shortcut_new_states: the maze's median
# final gap 3.11 -> 2.28 % (seeds 0-9) and 2.86 -> 2.65 % (seeds 10-19), puddle's 1.57 ->
# 1.35 %, better on 26 of the 30 seeds (README, Results).
bound_exploration_edges: true
# σ_max, the top of the θσ window, is the best σ among the items that may be targets. Off,
# an exploration edge below the edge bound still sets σ_max: late in a run such edges (σ at
# the best return) hold σ_max while every exploration node lies more than θσ below it, so Q
# has no targets at all (puddle seed 0: none from 46 s of training on).
eligible_sigma_max: false
# An observed edge reward is capped at r̂(x, y), the local model's (optimistic) reward for
# the edge's own ends: line 20 snaps an arrival within δ to the node, so a move that
# stopped short of it is recorded as quicker than the edge can be, and the best path
# collects such edges. At 900 s it changes no `puddle` seed (bit-identical metrics) and 2
# of 10 maze seeds (median 2.28 -> 2.19 %); in runs that keep exploring (θexp_min ending
# at 0.0005, 2700 s) the recorded best return beat its replay by 1-2 % without it, and the
# median gap rose from 1.14 to 1.70 %; with it record and replay agree and 1.14 % holds
# (README, "Why the path stops improving"). With today's other additions, off: puddle
# 0.98 % against 0.53 %, maze 0.95 % against 0.93 % (README, the ablation's newest rows).
bound_edge_rewards: true
# Line 8's θexp_min is this factor lower for the candidates sampled at a node of the best
# path: late in a run the path's neighbourhood is dense at β, and 99.98 % of its
# candidates fail the density test (README, "Why the path stops improving"). A lower
# floor everywhere (θexp_min ending at 0.0005) helped `puddle` but not the maze, where it
# also admits candidates off the route. 0.1 on the path only, 10 seeds, 900 s: `puddle`
# 1.35 -> 0.86 % (better on 10/10), maze 2.18 -> 1.71 % (8/10), at ~1.5x the wall time
# (README, "Path refinement"). With today's other additions, 1: puddle 0.57 % against
# 0.53 %, maze 0.94 % against 0.93 %, at about 0.6x the wall time (the ablation's newest
# rows). 1: off (one θexp_min for every candidate, as §4.2).
path_refinement: 0.1
# Line 8 also rejects a random candidate within δ of a node: line 20 makes an arrival there
# that node, so it adds no state. Late in a run the lowered θexp_min along the path let
# such candidates through (puddle seed 8 at 1800 s: 1228 of its 1312 θσ targets, and two
# new nodes in its last 350 s). Off: 10 seeds on puddle, 0.53 % either way (README, "The plateau at
# 0.53 %").
new_states_only: false
# The exploration scores see w·V̂ instead of V̂ (w > 0): w > 1 is weighted A* until the first
# path (greedier), w < 1 a weaker optimistic prior (broader). 1: the paper's V̂. On the arm
# (Fig. 5's 10 seeds, 3000 s) both ways worse: w = 1.5 median gap 12.8 %, first goal 648 s;
# w = 0.7 7.2 %, 989 s; w = 1 4.39 %, 439 s (README, "Figure 5").
heuristic_weight: 1.0
# Re-score the current θσ targets with today's V before each re-plan. Off: it measured no
# better on puddle (README, Results), and the paper scores a candidate once.
rescore_targets: false
# Path shortcutting: at each visit of a node p_i on the best path, this many extra
# candidates between its successor p_{i+1} and the chord p_i -> p_{i+2}, scored by σ like
# any candidate but exempt from θexp_min (they lie next to p_{i+1} by construction). The
# random steps alone left the median final gap on puddle at 2.15 %; 1 brought it to
# 1.57 % over 10 seeds (README, Results). 0: only the paper's random steps.
shortcut_candidates: 1
# The chord runs from p_i to p_{i+k}, k drawn from 2..shortcut_span (2: always p_{i+2}, no
# draw): a bulge over several nodes is straightened only by a chord that skips them all.
shortcut_span: 2
# A shortcut candidate must also be a new state, farther than δ from every node: one within
# δ is that node (line 20), and a visit to it only re-walks an edge. Without this 95 % of the
# shortcut visits on the maze ended at a known node (benchmarks/exploration_time.py).
# With bound_exploration_edges, 20 maze seeds and 10 puddle seeds: README, Results.
shortcut_new_states: true
# Where a shortcut candidate is drawn: `segment`, from p_{i+1} towards its foot on the chord
# p_i -> p_{i+2}; `triangle`, uniform in the triangle p_i, p_{i+1}, p_{i+2} (every point of
# it shortens the path, and most lie farther than δ from p_{i+1}: at a bend around a
# puddle the whole segment is within δ of p_{i+1}, so with shortcut_new_states it yields
# no candidate there); `segment_or_triangle`, the segment, and the triangle only where none
# of the segment's draws is a new state. 10 seeds, 900 s, against `segment`: `puddle` 0.86
# -> 0.62 % (better on 8/10, worst 1.00 %), maze 1.71 -> 1.29 % (7/10, worst 1.77 %); the
# maze's first 5 % comes later (173 -> 338 s). `triangle`: 0.66 % (one seed 1.85 %) and
# 1.21 % (README, "Shortcuts in the path triangle"). `segment_or_triangle_sides`, the
# default since the eighth session: where the segment has no new state, half the draws in
# the triangle and half on its two path sides p_i -> p_{i+1} -> p_{i+2}. A point on a side
# leaves the path as long as it is, but a bend then has more nodes to move, each a shorter
# way (a bend hugging a puddle's edge needs two new nodes at once to get shorter). With
# shortcut_detours, 10 seeds, 900 s: `puddle` 0.62 -> 0.52 %, maze 1.29 -> 0.98 % (better
# on 10/10); sides alone 0.64 % and 1.06 % (README, "Sides and detours").
shortcut_region: segment_or_triangle_sides
# Shortcuts only ever pull the path inwards. Where a path edge's observed reward fell short
# of its r̂ by more than the reward's 0.1 % accuracy (it crossed something costly), one
# more candidate: a point beside that edge, up to half its length to either side. Alone
# it changes little (`puddle` 0.63 %), with the triangle's sides it gives the numbers above.
shortcut_detours: true
# How far a shortcut candidate must lie from the path's nodes (and, with
# shortcut_new_states, from every node); never less than the controller's δ, null: δ.
# 0.01, the spacing of the runs before the puddle worlds' δ was halved to 0.005. At δ
# (0.005) `puddle`'s median final gap fell to 0.30 %, but the maze rose to 4.36 %: the
# finer shortcut nodes kept exploration edges open to the end of the run (seed 0: 37
# episodes of mostly 30 s against 126, 70 % of the late exploration-edge steps ending in a
# puddle; benchmarks/exploration_time.py). README, "A finer δ".
shortcut_spacing: 0.01
# ... and once the exploration schedules have ended (from episode 150, the last of
# agent/schedule's `episodes`; the steps and θexp_min at their finest), the controller's δ.
# The route is then found and refined; only its nodes' places are left to improve. 10
# seeds, 900 s: `puddle` 0.49 -> 0.40 % (better on 8 of 10). The maze's 900 s end before
# episode 150 on every seed (100-125 episodes), so there it changes nothing then. null:
# shortcut_spacing throughout. README, "Finer shortcuts once the schedules end".
shortcut_final_spacing: ${controller.delta}
# On a straight final leg (the rest of the best path at most 1 % longer than the straight
# line to the nearest goal state in the box), the shortcut chord runs to that goal state
# instead of to p_{i+2}: a leg whose goal node sits beside the best end otherwise moves
# there only node by node (`puddle` seed 8, README "Near-optimal at 1800 s"). never /
# always / final: once the schedules end, as shortcut_final_spacing. 20 seeds, 1800 s:
# `puddle` median 0.223 % (never 0.212, always 0.216), worst seed 1.66x the median (never
# 2.12x, always 1.72x); the maze the same as never through 900 s (always: 1.05 % against
# 0.94 at 900 s), 0.72 % at 1800 s. With it every seed stays within 2x the median on both
# worlds (issue 15); at 900 s `puddle`'s median is higher (0.42 % against 0.33, seeds 0-9).
# README, "The goal chord once the schedules end".
shortcut_goal_chord: final
