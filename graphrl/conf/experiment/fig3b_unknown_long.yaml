# @package _global_
# Fig. 3(b)'s unknown-goal claim ("needs longer to converge, but ultimately reaches the same
# performance level"): at 900 s the maze's unknown-goal runs are still improving
# (experiment=fig3b), so here they get three times the budget, 10 seeds.
#   graphrl train -m experiment=fig3b_unknown_long   (or: make extras)
defaults:
  - override /task: puddle_maze
  - override /agent: graph
  - override /variant: unknown_goal

progress: false
train:
  max_training_time: 2700

hydra:
  sweeper:
    params:
      seed: range(10)
  sweep:
    dir: outputs/experiments/fig3b_unknown_long
    subdir: unknown_goal_s${seed}
