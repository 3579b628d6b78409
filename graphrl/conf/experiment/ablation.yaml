# @package _global_
# What each addition beyond Algorithm 1 buys: on the maze and on the classic world, 10 seeds
# each, Algorithm 1 as written (ablation=paper, i.e. agent=graph_paper), the graph agent
# (ablation=none), and the graph agent with one addition switched off at a time
# (conf/ablation/).   graphrl train -m experiment=ablation   (or: make extras)
# The agent is the default one (graph); ablation=paper selects graph_paper itself.
progress: false

hydra:
  sweeper:
    params:
      task: puddle_maze,puddle
      ablation: paper,none,no_goal_bias,no_shortcuts,no_blocked_cones,no_blocked_variance,no_goal_variance,no_goal_ends_exploration,no_link_came_from,no_bound_gp_mean,no_bound_exploration_edges,no_shortcut_new_states,no_bound_edge_rewards,no_path_refinement,no_shortcut_triangle,no_shortcut_sides,no_shortcut_detours,no_shortcut_final_spacing,no_shortcut_goal_chord,epsilon
      seed: range(10)
  sweep:
    dir: outputs/experiments/ablation
    subdir: ${hydra:runtime.choices.task}/${hydra:runtime.choices.ablation}_s${seed}
