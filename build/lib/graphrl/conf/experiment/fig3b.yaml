# @package _global_
# Figure 3(b): the graph agent on puddle deterministic, with 10 % velocity noise (feedback
# controller, evaluations averaged over 10 rollouts), and with an unknown goal (V̂ ≡ 0).
#   graphrl train -m experiment=fig3b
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
    dir: outputs/experiments/fig3b
    subdir: ${hydra:runtime.choices.variant}_s${seed}
