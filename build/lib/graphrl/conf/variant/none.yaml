# @package _global_
# The deterministic task with a known goal, as in the paper's main experiments.
variant:
  name: none
  velocity_noise: 0.0
  known_goal: true
