# @package _global_
# Figure 3(a)'s comparison on the classic two-puddle world, an extra the paper does not
# have (its Fig. 3 is on the maze, experiment=fig3a): the graph agent against prioritized
# sweeping at three grid densities, greedy search on 500 and 1000 uniform samples, and
# Sarsa(λ) with tile coding, 10 seeds each, same budget for every agent.
#   graphrl train -m experiment=fig3a_classic        (or: make extras)
defaults:
  - override /task: puddle

progress: false
train:
  # evaluate every 10 s of training time too (besides every 5 episodes): the agents'
  # episodes differ in length, so episodes alone would time their curves at different
  # resolutions
  eval_every_time: 10

hydra:
  sweeper:
    params:
      agent: graph,ps_coarse,ps_medium,ps_fine,uniform_500,uniform_1000,td
      seed: range(10)
  sweep:
    dir: outputs/experiments/fig3a_classic
    subdir: ${hydra:runtime.choices.agent}_s${seed}
