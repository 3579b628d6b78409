# @package _global_
# Figure 3(b)'s variants on the classic two-puddle world (an extra; the paper's Fig. 3(b)
# is on the maze, experiment=fig3b): the graph agent deterministic, with 10 % velocity noise
# (feedback controller, evaluations averaged over 10 rollouts), and with an unknown goal.
#   graphrl train -m experiment=fig3b_classic
defaults:
  - override /task: puddle
  - override /agent: graph

progress: false

hydra:
  sweeper:
    params:
      variant: none,noise,unknown_goal
      seed: range(10)
  sweep:
    dir: outputs/experiments/fig3b_classic
    subdir: ${hydra:runtime.choices.variant}_s${seed}
