# @package _global_
# Figure 3(b) of the paper, on its own world (the maze): the graph agent deterministic, with
# 10 % velocity noise (feedback controller, evaluations averaged over 10 rollouts), and with
# an unknown goal, 10 seeds each.   graphrl train -m experiment=fig3b   (or: make figures)
# The deterministic runs are the same runs as fig3a's graph runs (same config, same seeds).
defaults:
  - override /task: puddle_maze
  - override /agent: graph

progress: false

hydra:
  sweeper:
    params:
      variant: none,noise,unknown_goal
      seed: range(10)
  sweep:
    dir: outputs/experiments/fig3b
    subdir: ${hydra:runtime.choices.variant}_s${seed}
