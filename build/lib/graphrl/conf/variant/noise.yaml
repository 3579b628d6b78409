# @package _global_
# 10 % Gaussian velocity noise (std relative to the commanded speed), drawn every control
# interval, with the feedback controller (Fig. 3b). A return is then a random variable:
# each evaluation averages 10 rollouts.
defaults:
  - override /controller: feedback

variant:
  name: noise
  velocity_noise: 0.1
  known_goal: true
train:
  eval_rollouts: 10
