# @package _global_
# Figure 5 of the paper: the graph agent against prioritized sweeping on the 3-link arm, at
# four grid densities (12³, 18³, 27³ and 36³ cells; the paper gives none), 10 seeds each,
# same budget for every agent. Figure 4 is drawn from the graph agent's seed-0 run.
#   graphrl train -m experiment=fig5        (or: make figures)
defaults:
  - override /task: arm3   # which also selects the arm-scaled graph agent and schedules

progress: false
train:
  # Chosen: the graph agent first reaches the goal after a few hundred seconds and keeps
  # refining; 3000 s lets every agent's curve flatten.
  max_training_time: 3000
  eval_every: 5
  # and every 10 s of training time: a graph episode lasts up to 30 s early on, a PS
  # episode about 2 s, so every 5 episodes alone put the graph agent's first evaluations at
  # 150 s and 300 s and PS's every 10 s ("first goal" measured at different resolutions)
  eval_every_time: 10
snapshots:
  first_goal: true

hydra:
  sweeper:
    params:
      agent: graph_arm,ps_arm_coarse,ps_arm_medium,ps_arm_fine,ps_arm_finest
      seed: range(10)
  sweep:
    dir: outputs/experiments/fig5
    subdir: ${hydra:runtime.choices.agent}_s${seed}
