# @package _global_
# Figure 2: the graph agent on the maze-like puddle world, the graph shown early, when the
# goal is first reached, and at the end.   graphrl train experiment=fig2
defaults:
  - override /task: puddle_maze
  - override /agent: graph

seed: 0
progress: false
snapshots:
  times: [20]        # early: before the goal has been found
  first_goal: true

hydra:
  run:
    dir: outputs/experiments/fig2
  # `-m experiment=fig2` (make figures): the same directory, so a re-run skips it once done
  sweep:
    dir: outputs/experiments/fig2
    subdir: .
