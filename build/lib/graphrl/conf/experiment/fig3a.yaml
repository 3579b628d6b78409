# @package _global_
# Figure 3(a) of the paper: the graph agent against prioritized sweeping at three grid
# densities, greedy search on 500 and 1000 uniform samples, and Sarsa(λ) with tile coding,
# on the classic puddle world, 10 seeds each, same budget for every agent.
#   graphrl train -m experiment=fig3a        (or: make figures)
defaults:
  - override /task: puddle

progress: false

hydra:
  sweeper:
    params:
      agent: graph,ps_coarse,ps_medium,ps_fine,uniform_500,uniform_1000,td
      seed: range(10)
  sweep:
    dir: outputs/experiments/fig3a
    subdir: ${hydra:runtime.choices.agent}_s${seed}
