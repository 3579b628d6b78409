"""Additions beyond Algorithm 1, each a component the agent composes behind its own switch.

With every switch off the agent runs the paper's algorithm and nothing else:

* goal_bias.GoalBias            (`goal_bias`)            §4.1: also the nearest goal state
* shortcuts.ShortcutCandidates  (`shortcut_candidates`)  §4.1: candidates on a best-path chord
* blocked.BlockedCones          (`blocked_cones`)        §4.1/§4.3: no blocked move repeated
* blocked.DeadEndVariance       (`blocked_variance`)     §4.2: low var_σ where a move stopped
  (`blocked_short`: a move stopped short of its target also counts, from where it stopped)
* goal_nodes.GoalVariance       (`goal_variance`)        §4.2: var_σ in the goal, goal nodes
* rescore.TargetRescoring       (`rescore_targets`)      §4.3: θσ targets re-scored each step

`goal_ends_exploration` (no V^exp edge and no exploration edge out of a goal node) is a
flag of the planners and of the insertion unit rather than a component.
"""
