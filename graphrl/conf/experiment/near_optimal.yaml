# @package _global_
# Issue 15's measurement: the graph agent against Algorithm 1 as written (graph_paper) on
# the classic world and the maze, 10 seeds each, at twice the figures' budget.
#   graphrl train -m experiment=near_optimal        (or: make extras)
# Chosen: 1800 s. The schedules of N_t, t_min, t_max and θexp_min end at episode 150; at
# 900 s the maze's runs are at episode 100-125, so its final refinement
# (`shortcut_final_spacing`) has not begun, and on `puddle` the median curve is still
# falling (README, "Near-optimal at 1800 s").
progress: false
train:
  max_training_time: 1800
  # every 10 s of training time too, so "when each level is reached" is read alike on
  # every seed (README, Figure 5: `train.eval_every_time`)
  eval_every_time: 10

hydra:
  sweeper:
    params:
      task: puddle,puddle_maze
      agent: graph,graph_paper
      seed: range(10)
  sweep:
    dir: outputs/experiments/near_optimal
    subdir: ${hydra:runtime.choices.task}/${hydra:runtime.choices.agent}_s${seed}
