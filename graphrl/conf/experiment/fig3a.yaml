# @package _global_
# Figure 3(a) of the paper, on its own world (the caption: "Learning performance on static
# puddle world from Figure 2", the maze): the graph agent against prioritized sweeping at
# three grid densities chosen for the maze (agent/ps_maze_*.yaml: the fine grid has about
# four times the graph agent's final node count here, as in the paper), greedy search on
# 500 and 1000 uniform samples, and Sarsa(λ) with tile coding (our addition), 10 seeds each,
# same budget for every agent.   graphrl train -m experiment=fig3a   (or: make figures)
defaults:
  - override /task: puddle_maze

progress: false
train:
  # evaluate every 10 s of training time too (besides every 5 episodes): the agents'
  # episodes differ in length, so episodes alone would time their curves at different
  # resolutions
  eval_every_time: 10

hydra:
  sweeper:
    params:
      agent: graph,ps_maze_coarse,ps_maze_medium,ps_maze_fine,uniform_500,uniform_1000,td
      seed: range(10)
  sweep:
    dir: outputs/experiments/fig3a
    subdir: ${hydra:runtime.choices.agent}_s${seed}
