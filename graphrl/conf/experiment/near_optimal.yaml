# @package _global_
# Near-optimal runs: the graph agent against Algorithm 1 as written (graph_paper) on the
# classic world and the maze, 10 seeds each, at twice the figures' budget.
#   graphrl train -m experiment=near_optimal        (or: make extras)
# Chosen: 1800 s. The schedules of N_t, t_min, t_max and θexp_min end at episode 150; at
# 900 s the maze's runs are at episode 100-125, so the shortcuts' final refinement
# (`agent.additions.shortcuts.final_spacing`) has not begun, and on `puddle` the median
# curve is still falling (docs/extras.md).
progress: false
train:
  max_training_time: 1800
  # every 10 s of training time too, so "when each level is reached" is read alike on
  # every seed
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
